"""Face arrays: closure, counts, periodic pairs across ranks, and set-up rejections."""

import numpy as np
import pytest
from mpi4py import MPI

from hybrid.errors import ConfigError
from hybrid.vof_fem.faces import build_fv_mesh

COMM = MPI.COMM_WORLD
PERIODS = [np.array([1.0, 0.0]), np.array([0.0, 2.0])]


def _build(cell, periodic, n=8, comm=COMM):
    from vof_meshes import rectangle

    mesh, tags, groups = rectangle(n, cell, lo=(0, -1), hi=(1, 1), ny=2 * n, comm=comm)
    kinds = {k: ("periodic" if periodic else "wall") for k in groups}
    return build_fv_mesh(mesh, tags, groups, kinds, PERIODS if periodic else [], comm)


def _closure(fv):
    s = np.zeros((fv.n_own, 2))
    for f in range(len(fv.fo)):
        v = fv.flen[f] * np.array([fv.fnx[f], fv.fny[f]])
        if fv.fo[f] < fv.n_own:
            s[fv.fo[f]] += v
        if fv.fn[f] < fv.n_own:
            s[fv.fn[f]] -= v
    for j in range(len(fv.bc)):
        s[fv.bc[j]] += fv.blen[j] * np.array([fv.bnx[j], fv.bny[j]])
    return s


@pytest.mark.mpi
@pytest.mark.parametrize("cell", ["quad", "tri"])
@pytest.mark.parametrize("periodic", [False, True])
def test_faces_close_every_cell_and_tile_the_domain(cell, periodic):
    fv = _build(cell, periodic)
    assert np.abs(_closure(fv)).max() < 1e-15
    assert COMM.allreduce(fv.vol[: fv.n_own].sum()) == pytest.approx(2.0, rel=1e-14)
    # owner side of every face is the lower global index
    assert np.all(fv.gid[fv.fo] < fv.gid[fv.fn])
    # centroids on the correct sides
    assert np.all(fv.fdelta > 0) and np.all((fv.fw > 0) & (fv.fw < 1))
    n_cells = COMM.allreduce(fv.n_own)
    assert n_cells == fv.n_global == (128 if cell == "quad" else 256)
    nb = COMM.allreduce(len(fv.bc))
    assert nb == (0 if periodic else 48)


@pytest.mark.mpi
def test_periodic_quads_have_four_neighbours_with_translated_centroids():
    fv = _build("quad", True)
    nbrs = np.zeros(fv.n_own, dtype=int)
    for f in range(len(fv.fo)):
        for c in (fv.fo[f], fv.fn[f]):
            if c < fv.n_own:
                nbrs[c] += 1
    assert np.all(nbrs == 4)
    h = 1.0 / 8
    d = np.hypot(fv.cx[fv.fn] - fv.cx[fv.fo], fv.cy[fv.fn] - fv.cy[fv.fo])
    np.testing.assert_allclose(d, h, rtol=1e-12)


@pytest.mark.mpi
def test_halo_exchange_matches_global_values():
    fv = _build("tri", True)
    vals = np.zeros(fv.n_ext)
    vals[: fv.n_own] = np.sin(fv.gid[: fv.n_own])
    fv.halo.update(vals)
    np.testing.assert_array_equal(vals, np.sin(fv.gid))


def test_missing_tag_is_rejected_with_its_name():
    from vof_meshes import rectangle

    mesh, tags, groups = rectangle(4, comm=MPI.COMM_SELF)
    with pytest.raises(ConfigError, match="'inlet'"):
        build_fv_mesh(mesh, tags, groups, {"inlet": "wall", **{k: "wall" for k in groups}}, [],
                      MPI.COMM_SELF)


def test_untagged_boundary_is_rejected_with_its_location():
    from vof_meshes import rectangle

    mesh, tags, groups = rectangle(4, comm=MPI.COMM_SELF)
    kinds = {k: "wall" for k in ("left", "right", "bottom")}
    with pytest.raises(ConfigError, match=r"boundary facet at \(.*, 1\) is tag 4 not named"):
        build_fv_mesh(mesh, tags, groups, kinds, [], MPI.COMM_SELF)


def test_non_conforming_periodic_pair_is_rejected_with_tag_and_location():
    from vof_meshes import rectangle

    mesh, tags, groups = rectangle(4, comm=MPI.COMM_SELF)
    kinds = {k: "periodic" for k in groups}
    with pytest.raises(ConfigError, match=r"periodic boundary '(bottom|top)'.*no partner"):
        build_fv_mesh(mesh, tags, groups, kinds, [np.array([1.0, 0.0]), np.array([0.0, 1.5])],
                      MPI.COMM_SELF)

"""The reconstruction step: straight lines recovered exactly, only mixed cells
reconstructed, the LVIRA stencils, and bad options refused."""

import numpy as np
import pytest
from mpi4py import MPI

import vof_reference as vref
from hybrid.vof_fem import plic

def _line_alpha(fv, n, s):
    """Exact fraction of each extended cell in ``n . x <= s``."""
    out = np.zeros(fv.n_ext)
    for c in range(fv.n_ext):
        nv = fv.nvert[c]
        poly = np.column_stack([fv.cvx[c, :nv], fv.cvy[c, :nv]])
        out[c] = vref.area_reference(vref.clip_reference(poly, n, s)) / fv.vol[c]
    return out


@pytest.mark.mpi
@pytest.mark.parametrize("cell", ["quad", "tri"])
@pytest.mark.parametrize("angle", [0.3, 1.1, 2.5, 4.0])
def test_straight_line_is_reconstructed_exactly(cell, angle):
    from vof_meshes import rectangle

    from hybrid.vof_fem.faces import build_fv_mesh
    from hybrid.vof_fem.reconstruction import Reconstruction

    mesh, tags, groups = rectangle(12, cell)
    fv = build_fv_mesh(mesh, tags, groups, {k: "wall" for k in groups}, [], MPI.COMM_WORLD)
    n = np.array([np.cos(angle), np.sin(angle)])
    s = float(n @ np.array([0.52, 0.47]))
    alpha = _line_alpha(fv, n, s)
    rec = Reconstruction(fv, "lvira", xtol=1e-10)
    p = rec(alpha)
    mixed = np.flatnonzero(p[: fv.n_own, 0] == plic.MIXED)
    assert MPI.COMM_WORLD.allreduce(len(mixed)) > 10
    # interior mixed cells (the full stencil sees the same line) recover it exactly
    for c in mixed:
        np.testing.assert_allclose(p[c, 1:3], n, atol=1e-7)
        s_abs = p[c, 3] + p[c, 1] * fv.cx[c] + p[c, 2] * fv.cy[c]
        assert s_abs == pytest.approx(s, abs=1e-8)


def _square_fv(n=8, cell="quad", comm=MPI.COMM_SELF):
    from vof_meshes import rectangle

    from hybrid.vof_fem.faces import build_fv_mesh

    mesh, tags, groups = rectangle(n, cell, comm=comm)
    return build_fv_mesh(mesh, tags, groups, {k: "wall" for k in groups}, [], comm)


@pytest.mark.parametrize("kw", [{"normals": "elvira"}, {"stencil": "corner"}])
def test_unknown_scheme_or_stencil_is_refused(kw):
    from hybrid.errors import ConfigError
    from hybrid.vof_fem.reconstruction import Reconstruction

    with pytest.raises(ConfigError, match=next(iter(kw))):
        Reconstruction(_square_fv(4), **kw)


def test_pure_cells_are_not_reconstructed():
    """alpha within PURE_TOL of 0 or 1 everywhere: no mixed cell, every plane flagged
    empty or full, no normal computed."""
    from hybrid.vof_fem.reconstruction import PURE_TOL, Reconstruction

    fv = _square_fv(8)
    alpha = np.where(fv.cx < 0.5, 1.0 - 0.5 * PURE_TOL, 0.5 * PURE_TOL)
    rec = Reconstruction(fv, "lvira")
    p = rec(alpha)
    assert rec.n_mixed == 0
    assert set(p[: fv.n_own, 0].tolist()) == {plic.EMPTY, plic.FULL}
    assert np.all(p[: fv.n_own, 1:3] == 0.0)
    # one mixed cell is one reconstruction
    alpha[3] = 0.4
    rec(alpha)
    assert rec.n_mixed == 1


@pytest.mark.parametrize("cell", ["quad", "tri"])
def test_face_stencil_is_the_face_neighbours_and_inside_the_vertex_stencil(cell):
    """The face stencil of a cell is the cells it shares a face with (symmetric, never
    itself); the vertex stencil holds it; both ordered by centroid (y, then x)."""
    from hybrid.vof_fem.reconstruction import Reconstruction

    fv = _square_fv(6, cell)
    face = Reconstruction(fv, stencil="face")
    vert = Reconstruction(fv, stencil="vertex")
    nbr = {c: set() for c in range(fv.n_own)}
    for o, q in zip(fv.fo, fv.fn):
        nbr[int(o)].add(int(q))
        nbr[int(q)].add(int(o))
    for c in range(fv.n_own):
        fs = face.scells[face.sptr[c]:face.sptr[c + 1]].tolist()
        vs = vert.scells[vert.sptr[c]:vert.sptr[c + 1]].tolist()
        assert set(fs) == nbr[c] and c not in vs and set(fs) <= set(vs)
        for s in (fs, vs):
            keys = [(fv.cy[d], fv.cx[d]) for d in s]
            assert keys == sorted(keys)
    # a 6 x 6 quad grid: interior cells see 4 face and 8 vertex neighbours
    if cell == "quad":
        assert max(np.diff(face.sptr)) == 4 and max(np.diff(vert.sptr)) == 8

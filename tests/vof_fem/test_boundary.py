"""Boundary data on tagged facets: kinds per face, Dirichlet values set per group (and
refused where they do not belong), the shear flag of slip walls."""

import numpy as np
import pytest
from mpi4py import MPI

from hybrid.errors import ConfigError
from hybrid.vof_fem.boundary import DIRICHLET, SLIP, WALL, BoundaryData

KINDS = {"left": "wall", "right": "slip", "bottom": "coupled", "top": "dirichlet"}


@pytest.fixture(scope="module")
def fv():
    from vof_meshes import rectangle

    from hybrid.vof_fem.faces import build_fv_mesh

    mesh, tags, groups = rectangle(6, "quad", comm=MPI.COMM_WORLD)
    return build_fv_mesh(mesh, tags, groups, KINDS, [], MPI.COMM_WORLD)


def _global(n):
    return MPI.COMM_WORLD.allreduce(int(n))


@pytest.mark.mpi
def test_every_boundary_face_has_its_groups_kind(fv):
    """6 x 6 unit square: 6 faces per side (over all ranks), each of its side's kind and
    on its side; only a slip wall has no shear."""
    bd = BoundaryData(fv, KINDS)
    code = {"wall": WALL, "slip": SLIP, "coupled": DIRICHLET, "dirichlet": DIRICHLET}
    side = {"left": (fv.bmx, 0.0), "right": (fv.bmx, 1.0), "bottom": (fv.bmy, 0.0),
            "top": (fv.bmy, 1.0)}
    seen = np.zeros(len(fv.bc), dtype=int)
    for name, kind in KINDS.items():
        idx = bd.faces(name)
        seen[idx] += 1
        assert _global(len(idx)) == 6
        assert np.all(bd.kind[idx] == code[kind])
        assert np.all(bd.viscous[idx] == (kind != "slip"))
        coord, value = side[name]
        np.testing.assert_allclose(coord[idx], value, atol=1e-14)
        np.testing.assert_allclose(bd.midpoints(name), np.column_stack(
            [fv.bmx[idx], fv.bmy[idx]]))
    assert np.all(seen == 1)  # the groups partition the boundary faces
    assert not bd.has_p.any() and not bd.has_u.any() and np.all(bd.alpha == 1.0)


@pytest.mark.mpi
def test_set_fills_only_its_group(fv):
    bd = BoundaryData(fv, KINDS)
    bottom, top = bd.faces("bottom"), bd.faces("top")
    p = np.linspace(1.0, 2.0, len(bottom))
    bd.set("bottom", p=p, u=(0.5, -1.0), alpha=0.25)
    assert np.array_equal(bd.p[bottom], p) and np.all(bd.u[bottom] == [0.5, -1.0])
    assert np.all(bd.alpha[bottom] == 0.25)
    assert bd.has_p[bottom].all() and bd.has_u[bottom].all()
    others = np.setdiff1d(np.arange(len(fv.bc)), bottom)
    assert not bd.has_p[others].any() and not bd.has_u[others].any()
    assert np.all(bd.p[others] == 0.0) and np.all(bd.alpha[others] == 1.0)
    bd.set("top", u=np.zeros((len(top), 2)))  # velocity only: no pressure condition
    assert bd.has_u[top].all() and not bd.has_p[top].any()


@pytest.mark.mpi
@pytest.mark.parametrize("name, values, match", [
    ("left", {"p": 1.0}, "'left' is a 'wall'"),
    ("right", {"u": (1.0, 0.0)}, "'right' is a 'slip'"),
    ("outlet", {"p": 1.0}, "'outlet' has no Dirichlet/wall faces"),
    ("bottom", {"p": np.nan}, "non-finite"),
])
def test_values_where_they_do_not_belong_are_refused(fv, name, values, match):
    bd = BoundaryData(fv, KINDS)
    if match == "non-finite" and len(bd.faces(name)) == 0:
        bd.set(name, **values)  # values are checked per rank: none here to check
        return
    with pytest.raises(ConfigError, match=match):
        bd.set(name, **values)


@pytest.mark.mpi
def test_periodic_groups_have_no_boundary_faces(fv):
    """A periodic group is matched face pairs: the boundary data know no such group."""
    bd = BoundaryData(fv, {**KINDS, "left": "periodic"})
    assert "left" not in bd.group_faces
    assert np.all(bd.kind[fv.boundary_faces("left")] == WALL)  # untouched default
    with pytest.raises(ConfigError, match="no Dirichlet/wall faces"):
        bd.faces("left")

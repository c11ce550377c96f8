"""dolfinx meshes from the builders: rank-agnostic global counts, lengths and areas.

Run serially and under ``mpirun -n 2``; every assertion is on global (allreduced)
quantities, so both must give the same, analytic, answer.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from mpi4py import MPI

from hybrid.errors import ConfigError
from hybrid.scene import MeshSpec
from hybrid.vof_fem import mesh as vm
from meshes import disc_hole

pytestmark = pytest.mark.mpi
COMM = MPI.COMM_WORLD


def _gather(a: np.ndarray) -> np.ndarray:
    parts = COMM.allgather(np.asarray(a))
    return np.concatenate(parts) if parts else np.asarray(a)


def _sum(v: float) -> float:
    return COMM.allreduce(float(v))


def _count(md: vm.MeshData, group: str) -> int:
    return COMM.allreduce(len(vm.group_facets(md, group)))


def _cells(md: vm.MeshData) -> int:
    return COMM.allreduce(len(vm.owned_cells(md)))


@pytest.mark.parametrize("cell,factor", [("quad", 1), ("tri", 2)])
def test_unit_square(cell, factor):
    n = 10
    md = vm.load_mesh(MeshSpec("unit_square", {"n": n, "cell": cell}), COMM)
    assert md.mesh.topology.cell_type.name == {"quad": "quadrilateral", "tri": "triangle"}[cell]
    assert _cells(md) == factor * n * n
    for side in ("left", "right", "bottom", "top"):
        assert _count(md, side) == n
        assert _sum(vm.facet_lengths(md, side).sum()) == pytest.approx(1.0, abs=1e-14)
    assert _sum(vm.cell_areas(md).sum()) == pytest.approx(1.0, abs=1e-13)
    tags = md.cell_tags
    owned = tags.indices < md.mesh.topology.index_map(2).size_local
    assert COMM.allreduce(int(owned.sum())) == factor * n * n
    assert np.all(tags.values == md.groups["fluid"])


def test_periodic_box_facets_match():
    L, y0, y1 = 1.5, -0.5, 1.0
    spec = MeshSpec("periodic_box", {"L": L, "y0": y0, "y1": y1, "nx": 6, "ny": 12})
    md = vm.load_mesh(spec, COMM)
    assert _cells(md) == 72
    for a, b, shift in (("left", "right", (L, 0.0)), ("bottom", "top", (0.0, y1 - y0))):
        ma = _gather(vm.facet_midpoints(md, a)) + shift
        mb = _gather(vm.facet_midpoints(md, b))
        assert len(ma) == len(mb) > 0
        ka, kb = np.lexsort(ma.T[::-1]), np.lexsort(mb.T[::-1])
        np.testing.assert_allclose(ma[ka], mb[kb], rtol=0, atol=1e-14)
    assert _sum(vm.cell_areas(md).sum()) == pytest.approx(L * (y1 - y0), rel=1e-14)


@pytest.mark.parametrize("cell,factor", [("quad", 1), ("tri", 2)])
def test_kh_coupled_strip(cell, factor):
    L, dx = 1.0, 1.0 / 120
    md = vm.load_mesh(MeshSpec("kh_coupled_strip", {"L": L, "dx": dx, "cell": cell}), COMM)
    # Δx = 3 dx = L/40: 40 columns, 50 rows below the band, 10 above
    assert _cells(md) == factor * 40 * 60
    assert _count(md, "coupled") == 80
    lengths = _gather(vm.facet_lengths(md, "coupled"))
    np.testing.assert_allclose(lengths, 3 * dx, rtol=1e-12, atol=0)
    mids = _gather(vm.facet_midpoints(md, "coupled"))
    # facets aligned to x = 0: midpoints at (i + 1/2) Δx
    np.testing.assert_allclose(np.sort(mids[:, 0])[::2], (np.arange(40) + 0.5) * 3 * dx, atol=1e-14)
    assert set(np.round(mids[:, 1], 14)) == {0.25, 0.75}
    assert _count(md, "bottom") == _count(md, "top") == 40
    assert _count(md, "left") == _count(md, "right") == 60
    assert _sum(vm.cell_areas(md).sum()) == pytest.approx(1.5 * L * L, rel=1e-14)


def test_kh_coupled_strip_facet_cells_are_next_to_the_band():
    dx = 1.0 / 60
    md = vm.load_mesh(MeshSpec("kh_coupled_strip", {"dx": dx}), COMM)
    facets = vm.group_facets(md, "coupled")
    cells = vm.boundary_facet_cells(md, facets)
    c = vm.cell_centroids(md, cells)
    mids = vm.facet_midpoints(md, "coupled")
    np.testing.assert_allclose(np.abs(c[:, 1] - mids[:, 1]), 1.5 * dx, atol=1e-14)
    np.testing.assert_allclose(c[:, 0], mids[:, 0], atol=1e-14)


def test_disc_hole_area_and_chords():
    dx = 1.0 / 90
    r = disc_hole.matching_radius(0.25, dx)
    n = disc_hole.facet_count(r, 3 * dx)
    md = vm.load_mesh(MeshSpec("disc_hole", {"dx": dx, "radius": r}), COMM)
    assert _count(md, "coupled") == n
    lengths = _gather(vm.facet_lengths(md, "coupled"))
    np.testing.assert_allclose(lengths, 3 * dx, rtol=1e-12, atol=0)
    area = _sum(vm.cell_areas(md).sum())
    polygon = 1.0 - 0.5 * n * r * r * math.sin(2 * math.pi / n)
    assert area == pytest.approx(polygon, rel=1e-13)
    gap = disc_hole.polygon_area_error(r, n)
    assert 0 < area - (1.0 - math.pi * r * r) <= gap * (1 + 1e-9)
    assert gap < (2 * math.pi**3 / 3) * r * r / n**2  # the chord error, O(n^-2)


def test_disc_hole_any_radius_equal_chords():
    spec = MeshSpec("disc_hole", {"dx": 1.0 / 60, "radius": 0.23, "center": (0.4, 0.6)})
    md = vm.load_mesh(spec, COMM)
    n = disc_hole.facet_count(0.23, 0.05)
    lengths = _gather(vm.facet_lengths(md, "coupled"))
    assert len(lengths) == n
    np.testing.assert_allclose(lengths, 2 * 0.23 * math.sin(math.pi / n), rtol=1e-13)


def test_same_counts_as_gmsh():
    import meshes

    spec = MeshSpec("disc_hole", {"dx": 1.0 / 60})
    if COMM.rank == 0:
        with meshes.gmsh_model() as model:
            meshes.BUILDERS[spec.builder](model, spec.params)
            _, tags, _ = model.mesh.getElements(2)
            expected = sum(len(t) for t in tags)
    else:
        expected = None
    expected = COMM.bcast(expected, root=0)
    md = vm.load_mesh(spec, COMM)
    assert _cells(md) == expected


def test_unknown_builder_and_bad_params_raise_on_every_rank():
    with pytest.raises(ConfigError, match="regions.mesh.builder"):
        vm.load_mesh(MeshSpec("nope", {}), COMM)
    with pytest.raises(ConfigError, match=r"params\['n'\]"):
        vm.load_mesh(MeshSpec("unit_square", {"n": -1}), COMM)
    md = vm.load_mesh(MeshSpec("unit_square", {"n": 2}), COMM)
    with pytest.raises(ConfigError, match="'coupled' does not exist"):
        vm.group_facets(md, "coupled")

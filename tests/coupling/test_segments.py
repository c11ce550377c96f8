"""Segments of the coupled facets: tiling, normals, areas; straight and curved."""

from __future__ import annotations

import math

import numpy as np
import pytest
from mpi4py import MPI

from hybrid.coupling.segments import build_segments, check_lattice_fit
from hybrid.errors import ConfigError
from hybrid.scene import Box, Disc, MeshSpec
from hybrid.vof_fem import dolfinx_compat as compat
from hybrid.vof_fem import mesh as vm
from meshes import disc_hole

pytestmark = pytest.mark.mpi
COMM = MPI.COMM_WORLD
DX = 1.0 / 60
BAND = Box((0.0, 0.25), (1.0, 0.75))


def _gather(a):
    return np.concatenate(COMM.allgather(np.asarray(a)))


@pytest.fixture(scope="module")
def kh():
    md = vm.load_mesh(MeshSpec("kh_coupled_strip", {"dx": DX}), COMM)
    return md, build_segments(md, DX, BAND)


@pytest.fixture(scope="module")
def disc():
    r = disc_hole.matching_radius(0.25, DX)
    md = vm.load_mesh(MeshSpec("disc_hole", {"dx": DX, "radius": r}), COMM)
    return md, build_segments(md, DX, Disc((0.5, 0.5), r)), r


def _check_tiling(md, seg):
    """Each facet's segments are k = |f|/dx pieces of length dx that cover it exactly."""
    ends = vm.facet_vertices(md, np.unique(seg.facet))[:, :, :2]
    for f, (a, b) in zip(np.unique(seg.facet), ends):
        mids = seg.midpoint[seg.facet == f]
        length = np.linalg.norm(b - a)
        k = len(mids)
        assert k == seg.per_facet[seg.facet == f][0]
        assert k * DX == pytest.approx(length, rel=1e-12)
        s = np.sort((mids - a) @ (b - a) / length)
        np.testing.assert_allclose(s, (np.arange(k) + 0.5) * DX, atol=1e-13)
        off = np.abs(np.cross(b - a, mids - a)) / length
        assert off.max() < 1e-14


def test_kh_segments_tile_every_coupled_facet(kh):
    md, seg = kh
    assert COMM.allreduce(len(np.unique(seg.facet))) == 40  # 2 curves x 20 facets of 3 dx
    assert seg.total == COMM.allreduce(len(seg)) == 120
    assert np.all(seg.per_facet == 3)
    _check_tiling(md, seg)
    assert COMM.allreduce(seg.area.sum()) == pytest.approx(2.0, rel=1e-14)  # 2 L
    offsets = COMM.allgather(seg.offset)
    sizes = COMM.allgather(len(seg))
    assert offsets == list(np.cumsum([0] + sizes[:-1]))


def test_kh_segments_sit_on_the_lattice_columns(kh):
    _, seg = kh
    mid = _gather(seg.midpoint)
    for y in (0.25, 0.75):
        xs = np.sort(mid[np.isclose(mid[:, 1], y, atol=1e-14), 0])
        np.testing.assert_allclose(xs, (np.arange(60) + 0.5) * DX, atol=1e-14)


@pytest.mark.parametrize("case", ["kh", "disc"])
def test_normals_unit_and_into_the_sph_region(case, kh, disc):
    md, seg = (kh if case == "kh" else disc)[:2]
    shape = BAND if case == "kh" else Disc((0.5, 0.5), disc[2])
    np.testing.assert_allclose(np.linalg.norm(seg.normal, axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(np.einsum("ij,ij->i", seg.normal, seg.tangent), 0.0, atol=1e-15)
    assert np.all(shape.signed_distance(seg.midpoint + 0.5 * DX * seg.normal) < 0)
    assert np.all(shape.signed_distance(seg.midpoint - 0.5 * DX * seg.normal) > 0)
    c = vm.cell_centroids(md, seg.cell)
    assert np.all(np.einsum("ij,ij->i", c - seg.midpoint, seg.normal) < 0)


def test_kh_normals(kh):
    _, seg = kh
    lower = np.isclose(seg.midpoint[:, 1], 0.25)
    np.testing.assert_array_equal(seg.normal[lower], np.tile([0.0, 1.0], (lower.sum(), 1)))
    np.testing.assert_array_equal(seg.normal[~lower], np.tile([0.0, -1.0], ((~lower).sum(), 1)))
    assert COMM.allreduce(int(lower.sum())) == COMM.allreduce(int((~lower).sum())) == 60


def test_segment_cell_is_the_facets_cell(kh):
    md, seg = kh
    conn = compat.connectivity(md.mesh, 2, 1)
    for f, c in zip(seg.facet, seg.cell):
        assert f in conn.links(c)


def test_disc_segments(disc):
    md, seg, r = disc
    n = disc_hole.facet_count(r, 3 * DX)
    assert seg.total == 3 * n
    _check_tiling(md, seg)
    total = COMM.allreduce(seg.area.sum())
    assert total == pytest.approx(n * 3 * DX, rel=1e-13)  # the polygon's perimeter
    assert abs(total - 2 * math.pi * r) < 2 * math.pi * r * (math.pi / n) ** 2 / 6 * 1.01
    inward = (0.5, 0.5) - seg.midpoint
    inward /= np.linalg.norm(inward, axis=1)[:, None]
    # the normal of a chord is radial at the facet's midpoint; off by < pi/n elsewhere
    assert np.all(np.einsum("ij,ij->i", seg.normal, inward) > math.cos(math.pi / n))


def test_radius_that_does_not_tile_is_rejected_on_every_rank():
    md = vm.load_mesh(MeshSpec("disc_hole", {"dx": DX, "radius": 0.25}), COMM)
    with pytest.raises(ConfigError, match="segments do not tile the facets"):
        build_segments(md, DX, Disc((0.5, 0.5), 0.25))


def test_dx_that_does_not_tile_is_rejected(kh):
    md, _ = kh
    with pytest.raises(ConfigError, match="segments do not tile the facets"):
        build_segments(md, 0.4 * 3 * DX, BAND)


def test_sph_region_off_the_coupled_facets_is_rejected_on_every_rank(kh):
    """The SPH band starts 3 dx above the coupled curve at y = 0.25: refused, naming a
    facet and its distance (the ghost band check would report it only indirectly)."""
    md, _ = kh
    with pytest.raises(ConfigError, match=r"is not the SPH region's boundary.* 3 dx from"):
        build_segments(md, DX, Box((0.0, 0.25 + 3 * DX), (1.0, 0.75)))


def test_unknown_coupled_group_is_rejected(kh):
    md, _ = kh
    with pytest.raises(ConfigError, match="'interface' does not exist"):
        build_segments(md, DX, BAND, group="interface")


def test_lattice_that_does_not_fit_the_interface_is_rejected():
    """The KH segments fit the lattice of the domain ``[0, 1] x [-1, 1]``; shifted by
    half a spacing along either axis the lattice misses them."""
    md = vm.load_mesh(MeshSpec("kh_coupled_strip", {"dx": DX}), MPI.COMM_SELF)
    seg = build_segments(md, DX, BAND)
    check_lattice_fit(seg, (0.0, -1.0), DX)
    for lo in ((0.5 * DX, -1.0), (0.0, -1.0 + 0.5 * DX), (0.0, -1.0 + 0.01 * DX)):
        with pytest.raises(ConfigError, match="lattice does not fit the coupled interface"):
            check_lattice_fit(seg, lo, DX)


def test_curved_segments_are_not_held_to_the_lattice(disc):
    _, seg, _ = disc
    check_lattice_fit(seg, (0.013 * DX, 0.0), DX)

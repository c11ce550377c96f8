"""Ghost particles: the band of width H on the VoF side, on the SPH lattice."""

from __future__ import annotations

import numpy as np
import pytest
from mpi4py import MPI

from hybrid.coupling.ghosts import band_lattice, build_ghosts
from hybrid.coupling.ghosts import ghost_fluid_density, set_ghost_rows
from hybrid.eos import EosTable
from hybrid.eos import density
from hybrid.errors import ConfigError
from hybrid.scene import Box, Disc, MeshSpec
from hybrid.vof_fem import mesh as vm

from meshes import disc_hole

pytestmark = pytest.mark.mpi
COMM = MPI.COMM_WORLD
DX = 1.0 / 60
H = 3 * DX
BAND = Box((0.0, 0.25), (1.0, 0.75))


@pytest.fixture(scope="module")
def kh():
    md = vm.load_mesh(MeshSpec("kh_coupled_strip", {"dx": DX}), COMM)
    return md, build_ghosts(md, BAND, (0.0, -1.0), (1.0, 1.0), (True, True), DX, H)


def _check_cells(md, g):
    """Every ghost has exactly one owner, whose cell's bounding box holds it."""
    assert COMM.allreduce(len(g.owned)) == len(g)
    owners = np.zeros(len(g), dtype=np.int64)
    owners[g.owned] = 1
    total = np.zeros_like(owners)
    COMM.Allreduce(owners, total)
    assert np.all(total == 1)
    v = vm.cell_vertices(md, g.cell)
    p = g.x[g.owned]
    assert np.all((v.min(axis=1) <= p + 1e-14) & (p - 1e-14 <= v.max(axis=1)))


def test_kh_band_covers_0_to_H_with_lattice_spacing(kh):
    md, g = kh
    assert len(g) == 6 * 60
    levels, counts = np.unique(np.round(g.distance / DX, 12), return_counts=True)
    np.testing.assert_allclose(levels, [0.5, 1.5, 2.5])
    assert np.all(counts == 120)
    ys = np.unique(np.round(g.x[:, 1], 12))
    np.testing.assert_allclose(ys, [0.25 - 2.5 * DX, 0.25 - 1.5 * DX, 0.25 - 0.5 * DX,
                                    0.75 + 0.5 * DX, 0.75 + 1.5 * DX, 0.75 + 2.5 * DX])
    for y in ys:
        xs = np.sort(g.x[np.isclose(g.x[:, 1], y), 0])
        np.testing.assert_allclose(xs, (np.arange(60) + 0.5) * DX, atol=1e-14)  # wrapped
    np.testing.assert_allclose(g.x, (0.0, -1.0) + (g.index + 0.5) * DX, atol=0)
    _check_cells(md, g)


def test_disc_band_equals_brute_force():
    r = disc_hole.matching_radius(0.25, DX)
    md = vm.load_mesh(MeshSpec("disc_hole", {"dx": DX, "radius": r}), COMM)
    g = build_ghosts(md, Disc((0.5, 0.5), r), (0.0, 0.0), (1.0, 1.0), (False, False), DX, H)
    c = (np.arange(60) + 0.5) * DX
    X, Y = np.meshgrid(c, c, indexing="ij")
    d = np.hypot(X - 0.5, Y - 0.5).ravel() - r
    expect = np.column_stack([X.ravel(), Y.ravel()])[(d > 0) & (d <= H)]
    assert len(g) == len(expect) > 0
    key = lambda a: a[np.lexsort(a.T[::-1])]  # noqa: E731
    np.testing.assert_allclose(key(g.x), key(expect), atol=1e-14)
    assert g.distance.min() > 0 and g.distance.max() <= H
    _check_cells(md, g)


def test_band_through_a_non_periodic_side_is_rejected():
    """A region short of a wall whose band would cross it is refused; a region that
    reaches the wall has no ghosts beyond it (the wall particles are the outside)."""
    short = Box((0.5 * H, 0.25), (1.0 - 0.5 * H, 0.75))
    with pytest.raises(ConfigError, match="non-periodic x side"):
        band_lattice(short, (0.0, -1.0), (1.0, 1.0), (False, True), DX, H)
    index, dist = band_lattice(BAND, (0.0, -1.0), (1.0, 1.0), (False, True), DX, H)
    assert len(index) and index[:, 0].min() >= 0 and index[:, 0].max() < round(1.0 / DX)
    assert np.all(dist > 0) and np.all(dist <= H * (1 + 1e-12))


def test_band_outside_the_mesh_is_rejected():
    r = disc_hole.matching_radius(0.25, DX)
    md = vm.load_mesh(MeshSpec("disc_hole", {"dx": DX, "radius": r}), COMM)
    small = Disc((0.5, 0.5), r - 2 * DX)  # its band partly inside the mesh's hole
    with pytest.raises(ConfigError, match="lie in no VoF cell"):
        build_ghosts(md, small, (0.0, 0.0), (1.0, 1.0), (False, False), DX, H)


def test_ghosts_wrap_through_a_periodic_side():
    # a box touching x = 0 in an x-periodic domain: its left-side band wraps to x ~ L
    idx, dist = band_lattice(Box((0.0, 0.25), (0.5, 0.75)), (0.0, -1.0), (1.0, 1.0),
                             (True, True), DX, H)
    x = (idx[:, 0] + 0.5) * DX
    assert np.all((x > 0) & (x < 1))
    wrapped = x > 0.9
    # 3 columns beside the 30 rows, plus per corner the 8 lattice points within 3 dx
    # ((0.5, 0.5), (0.5, 1.5), (1.5, 1.5), (0.5, 2.5), (1.5, 2.5) and mirrors, in dx)
    assert wrapped.sum() == 3 * 30 + 2 * 8
    assert np.all(dist > 0) and np.all(dist <= H)
    assert len(np.unique(idx, axis=0)) == len(idx)


def test_full_width_band_has_no_side_ghosts():
    idx, _ = band_lattice(BAND, (0.0, -1.0), (1.0, 1.0), (True, True), DX, H)
    y = -1.0 + (idx[:, 1] + 0.5) * DX
    assert not np.any((y > 0.25) & (y < 0.75))


# EOS parameters of two fluids for the kernel tests
RHO0_K = np.array([1.0, 2.0])
C_K = np.array([10.0, 14.0])
GAMMA_K = np.array([7.0, 7.15])
PB_K = 0.3
EOS_K = EosTable(RHO0_K, C_K, GAMMA_K, PB_K)


def test_ghost_fluid_density_equals_argmax_and_eos():
    rng = np.random.default_rng(0)
    G = 500
    a0 = rng.uniform(0, 1, G)
    a0[:4] = [0.5, 0.0, 1.0, np.nan]
    alpha = np.column_stack([a0, 1.0 - a0])
    alpha[4, 1] = np.nan
    p = PB_K + 0.5 * rng.normal(size=G)
    fl, rho = ghost_fluid_density(p, alpha, EOS_K, np.empty(G, np.int32),
                                        np.empty(G))
    fl_ref = np.argmax(alpha, axis=1).astype(np.int32)  # the stepper's _ghost_fluid
    rho_ref = np.asarray(density(p, RHO0_K[fl_ref], C_K[fl_ref], GAMMA_K[fl_ref], PB_K), float)
    assert np.array_equal(fl, fl_ref) and fl[0] == 0 and fl[4] == 1
    assert np.array_equal(rho, rho_ref)
    # one fluid
    fl1, rho1 = ghost_fluid_density(p, np.ones((G, 1)), EosTable(RHO0_K[:1], C_K[:1], GAMMA_K[:1], PB_K),
                                          np.empty(G, np.int32), np.empty(G))
    assert not fl1.any() and np.array_equal(rho1, density(p, RHO0_K[0], C_K[0], GAMMA_K[0], PB_K))


def test_set_ghost_rows_equals_fancy_assignment():
    rng = np.random.default_rng(8)
    N, G = 900, 120
    u, fluid = rng.normal(size=(N, 2)), rng.integers(0, 2, N).astype(np.int32)
    rho, m = rng.uniform(1, 2, N), rng.uniform(1, 2, N)
    rows = np.arange(10, 10 + G // 2)
    gi = rng.choice(G, len(rows), replace=False)
    u_g, fl_g = rng.normal(size=(G, 2)), rng.integers(0, 2, G).astype(np.int32)
    rho_g = rng.uniform(1, 2, G)
    area = 0.013
    ref = [a.copy() for a in (u, fluid, rho, m)]
    ref[0][rows] = u_g[gi]
    ref[1][rows] = fl_g[gi]
    ref[2][rows] = rho_g[gi]
    ref[3][rows] = ref[2][rows] * area
    set_ghost_rows(rows, gi, u_g, fl_g, rho_g, area, u, fluid, rho, m)
    for a, b in zip((u, fluid, rho, m), ref):
        assert np.array_equal(a, b)

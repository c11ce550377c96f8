"""Shepard interpolation: binned njit kernel against the all-pairs NumPy reference, and
its exactness (constants everywhere; linear fields where the weights are symmetric)."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from coupling.reference import shepard_reference
from hybrid.coupling.shepard import quintic_w, shepard

DX = 1.0 / 40
H = 3 * DX


def _lattice(nx: int, ny: int, lo=(0.0, 0.0)) -> np.ndarray:
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    return np.asarray(lo) + (np.column_stack([i.ravel(), j.ravel()]) + 0.5) * DX


@njit
def cubic_shape(q):
    return (1.0 - q) ** 3 if q < 1.0 else 0.0


@pytest.mark.parametrize("period", [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)])
@pytest.mark.parametrize("w", [quintic_w, cubic_shape], ids=["quintic", "cubic"])
def test_fast_matches_reference(period, w):
    rng = np.random.default_rng(1)
    x = (_lattice(40, 40) + rng.normal(0, 0.15 * DX, (1600, 2))) % 1.0
    vol = DX * DX * (1 + 0.2 * rng.random(1600))
    vals = np.column_stack([np.sin(2 * np.pi * x[:, 0]), np.cos(2 * np.pi * x[:, 1]), x[:, 0]])
    targets = rng.random((300, 2))
    box = ((0.0, 0.0), (1.0, 1.0))
    fast, wf = shepard(targets, x, vals, vol, H, w=w, box=box, period=period)
    ref, wr = shepard_reference(targets, x, vals, vol, H, w=w, period=period)
    np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-13)
    np.testing.assert_allclose(wf, wr, rtol=1e-13)
    s1, _ = shepard(targets, x, vals[:, 0], vol, H, w=w, box=box, period=period)
    assert s1.shape == (300,)
    np.testing.assert_allclose(s1, fast[:, 0], atol=1e-15)


def test_periodic_wrap_sees_particles_across_the_side():
    x = _lattice(40, 40)
    vol = np.full(len(x), DX * DX)
    v = np.where(x[:, 0] > 0.5, 1.0, 0.0)  # 1 on the right half only
    t = np.array([[0.5 * DX, 0.5]])
    plain, _ = shepard(t, x, v, vol, H, box=((0, 0), (1, 1)))
    wrapped, _ = shepard(t, x, v, vol, H, box=((0, 0), (1, 1)), period=(1.0, 0.0))
    assert plain[0] == 0.0
    # the three columns across x = 0 (1, 2, 3 dx away) against the nearer ones (0, 1, 2 dx)
    ref, _ = shepard_reference(t, x, v, vol, H, period=(1.0, 0.0))
    assert 0.1 < wrapped[0] < 0.5
    assert wrapped[0] == pytest.approx(ref[0], abs=1e-15)


def test_constants_exact_at_any_point():
    rng = np.random.default_rng(2)
    x = (_lattice(40, 40) + rng.normal(0, 0.2 * DX, (1600, 2))) % 1.0
    vol = DX * DX * (1 + rng.random(1600))
    t = rng.random((500, 2))
    out, w = shepard(t, x, np.full(1600, 3.7), vol, H, box=((0, 0), (1, 1)), period=(1.0, 1.0))
    assert np.all(w > 0)
    np.testing.assert_allclose(out, 3.7, rtol=2e-15)


def test_linear_exact_at_symmetric_points_of_a_full_lattice():
    x = _lattice(40, 40)
    vol = np.full(len(x), DX * DX)
    a, b, c = 0.3, -1.2, 2.5
    f = a + b * x[:, 0] + c * x[:, 1]
    inner = (np.arange(8, 32) + 0.5) * DX
    nodes = np.array([[p, q] for p in inner for q in inner])  # lattice points
    centres = nodes + 0.5 * DX  # centres of lattice cells
    for t in (nodes, centres):
        out, _ = shepard(t, x, f, vol, H)
        np.testing.assert_allclose(out, a + b * t[:, 0] + c * t[:, 1], rtol=0, atol=1e-13)


def test_linear_at_generic_points_is_zeroth_order_only():
    # Shepard is not first-order consistent: a generic point's error is the offset of
    # the weighted centroid; for the quintic on a full lattice it is small but not zero
    rng = np.random.default_rng(3)
    x = _lattice(40, 40)
    vol = np.full(len(x), DX * DX)
    t = 0.3 + 0.4 * rng.random((200, 2))
    out, _ = shepard(t, x, x[:, 0], vol, H)
    err = np.abs(out - t[:, 0])
    assert err.max() < 1e-3 * DX
    assert err.max() > 1e-12


def test_half_space_at_segments_tangentially_exact():
    # particles only above y = 0.5 (the SPH side), targets on the interface
    x = _lattice(40, 20, lo=(0.0, 0.5))
    vol = np.full(len(x), DX * DX)
    t = np.column_stack([(np.arange(4, 36) + 0.5) * DX, np.full(32, 0.5)])  # away from x ends
    fx, _ = shepard(t, x, 2.0 + x[:, 0], vol, H)
    np.testing.assert_allclose(fx, 2.0 + t[:, 0], rtol=0, atol=1e-13)
    # normal direction: the value of the weighted centroid, about one dx into the SPH side
    fy, _ = shepard(t, x, x[:, 1], vol, H)
    assert np.all(fy - 0.5 > 0.5 * DX) and np.all(fy - 0.5 < 1.5 * DX)
    np.testing.assert_allclose(fy, fy[0], atol=1e-14)


def test_no_neighbour_gives_nan_and_zero_weight():
    x = _lattice(10, 10)
    out, w = shepard(np.array([[5.0, 5.0], [0.1, 0.1]]), x, np.ones(100), np.ones(100), H,
                     box=((0, 0), (10, 10)))
    assert np.isnan(out[0]) and w[0] == 0.0
    assert out[1] == pytest.approx(1.0) and w[1] > 0


def test_periodic_needs_a_box():
    with pytest.raises(ValueError, match="box"):
        shepard(np.zeros((1, 2)), np.zeros((1, 2)), np.ones(1), np.ones(1), H, period=(1.0, 0))



@pytest.mark.parametrize("period", [(0.0, 0.0), (1.0, 1.0)])
@pytest.mark.parametrize("F", [1, 2])
def test_shepard_particles_matches_gathered_values(F, period):
    """Straight from particle arrays (kinds filtered, p and V as stored) equals the
    gather-then-interpolate path bit for bit, and the all-pairs reference to round-off."""
    from hybrid.coupling.cells import PointGrid, periodic_images
    from coupling.reference import segment_values_reference
    from hybrid.coupling.shepard import shepard_particles
    from hybrid.eos import pressure

    rng = np.random.default_rng(5)
    cap, n = 2000, 1700
    x = (_lattice(40, 50)[:cap] + rng.normal(0, 0.15 * DX, (cap, 2))) % 1.0
    u = rng.normal(size=(cap, 2))
    rho = 1.0 + 0.05 * rng.normal(size=cap)
    m = DX * DX * rho
    fluid = rng.integers(0, F, cap).astype(np.int32)
    kind = rng.integers(0, 4, cap).astype(np.int32)  # fluid, ghost, wall, deactivated
    kinds = np.array([0, 1], dtype=np.int32)
    rho0, c, gamma, p_b = np.array([1.0, 2.0])[:F], np.array([10.0, 12.0])[:F], np.array([7.0, 1.4])[:F], 0.3
    p = pressure(rho, rho0[fluid], c[fluid], gamma[fluid], p_b)  # what the solver stores
    V = m / rho
    targets = rng.random((200, 2)) * [1.0, 0.3]  # a band: many particles out of reach
    box = ((0.0, 0.0), (1.0, 1.0))
    rows = np.flatnonzero(np.isin(kind[:n], kinds))
    fast, wf = shepard_particles(targets, rows, x, u, p, V, fluid, F, H, box, period)
    # the binning computed once and passed (as the stepper does): the same bits
    from hybrid.coupling.shepard import shepard_grid

    pre = shepard_particles(targets, rows, x, u, p, V, fluid, F, H, box, period,
                            shepard_grid(box, H, period))
    assert np.array_equal(pre[0], fast, equal_nan=True) and np.array_equal(pre[1], wf)
    xs, vals, vol = segment_values_reference(n, x, u, rho, m, fluid, kind, kinds, rho0, c,
                                             gamma, p_b, F)
    assert len(xs) == np.count_nonzero(kind[:n] <= 1) and np.all(vals[:, 3:].sum(axis=1) == 1)
    gathered, wg = shepard(targets, xs, vals, vol, H, box=box, period=period)
    assert np.array_equal(fast, gathered, equal_nan=True) and np.array_equal(wf, wg)
    ref, wr = shepard_reference(targets, xs, vals, vol, H, period=period)
    np.testing.assert_allclose(fast, ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(wf, wr, rtol=1e-13)
    # the grid's rows (near a target or its periodic images) give the same bits
    grid = PointGrid(periodic_images(targets, period), H)
    near = grid.rows(x, n, kind, kinds)
    assert len(near) < len(rows) and set(near) <= set(rows)
    pruned = shepard_particles(targets, near, x, u, p, V, fluid, F, H, box, period)
    assert np.array_equal(pruned[0], fast, equal_nan=True) and np.array_equal(pruned[1], wf)
    x[rows[0]] = (1.5, 0.5)
    with pytest.raises(ValueError, match="outside box"):
        shepard_particles(targets, rows, x, u, p, V, fluid, F, H, box, period)

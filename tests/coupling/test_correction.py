"""The corrective increments ``delta m**`` (seed III.B): the rule moving increments to
the fluid's side, and the invariants of their placement (mass per segment and fluid,
nobody filled past ``m_max``, no birth within the clearance)."""

import numpy as np
import pytest

from coupling.layouts import DX, random_layer
from hybrid.coupling.candidates import Candidates, Rules, births_buffer
from hybrid.coupling.cells import candidate_grid
from hybrid.coupling.correction import place_increments, redistribute

CLEARANCE, GAP, RADIUS = 0.6 * DX, 0.5 * DX, 2.0 * DX


def grid(cand, x):
    return (RADIUS, *candidate_grid(cand, x, RADIUS))


def place(imbalance, pending, cand, x, col, depth, fluid, m, m0, r_s, n_s):
    """``place_increments`` with the exchange's fractions; returns the births
    ``(segment, fluid, mass)`` and the drained flags (``pending``, ``m`` in place)."""
    S, F = imbalance.shape
    out = births_buffer(S * F)
    drained = np.zeros(len(cand), dtype=np.bool_)
    C = Candidates(cand, x, fluid, m, col, depth, drained, grid(cand, x))
    R = Rules(0.01 * m0, m0, 0.1 * m0, DX, CLEARANCE, GAP, RADIUS)
    k = place_increments(imbalance, pending, C, r_s, n_s, R, out)
    return (out.seg[:k], out.fluid[:k], out.mass[:k]), drained


def isolated_segments(seed, S=12, per=6):
    """Segments on y = 0 (normal -y out of the SPH) 8 dx apart, each but every fourth
    with ``per`` particles of both fluids within 2 dx above it, in its column: what a
    segment's increments reach is its own (and the empty ones give births)."""
    rng = np.random.default_rng(seed)
    m0 = np.array([1.0, 2.0]) * DX * DX
    r_s = np.column_stack([8 * DX * np.arange(S), np.zeros(S)])
    full = [s for s in range(S) if s % 4 != 1]
    x = np.concatenate([r_s[s] + np.column_stack([rng.uniform(-0.45, 0.45, per),
                                                  rng.uniform(0.2, 2.0, per)]) * DX
                        for s in full])
    col = np.repeat(full, per).astype(np.int64)
    depth = x[:, 1].copy()
    fluid = rng.integers(0, 2, len(x)).astype(np.int64)
    m = rng.uniform(0.05, 1.0, len(x)) * m0[fluid]
    imbalance = rng.normal(0, 0.8, (S, 2)) * m0
    imbalance[::3] = np.abs(imbalance[::3]) + 1.5 * m0  # more than the column can take
    imbalance[1::4] = np.abs(imbalance[1::4]) + 0.5 * m0  # births on the empty ones
    pending = rng.normal(0, 0.05, (S, 2)) * m0
    n_s = np.tile([0.0, -1.0], (S, 1))
    return (imbalance, pending, np.arange(len(x), dtype=np.int64), x, col, depth, fluid, m, m0,
            r_s, n_s)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_mass_per_segment_and_fluid_is_placed_exactly(seed):
    """What a segment and fluid hand out (increment and pending) is what their particles
    gain plus what is born plus what waits, to round-off."""
    imbalance, pending, cand, x, col, depth, fluid, m, m0, r_s, n_s = isolated_segments(seed)
    given = imbalance + pending
    m1, pend = m.copy(), pending.copy()
    births, drained = place(imbalance.copy(), pend, cand, x, col, depth, fluid, m1, m0, r_s,
                            n_s)
    S = len(r_s)
    gained = np.zeros((S, 2))
    np.add.at(gained, (col, fluid), m1 - m)
    born = np.zeros((S, 2))
    np.add.at(born, (births[0], births[1]), births[2])
    np.testing.assert_allclose(gained + born + pend, given, rtol=0, atol=1e-15 * m0.max())
    assert len(births[0]) > 0 and drained.any() and (m1 > m).any()
    assert np.all(m1[drained] == 0.0)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_nobody_is_filled_past_m_max_where_births_crowd_nobody(seed):
    """With every particle deeper than the clearance and farther than the gap from any
    birth's centre, no particle ends heavier than ``max(m_before, m_max)`` and every
    birth is between ``m_create`` and ``m_max``."""
    imbalance, pending, cand, x, col, depth, fluid, m, m0, r_s, n_s = isolated_segments(seed)
    x[:, 1] = np.maximum(x[:, 1], 1.1 * DX)  # centre of a birth of m0: 0.5 dx deep
    depth = x[:, 1].copy()
    m1 = m.copy()
    births, _ = place(imbalance.copy(), pending.copy(), cand, x, col, depth, fluid, m1, m0,
                      r_s, n_s)
    assert np.all(m1 <= np.maximum(m, m0[fluid]))
    k = births[1]
    assert len(k) > 0
    assert np.all(births[2] <= m0[k]) and np.all(births[2] >= 0.1 * m0[k])


@pytest.mark.parametrize("seed", [0, 2, 3])
def test_no_birth_within_the_clearance(seed):
    """On a layer with births, drains and crowding: no particle left (of either fluid)
    lies within the clearance of a birth's segment midpoint nor within the gap of its
    centre, half its cuboid height inside."""
    imbalance, pending, cand, x, col, depth, fluid, m, m0, r_s, n_s = random_layer(seed)
    m1 = m.copy()
    births, drained = place(imbalance.copy(), pending.copy(), cand, x, col, depth, fluid, m1,
                            m0, r_s, n_s)
    assert len(births[0]) > 0
    live = x[cand[~drained]]
    for s, k, mass in zip(*births):
        centre = r_s[s] - n_s[s] * 0.5 * mass / m0[k] * DX
        assert np.min(np.linalg.norm(live - r_s[s], axis=1)) >= CLEARANCE
        assert np.min(np.linalg.norm(live - centre, axis=1)) >= GAP
    # and the crowded segments of the layer (full particles 0.3 dx inside) got none
    assert not set(range(22, len(r_s), 2)) & set(births[0].tolist())


def test_inflow_fills_the_nearest_particle_that_is_not_full():
    """A full front and a half-filled particle behind it in the same column: an inflow of
    0.3 m0 goes to the half-filled one (the nearest eligible particle), nothing is
    created; 0.7 m0 fills it and the 0.2 m0 left creates a particle (the front is
    0.7 dx deep: nobody within the 0.6 dx clearance of the midpoint)."""
    m0 = DX * DX
    cand = np.array([0, 1], dtype=np.int64)
    x = np.array([[0.5, 0.7], [0.5, 1.2]]) * DX
    col = np.array([0, 0], dtype=np.int64)
    depth = np.array([0.7, 1.2]) * DX
    fluid = np.zeros(2, dtype=np.int64)
    r_s, n_s = np.array([[0.5 * DX, 0.0]]), np.array([[0.0, -1.0]])
    R = Rules(np.array([0.01 * m0]), np.array([m0]), np.array([0.1 * m0]), DX, 0.6 * DX,
              0.5 * DX, 2.0 * DX)
    for inflow, m_back, created in ((0.3, 0.8, 0), (0.7, 1.0, 1)):
        m = np.array([1.0, 0.5]) * m0
        out = births_buffer(1)
        C = Candidates(cand, x, fluid, m, col, depth, np.zeros(2, dtype=np.bool_),
                       grid(cand, x))
        k = place_increments(np.array([[inflow * m0]]), np.zeros((1, 1)), C, r_s, n_s, R, out)
        assert k == created
        np.testing.assert_allclose(m / m0, [1.0, m_back], rtol=1e-14)
        if created:
            np.testing.assert_allclose(out.mass[0] / m0, 0.2, rtol=1e-12)


def test_redistribute_moves_increment_to_the_fluid_side():
    S = 9
    r = np.column_stack([np.arange(S) * 1.0, np.zeros(S)])
    t = np.tile([1.0, 0.0], (S, 1))
    a1 = np.array([0, 0, 0, 0, 0.2, 0.7, 1, 1, 1.0])
    alpha = np.column_stack([1 - a1, a1])
    imb = np.zeros((S, 2))
    imb[4, 1] = 0.3  # fluid 1 increment on a segment with alpha_1 = 0.2
    imb[5, 0] = 0.1  # fluid 0 increment on a segment with alpha_0 = 0.3
    before = imb.sum(axis=0)
    redistribute(imb, alpha, r, t, 3.0)
    assert imb[4, 1] == 0 and imb[5, 1] == pytest.approx(0.3)  # nearest with alpha_1 >= .5
    assert imb[5, 0] == 0 and imb[4, 0] == pytest.approx(0.1)
    assert np.allclose(imb.sum(axis=0), before, rtol=0, atol=1e-15)


def test_redistribute_moves_no_farther_than_the_neighbourhood():
    """A thin layer of fluid 1 (``alpha_1 = 0.3``) along the boundary, fluid 1's majority
    only far away: its increments stay where they arrive instead of piling up on the
    distant segment (the Kelvin–Helmholtz band-edge loss)."""
    S = 12
    r = np.column_stack([np.arange(S) * 1.0, np.zeros(S)])
    t = np.tile([1.0, 0.0], (S, 1))
    a1 = np.full(S, 0.3)
    a1[-1] = 0.9
    alpha = np.column_stack([1 - a1, a1])
    imb = np.zeros((S, 2))
    imb[:6, 1] = 0.1
    redistribute(imb, alpha, r, t, 3.0)
    np.testing.assert_array_equal(imb[:6, 1], 0.1)          # 5 or more segments away
    imb2 = np.zeros((S, 2))
    imb2[9, 1] = 0.1                                         # 2 segments from the majority
    redistribute(imb2, alpha, r, t, 3.0)
    assert imb2[9, 1] == 0.0 and imb2[11, 1] == pytest.approx(0.1)

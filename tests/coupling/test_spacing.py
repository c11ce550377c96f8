"""Keeping interface particles apart: the cell-grid searches equal brute force, the
merge of close pairs equals its plain reference and conserves mass and momentum, and
the crowding test for births."""

import numpy as np
import pytest

from hybrid.coupling.cells import candidate_grid, nearest_of_fluid
from hybrid.coupling.columns import fill_around
from hybrid.coupling.particle_count import crowded, merge_close
from coupling.reference import merge_close_reference

DX = 1.0 / 40


def scattered(seed, N=600, C=300):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 20 * DX, (N, 2))
    cand = rng.permutation(N)[:C].astype(np.int64)
    x[cand[:10]] = x[cand[10:20]]  # equal distances on purpose
    fluid = rng.integers(0, 2, N).astype(np.int64)
    m0 = np.array([1.0, 2.0]) * DX * DX
    m = rng.uniform(0.1, 1.2, N) * m0[fluid]
    skip = rng.random(C) < 0.1
    return rng, x, cand, fluid, m0, m, skip


def brute_nearest(p, k, cand, x, fluid, skip, radius, not_full, m, m_max, exclude):
    best = [(float(((x[cand[c]] - p) ** 2).sum()), c) for c in range(len(cand))
            if cand[c] != exclude and not skip[c] and (k < 0 or fluid[cand[c]] == k)
            and not (not_full and m[cand[c]] >= m_max[k])]
    best = [b for b in best if b[0] < radius * radius]
    return min(best)[1] if best else -1


@pytest.mark.parametrize("seed", [0, 1])
def test_nearest_of_fluid_equals_brute_force(seed):
    rng, x, cand, fluid, m0, m, skip = scattered(seed)
    h = 2 * DX
    grid = candidate_grid(cand, x, h)
    points = np.vstack([rng.uniform(-3 * DX, 23 * DX, (300, 2)), x[cand[:20]]])
    hits = 0
    for p in points:
        for radius in (0.5 * DX, 0.6 * DX, 2 * DX):
            for not_full in (False, True):
                k = int(rng.integers(0 if not_full else -1, 2))  # -1: any fluid
                ex = int(cand[rng.integers(0, len(cand))])
                a = nearest_of_fluid(p, k, cand, x, fluid, skip, radius, not_full, m, m0, ex,
                                     h, *grid)
                b = brute_nearest(p, k, cand, x, fluid, skip, radius, not_full, m, m0, ex)
                assert a == b
                hits += a >= 0
    assert hits > 500


def test_fill_around_gives_to_the_nearest_not_full_and_keeps_the_rest():
    cand = np.arange(3, dtype=np.int64)
    x = np.array([[0.3, 0.0], [1.0, 0.0], [1.5, 0.0]]) * DX
    fluid = np.zeros(3, dtype=np.int64)
    m0 = np.array([DX * DX])
    m = np.array([1.0, 0.4, 0.9]) * m0  # the nearest is full
    grid = candidate_grid(cand, x, 2 * DX)
    left = fill_around(0.8 * m0[0], np.zeros(2), 0, cand, x, fluid, m, m0, 2 * DX,
                       np.zeros(3, dtype=np.bool_), -1, 2 * DX, *grid)
    np.testing.assert_allclose(m / m0, [1.0, 1.0, 1.0], rtol=1e-14)
    np.testing.assert_allclose(left / m0[0], 0.1, rtol=1e-12)


def test_a_birth_is_crowded_by_a_shallow_particle_or_one_near_its_centre():
    """Segment at the origin, SPH above (n = -y out of it). A particle 0.55 dx above the
    midpoint crowds any birth (clearance 0.6 dx); one 0.95 dx above crowds a birth of
    m0 (centre 0.5 dx inside, gap 0.5 dx) but not one of 0.2 m0 (centre 0.1 dx inside);
    one 1.05 dx above crowds neither. A particle of the other fluid crowds the same."""
    r_s, n_s = np.zeros((1, 2)), np.array([[0.0, -1.0]])
    m0 = np.array([DX * DX])
    for y, want_full, want_light in ((0.55, True, True), (0.95, True, False),
                                     (1.05, False, False)):
        x = np.array([[0.0, y * DX]])
        cand = np.zeros(1, dtype=np.int64)
        grid = candidate_grid(cand, x, 2 * DX)
        for other in (0, 1):  # the particle's fluid: the birth's (0) or the other one
            args = (cand, x, np.full(1, other, np.int64), np.zeros(1, np.bool_), m0.copy(),
                    np.array([m0[0], m0[0]]), r_s, n_s, DX, 0.6 * DX, 0.5 * DX, 2 * DX, *grid)
            assert (crowded(0, 0, m0[0], *args) == 0) == want_full
            assert (crowded(0, 0, 0.2 * m0[0], *args) == 0) == want_light


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_merge_close_equals_reference_and_conserves(seed):
    rng = np.random.default_rng(seed)
    # clusters: pairs and triples closer than the gap, and loners
    base = rng.uniform(0, 15 * DX, (120, 2))
    x = np.vstack([base, base[:60] + rng.normal(0, 0.2 * DX, (60, 2)),
                   base[:15] + rng.normal(0, 0.2 * DX, (15, 2))])
    N = len(x)
    fluid = rng.integers(0, 2, N).astype(np.int64)
    m = rng.uniform(0.2, 1.0, N) * np.array([1.0, 2.0])[fluid] * DX * DX
    m[5] = m[125]  # an equal-mass pair: the later one goes
    u = rng.normal(0, 1, (N, 2))
    cand = np.arange(N, dtype=np.int64)
    out = []
    for fn in (merge_close, merge_close_reference):
        xx, uu, mm = x.copy(), u.copy(), m.copy()
        skip = np.zeros(N, dtype=np.bool_)
        skip[3] = True  # flagged before (drained): takes no part
        n = fn(cand, xx, uu, fluid, mm, 0.5 * DX, skip, *((2 * DX,) if fn is merge_close else ()))
        out.append((n, xx, uu, mm, skip))
    for a, b in zip(*out):
        assert np.array_equal(a, b)
    n, xx, uu, mm, skip = out[0]
    assert n > 20
    live = ~skip
    live[3] = True
    for k in (0, 1):
        f = fluid == k
        assert np.isclose(mm[f & live].sum(), m[f].sum(), rtol=1e-13)
        np.testing.assert_allclose((mm[f & live, None] * uu[f & live]).sum(0),
                                   (m[f, None] * u[f]).sum(0), rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose((mm[f & live, None] * xx[f & live]).sum(0),
                                   (m[f, None] * x[f]).sum(0), rtol=1e-12)
    # no two live particles of one fluid closer than the gap (the flagged one aside)
    keep = np.flatnonzero(~skip)
    d2 = ((xx[keep, None] - xx[None, keep]) ** 2).sum(-1)
    same = fluid[keep, None] == fluid[None, keep]
    np.fill_diagonal(d2, np.inf)
    assert d2[same].min() >= (0.5 * DX) ** 2

"""The particle-count rules: births that crowd nobody, the excess of heavy particles,
the merges (one kernel, mass and momentum conserved; the same over ranks as serially)
and the new particles' places."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from coupling.layouts import DX, random_layer
from coupling.reference import merge_close_reference, split_excess_reference
from hybrid.coupling.candidates import Candidates, Rules, births_buffer
from hybrid.coupling.cells import candidate_grid
from hybrid.coupling.particle_count import (crowded, light_rows, merge_close, merge_light,
                                            merge_light_distributed, merge_pair,
                                            new_particles, split_excess)
from hybrid.sph.particles import FLUID, GHOST, Particles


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
        grid = (2 * DX, *candidate_grid(cand, x, 2 * DX))
        R = Rules(0.01 * np.array([m0[0], m0[0]]), np.array([m0[0], m0[0]]),
                  0.1 * np.array([m0[0], m0[0]]), DX, 0.6 * DX, 0.5 * DX, 2 * DX)
        for other in (0, 1):  # the particle's fluid: the birth's (0) or the other one
            C = Candidates(cand, x, np.full(1, other, np.int64), m0.copy(), np.zeros(1, np.int64),
                           np.zeros(1), np.zeros(1, np.bool_), grid)
            assert (crowded(0, 0, m0[0], C, r_s, n_s, R) == 0) == want_full
            assert (crowded(0, 0, 0.2 * m0[0], C, r_s, n_s, R) == 0) == want_light
            skipped = C._replace(skip=np.ones(1, np.bool_))  # a flagged particle crowds nobody
            assert crowded(0, 0, m0[0], skipped, r_s, n_s, R) == -1


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_split_excess_equals_its_reference(seed):
    _, _, cand, x, col, depth, fluid, m, m0, r_s, n_s = random_layer(seed)
    S, F, C = len(r_s), 2, len(cand)
    rng = np.random.default_rng(seed + 10)
    skip = rng.random(C) < 0.1
    # some heavy ones belong to the empty segments' columns, 0.8 dx deep: births there
    heavy = np.flatnonzero(m[cand] > m0[fluid[cand]])[:6]
    col[heavy] = np.arange(23, 23 + 2 * len(heavy), 2) % S
    depth[heavy] = 0.8 * DX
    # a short fill radius leaves excess to be born (the grid's cells stay 2 dx)
    args = (m0 * 0.01, m0, r_s, n_s, DX, 0.6 * DX, 0.5 * DX, 0.7 * DX)
    R = Rules(m0 * 0.01, m0, m0 * 0.1, DX, 0.6 * DX, 0.5 * DX, 0.7 * DX)
    grid = (2.0 * DX, *candidate_grid(cand, x, 2.0 * DX))
    res = []
    for fast in (True, False):
        born = np.zeros((S, F), dtype=np.bool_)
        born[::7, 0] = True
        out = births_buffer(C)
        mm = m.copy()
        if fast:
            k = split_excess(Candidates(cand, x, fluid, mm, col, depth, skip, grid), r_s, n_s,
                             R, born, out)
        else:
            k = split_excess_reference(cand, x, col, depth, fluid, mm, *args, skip, born, *out)
        res.append((k, mm, born, out.seg[:k], out.fluid[:k], out.mass[:k]))
    for a, b in zip(*res):
        assert np.array_equal(a, b)
    heavy = m[cand] > m0[fluid[cand]]
    assert res[0][0] > 0 and heavy.sum() > 5
    assert np.isclose(res[0][1][cand].sum() + res[0][5].sum(), m[cand].sum(), rtol=1e-13)


def test_merge_pair_conserves_mass_and_momentum():
    x = np.array([[0.0, 0.0], [1.0, 2.0]])
    u = np.array([[1.0, 0.0], [0.0, -1.0]])
    m = np.array([3.0, 1.0])
    merge_pair(x, u, m, 0, 1)
    assert m[0] == 4.0 and m[1] == 0.0
    assert np.array_equal(x[0], [0.25, 0.5]) and np.array_equal(u[0], [0.75, -0.25])


def test_new_particles_sum_per_segment_and_fluid_and_touch_the_boundary():
    r_s = np.array([[0.0, 0.0], [1.0, 0.0]])
    n_s = np.tile([0.0, -1.0], (2, 1))
    area = np.full(2, 0.1)
    rho_s = np.array([[1.0, 2.0], [1.0, 2.0]])
    u_s = np.array([[0.0, 1.0], [0.5, 1.0]])
    x, u, rho, m, fl = new_particles(np.array([1, 0, 1]), np.array([1, 0, 1]),
                                     np.array([0.004, 0.01, 0.006]), r_s, n_s, area, rho_s, u_s)
    assert list(fl) == [1, 0] and np.allclose(m, [0.01, 0.01]) and list(rho) == [2.0, 1.0]
    # half the cuboid height m / (rho A) inside
    assert np.allclose(x, [[1.0, 0.025], [0.0, 0.05]]) and np.array_equal(u, u_s[[1, 0]])
    empty = new_particles(np.zeros(0, int), np.zeros(0, int), np.zeros(0), r_s, n_s, area,
                          rho_s, u_s)
    assert [len(a) for a in empty] == [0] * 5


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


def light_cloud(seed, n=400, light_share=0.3):
    """Fluid particles of two fluids in the unit square, some light; segments on
    y = 0.5 (so some light ones are far from them and merge)."""
    rng = np.random.default_rng(seed)
    P = Particles(n + 10)
    x = rng.uniform(0.0, 1.0, (n, 2))
    fl = rng.integers(0, 2, n).astype(np.int32)
    m = np.where(rng.uniform(size=n) < light_share, rng.uniform(0.05, 0.45, n), 1.0)
    P.append(x, rng.normal(size=(n, 2)), np.ones(n), m * 1e-3, fl, FLUID)
    P.append(rng.uniform(0.0, 1.0, (5, 2)), np.zeros((5, 2)), np.ones(5), np.ones(5) * 1e-4,
             np.zeros(5, np.int32), GHOST)
    seg = np.column_stack([np.linspace(0.0, 1.0, 40), np.full(40, 0.5)])
    return P, cKDTree(seg)


def _copy(P):
    Q = Particles(P.capacity)
    n = P.n
    Q.append(P.x[:n], P.u[:n], P.rho[:n], P.m[:n], P.fluid[:n], P.kind[:n], gid=P.gid[:n])
    return Q


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_replicated_merge_is_the_serial_merge(seed):
    """One rank: the table replay (k nearest, chains of merges, particles queried again
    after an earlier merge moved them) gives merge_light's result bit for bit."""
    P, tree = light_cloud(seed)
    Q = _copy(P)
    m0 = np.array([1e-3, 1e-3])
    merged = merge_light(P, tree, m0, reach=0.05)
    assert merged > 20
    remove, changed, total, notes = merge_light_distributed(None, Q, tree, m0, reach=0.05,
                                                            note="x")
    assert len(remove) == total == merged and notes == ["x"]
    for r, v in changed.items():
        Q.x[r], Q.u[r], Q.m[r] = v[0:2], v[2:4], v[4]
    keep = np.ones(Q.n, dtype=bool)
    keep[remove] = False
    for k in ("x", "u", "m", "gid", "fluid", "kind"):
        assert np.array_equal(getattr(Q, k)[: Q.n][keep], getattr(P, k)[: P.n]), k


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
@pytest.mark.parametrize("light_share", [0.03, 0.3])
def test_merge_by_passes_is_the_kd_tree_merge(seed, light_share, monkeypatch):
    """The passes over the rows (a few light particles) and the KD-tree (many) merge
    the same pairs in the same order: equal particle arrays, bit for bit."""
    import hybrid.coupling.particle_count as pc

    m0 = np.array([1e-3, 1e-3])
    out = []
    for limit in (10**9, 0):
        P, tree = light_cloud(seed, light_share=light_share)
        monkeypatch.setattr(pc, "PASSES_UP_TO", limit)
        out.append((merge_light(P, tree, m0, reach=0.05), P))
    (n_a, A), (n_b, B) = out
    assert n_a == n_b and n_a > (20 if light_share > 0.1 else 2)
    for k in ("x", "u", "m", "gid", "fluid", "kind"):
        assert np.array_equal(getattr(A, k)[: A.n], getattr(B, k)[: B.n]), k


def test_merge_with_nothing_light_changes_nothing():
    P, tree = light_cloud(5, light_share=0.0)
    remove, changed, total, _ = merge_light_distributed(None, P, tree, np.array([1e-3, 1e-3]),
                                                        0.05)
    assert len(remove) == 0 and changed == {} and total == 0


def test_light_rows_equal_numpy():
    rng = np.random.default_rng(4)
    n = 500
    kind = rng.integers(0, 3, n + 20).astype(np.int32)
    fluid = rng.integers(0, 2, n + 20).astype(np.int32)
    m = rng.uniform(0, 2e-3, n + 20)
    limit = np.array([0.5e-3, 1e-3])
    got = light_rows(kind, fluid, m, n, 1, limit)
    want = np.flatnonzero((kind[:n] == 1) & (m[:n] < limit[fluid[:n]]))
    assert np.array_equal(got, want) and len(want) > 50

"""The cell grid: the segment grid against all pairs and the KD-tree, the candidates'
nearest search against brute force."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from coupling.layouts import interface, near_interface
from coupling.reference import nearest_d2_reference
from hybrid.coupling.cells import PointGrid, candidate_grid, nearest_of_fluid


def kh_like(dx):
    """Two rows of segment midpoints and the particle lattice around them (ties on the
    lattice: many particles exactly at the bound)."""
    xs = (np.arange(round(1 / dx)) + 0.5) * dx
    r = np.concatenate([np.column_stack([xs, np.full(len(xs), 0.25)]),
                        np.column_stack([xs, np.full(len(xs), 0.75)])])
    ys = 0.25 + (np.arange(-6, round(0.5 / dx) + 6) + 0.5) * dx
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    return r, np.column_stack([X.ravel(), Y.ravel()])


@pytest.mark.parametrize("seed", [0, 1])
def test_matches_all_pairs_on_random_points(seed):
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.2, 0.8, (57, 2))
    x = rng.uniform(-0.2, 1.2, (3000, 2))
    radius = 0.07
    fast = PointGrid(r, radius).d2(x)
    assert np.array_equal(fast, nearest_d2_reference(x, r, radius))
    assert np.isfinite(fast).sum() > 100 and np.isinf(fast).sum() > 100


def test_a_single_row_of_points():
    """All points on one line: the grid is one cell thick across it."""
    r = np.column_stack([np.linspace(0, 1, 30), np.full(30, 0.5)])
    x = np.random.default_rng(3).uniform(-0.5, 1.5, (2000, 2))
    assert np.array_equal(PointGrid(r, 0.1).d2(x), nearest_d2_reference(x, r, 0.1))


@pytest.mark.parametrize("dx", [1 / 48, 1 / 120])
def test_selects_what_the_kd_tree_selects_on_the_lattice(dx):
    """``d2 < b^2`` is the KD-tree's ``distance_upper_bound = b`` (strict), ties included,
    and ``sqrt(d2)`` its distance."""
    r, x = kh_like(dx)
    bound = 1.5 * dx + dx
    grid = PointGrid(r, bound)
    d2 = grid.d2(x)
    dist, _ = cKDTree(r).query(x, k=1, distance_upper_bound=bound)
    sel = d2 < bound * bound
    assert np.array_equal(sel, np.isfinite(dist))
    assert np.array_equal(np.sqrt(d2[sel]), dist[sel])
    # some lattice points sit at the bound to round-off: the tie case was exercised
    near_tie = np.abs(np.sqrt(nearest_d2_reference(x, r, 2 * bound)) - bound) < 1e-12 * bound
    assert near_tie.any()


def test_prefix_and_buffer_reuse():
    r, x = kh_like(1 / 24)
    grid = PointGrid(r, 0.1)
    full = grid.d2(x).copy()
    part = grid.d2(x, 100)
    assert len(part) == 100 and np.array_equal(part, full[:100])


def test_rows_hold_every_particle_within_radius_of_a_periodic_image():
    from hybrid.coupling.cells import periodic_images

    rng = np.random.default_rng(7)
    r = rng.random((40, 2)) * [1.0, 0.18] + [0.0, 0.8]  # a band at the top side
    x = rng.random((4000, 2))
    kind = rng.integers(0, 4, 4000).astype(np.int32)
    kinds = np.array([0, 1], dtype=np.int32)
    radius = 0.06
    rows = PointGrid(periodic_images(r, (1.0, 1.0)), radius).rows(x, 3500, kind, kinds)
    d = x[:3500, None, :] - r[None, :, :]
    d -= np.rint(d)  # minimum image, period 1
    close = np.flatnonzero(((d**2).sum(-1) < radius**2).any(axis=1) & (kind[:3500] <= 1))
    assert np.all(np.diff(rows) > 0) and np.all(kind[rows] <= 1) and np.all(rows < 3500)
    assert set(close) <= set(rows) and len(rows) < 0.7 * 3500
    assert np.any(x[close, 1] < 0.1)  # some are seen only through the periodic wrap


def test_near_lists_one_pass_equals_reference_and_fits_its_buffer():
    """The one-pass lists against the all-pairs reference, on clustered points (the
    buffer bound is the fullest 3x3 block) with some full rows."""
    from coupling.reference import near_lists_reference
    from hybrid.coupling.cells import block_max

    rng = np.random.default_rng(7)
    r = np.concatenate([rng.uniform(0, 1, (150, 2)), 0.5 + 0.01 * rng.normal(size=(50, 2))])
    g = PointGrid(r, 0.07)
    xc = np.concatenate([rng.uniform(-0.1, 1.1, (400, 2)), 0.5 + 0.02 * rng.normal(size=(60, 2))])
    full = rng.random(len(xc)) < 0.05
    ptr, idx = g.lists(xc, full)
    ref_ptr, ref_idx = near_lists_reference(xc, r, g.radius**2, full)
    assert np.array_equal(ptr, ref_ptr) and np.array_equal(idx, ref_idx)
    counts = np.diff(ptr)[~full]
    assert counts.max() <= g.block_max == block_max(g.start, g.nx, g.ny)
    assert counts.max() >= 40  # the cluster's block is the fullest: the bound is reached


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
                                     (h, *grid))
                b = brute_nearest(p, k, cand, x, fluid, skip, radius, not_full, m, m0, ex)
                assert a == b
                hits += a >= 0
    assert hits > 500


def test_near_lists_hold_every_point_within_radius_ascending():
    r, n, t, area = interface(False)
    rng = np.random.default_rng(0)
    x = near_interface(rng, r, n, 500)
    grid = PointGrid(r, 2.5 * DX)
    full = rng.random(500) < 0.1
    ptr, idx = grid.lists(x, full)
    d2 = ((x[:, None, :] - r[None, :, :]) ** 2).sum(axis=-1)
    for c in range(len(x)):
        row = idx[ptr[c]:ptr[c + 1]]
        want = np.arange(len(r)) if full[c] else np.flatnonzero(d2[c] < grid.radius**2)
        assert np.array_equal(row, want)
    assert (ptr[1:] - ptr[:-1])[~full].max() < len(r) // 4  # short lists, the point

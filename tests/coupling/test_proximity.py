"""The segment-proximity grid against all pairs and against the KD-tree it replaces."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from hybrid.coupling.proximity import PointGrid, nearest_d2_reference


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
    from hybrid.coupling.proximity import periodic_images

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
    from hybrid.coupling.proximity import PointGrid, block_max, near_lists_reference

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

"""The fast inside test equals ``signed_distance <= 0`` everywhere, boundaries included."""

import numpy as np
import pytest

from hybrid.coupling.region import inside_test
from hybrid.scene import Box, Disc


def points(rng, shape):
    (lo, hi) = shape.bounds()
    lo, hi = np.asarray(lo), np.asarray(hi)
    x = rng.uniform(lo - 0.3, hi + 0.3, (20000, 2))
    # points on the boundary and one ulp either side of it
    if isinstance(shape, Box):
        edge = np.column_stack([rng.uniform(lo[0], hi[0], 500), np.full(500, hi[1])])
        side = np.column_stack([np.full(500, lo[0]), rng.uniform(lo[1], hi[1], 500)])
        b = np.vstack([edge, side, [lo, hi, [lo[0], hi[1]]]])
    else:
        a = rng.uniform(0, 2 * np.pi, 1000)
        b = np.asarray(shape.center) + shape.radius * np.column_stack([np.cos(a), np.sin(a)])
    return np.vstack([x, b, np.nextafter(b, np.inf), np.nextafter(b, -np.inf)])


@pytest.mark.parametrize("shape", [Box((0.0, 0.25), (1.0, 0.75)), Box((-0.3, 0.1), (0.2, 0.9)),
                                   Disc((0.5, 0.5), 0.3)], ids=["kh", "box", "disc"])
def test_inside_equals_signed_distance(shape):
    x = points(np.random.default_rng(4), shape)
    exact = shape.signed_distance(x) <= 0.0
    fast = inside_test(shape)(x)
    assert fast.dtype == bool and np.array_equal(fast, exact)
    assert exact.any() and (~exact).any()


def test_rows_outside_box_are_the_fluid_rows_the_box_test_rejects():
    from hybrid.coupling.region import rows_outside_box

    shape = Box((0.0, 0.25), (1.0, 0.75))
    x = points(np.random.default_rng(6), shape)
    kind = np.random.default_rng(7).integers(0, 4, len(x)).astype(np.int32)
    n = len(x) - 100
    test = inside_test(shape)
    rows = rows_outside_box(x, kind, n, np.int32(0), *test.box)
    fluid = np.flatnonzero(kind[:n] == 0)
    want = fluid[~test(x[fluid])]
    # a superset of the fluid rows outside the region (the same but for points within
    # a subnormal distance of a side, which signed_distance rounds to 0, inside), and
    # asking inside() about those rows only gives exactly those outside
    assert len(want) > 100 and set(want) <= set(rows) and np.all(kind[rows] == 0)
    assert np.array_equal(rows[~test(x[rows])], want)

"""The columns of the segments (near segment lists against every segment) and the
filling of the particles around a point."""

import numpy as np
import pytest

from coupling.layouts import interface, near_interface
from hybrid.coupling.cells import all_lists, candidate_grid
from hybrid.coupling.columns import columns, fill_around
from hybrid.coupling.exchange import InterfaceExchange

DX = 1.0 / 40


@pytest.mark.parametrize("curved", [False, True], ids=["straight", "curved"])
def test_columns_near_equal_all(curved):
    r, n, t, area = interface(curved)
    rng = np.random.default_rng(1)
    N = 1500
    x = near_interface(rng, r, n, N)
    ex = InterfaceExchange(r, n, t, area, np.array([1.0, 2.0]), DX,
                           lambda p: np.ones(len(p), bool))
    assert ex._near
    near_c = ex._segment_lists(x, np.zeros(N))
    every = all_lists(N, len(r))
    c0 = columns(x, r, n, t, area, ex.reach, *near_c)
    c1 = columns(x, r, n, t, area, ex.reach, *every)
    assert np.array_equal(c0[0], c1[0]) and np.array_equal(c0[1], c1[1])
    assert np.count_nonzero(c0[0] >= 0) > 100


def test_fill_around_gives_to_the_nearest_not_full_and_keeps_the_rest():
    cand = np.arange(3, dtype=np.int64)
    x = np.array([[0.3, 0.0], [1.0, 0.0], [1.5, 0.0]]) * DX
    fluid = np.zeros(3, dtype=np.int64)
    m0 = np.array([DX * DX])
    m = np.array([1.0, 0.4, 0.9]) * m0  # the nearest is full
    grid = candidate_grid(cand, x, 2 * DX)
    left = fill_around(0.8 * m0[0], np.zeros(2), 0, cand, x, fluid, m, m0, 2 * DX,
                       np.zeros(3, dtype=np.bool_), -1, (2 * DX, *grid))
    np.testing.assert_allclose(m / m0, [1.0, 1.0, 1.0], rtol=1e-14)
    np.testing.assert_allclose(left / m0[0], 0.1, rtol=1e-12)

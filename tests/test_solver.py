"""The diagnostics' sample: rows taken and samples joined keep every field aligned."""

import numpy as np

from hybrid.solver import Sample

FIELDS = ("x", "u", "volume", "alpha", "rho", "p")


def _sample(n, offset=0.0):
    r = np.arange(n, dtype=float) + offset
    return Sample(x=np.column_stack([r, -r]), u=np.column_stack([2 * r, r]), volume=r + 1,
                  alpha=np.column_stack([r % 2, 1 - r % 2]), rho=3 * r, p=r ** 2)


def test_take_and_concatenate_keep_rows_aligned():
    a, b = _sample(4), _sample(3, offset=10.0)
    rows = np.array([3, 0])
    t = a.take(rows)
    for k in FIELDS:
        assert np.array_equal(getattr(t, k), getattr(a, k)[rows])
    c = Sample.concatenate([a, b])
    assert len(c.x) == 7
    for k in FIELDS:
        assert np.array_equal(getattr(c, k)[:4], getattr(a, k))
        assert np.array_equal(getattr(c, k)[4:], getattr(b, k))
    assert np.array_equal(c.take(np.arange(4, 7)).p, b.p)

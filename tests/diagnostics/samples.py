"""A stand-in solver for the analyses: ``sample()`` and ``t``, as the solvers give."""

from types import SimpleNamespace

import numpy as np


class FakeSolver:
    def __init__(self, x, u=None, p=None, alpha=None, volume=None, t=0.0):
        n = len(x)
        self.t = t
        self._s = SimpleNamespace(
            x=np.asarray(x, float), u=np.zeros((n, 2)) if u is None else np.asarray(u, float),
            p=np.zeros(n) if p is None else np.asarray(p, float),
            alpha=np.ones((n, 1)) if alpha is None else np.asarray(alpha, float),
            volume=np.ones(n) if volume is None else np.asarray(volume, float))

    def sample(self):
        return self._s


def grid_points(n, lo=(0.0, 0.0), hi=(1.0, 1.0)):
    """Cell centres of an ``n x n`` grid and their areas."""
    hx, hy = (hi[0] - lo[0]) / n, (hi[1] - lo[1]) / n
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    x = np.column_stack([lo[0] + (i.ravel() + 0.5) * hx, lo[1] + (j.ravel() + 0.5) * hy])
    return x, np.full(n * n, hx * hy)

"""``inside(x)``: is a point in the SPH region (``signed_distance(x) <= 0``)?

The coupled stepping asks it for every fluid particle every step (a particle stuck
outside stops the run). The shapes' ``signed_distance`` is exact but costly for many
points; :func:`inside_test` answers most points with a cheaper test that cannot
disagree, and asks ``signed_distance`` only for the rest, so the result equals
``shape.signed_distance(x) <= 0`` for every point:

- :class:`~hybrid.scene.Box`: a point with ``lo <= x <= hi`` on both axes has every
  ``q = max(lo - x, x - hi) <= 0``, so its signed distance ``|max(q, 0)| + min(max q, 0)``
  is ``<= 0``; only points failing the box test go to the exact formula.
- :class:`~hybrid.scene.Disc`: a point with ``|x - c|^2 <= (1 - 1e-9) r^2`` is inside
  with a margin far above round-off; the others go to the exact formula.
- any other shape: the exact formula for every point.

The test is an :class:`Inside`: a callable with ``box = (lo, hi)`` for a box (None
otherwise), so that a caller scanning particle arrays can pick the few rows outside the
box in one pass (:func:`rows_outside_box`) and ask ``inside`` about those only.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from numba import njit

from hybrid.scene import Box, Disc


@njit(cache=True)
def rows_outside_box(x, kind, n, sel, lo, hi):
    """Indices ``i < n`` of kind ``sel`` not in the closed box ``lo <= x <= hi``: the
    only ones of that kind a box's ``signed_distance`` can put outside."""
    out = np.empty(n, dtype=np.int64)
    k = 0
    for i in range(n):
        if kind[i] != sel:
            continue
        if (x[i, 0] < lo[0] or x[i, 0] > hi[0] or x[i, 1] < lo[1] or x[i, 1] > hi[1]):
            out[k] = i
            k += 1
    return out[:k]


@dataclass(frozen=True)
class Inside:
    """``inside(x) -> bool array`` for the SPH region; ``box = (lo, hi)`` when every
    point of the closed box is inside (a :class:`~hybrid.scene.Box` region), else None."""

    test: Callable[[np.ndarray], np.ndarray]
    box: tuple[np.ndarray, np.ndarray] | None = None

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self.test(x)


def as_inside(inside: Callable[[np.ndarray], np.ndarray]) -> Inside:
    """``inside`` as an :class:`Inside` (a plain callable gets no box)."""
    return inside if isinstance(inside, Inside) else Inside(inside)


def inside_test(shape: Any) -> Inside:
    """``f(x) -> bool array``, equal to ``shape.signed_distance(x) <= 0``."""
    if isinstance(shape, Box):
        lo, hi = np.asarray(shape.lo, float), np.asarray(shape.hi, float)

        def surely(x: np.ndarray) -> np.ndarray:
            return ((x[:, 0] >= lo[0]) & (x[:, 0] <= hi[0]) & (x[:, 1] >= lo[1])
                    & (x[:, 1] <= hi[1]))
    elif isinstance(shape, Disc):
        c = np.asarray(shape.center, float)
        r2 = (1.0 - 1e-9) * float(shape.radius) ** 2

        def surely(x: np.ndarray) -> np.ndarray:
            d0, d1 = x[:, 0] - c[0], x[:, 1] - c[1]
            return d0 * d0 + d1 * d1 <= r2
    else:
        return Inside(lambda x: np.asarray(shape.signed_distance(x) <= 0.0, dtype=bool))

    def inside(x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        out = surely(x)
        rest = np.flatnonzero(~out)
        if len(rest):
            out[rest] = shape.signed_distance(x[rest]) <= 0.0
        return out

    # the closed box: points in it are inside (see rows_outside_box)
    return Inside(inside, (lo, hi) if isinstance(shape, Box) else None)

r"""The rows near the coupled interface, kept from step to step on a whole band.

The interface kernels of a step (the Shepard sums at the segments and the mass
exchange) read only particles within ``R = max(H, reach + max A_s)`` of a segment: those
within ``H`` of one at the step's new positions, and the exchange's candidates at the
step's old positions. Finding them among all rows costs a pass over every particle per
step (three, with the transport velocity), which at the seed's resolution is most of
the coupling's time. :class:`NearRows` finds them once in a while instead:

- at a build, the rows within ``R + margin`` of a segment (or a periodic image of one)
  at the current positions ``x_b``;
- at each step, that set stands as long as no row moved by more than ``margin`` from
  ``x_b``, neither at the step's new positions nor at its old ones, and the rows are the
  same ones (same count, the same next global id, the same global ids in the set):
  then every row within ``R`` of a segment at either position is in the set, because
  it was within ``R + margin`` at ``x_b``.

The kernels select their own rows from the set exactly as from all rows (a superset:
rows beyond their radius add nothing, and the order of the rest, ascending, is kept), so
the results are bit for bit those of the pass over every row; the boundary layer of a
band in slabs is a superset of the same kind (:mod:`hybrid.coupling.decomposition`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit, prange

from hybrid.coupling.cells import PointGrid


@njit(cache=True, inline="always")
def _image(d, L):
    return d - L * np.rint(d / L) if L > 0.0 else d


@njit(cache=True, parallel=True)
def moved_beyond(x, x_old, x_b, n, period, margin2):
    """Number of rows ``i < n`` with ``|x_i - x_b,i|^2`` or ``|x_old,i - x_b,i|^2`` above
    ``margin2``, each difference its minimum image ``d - L rint(d / L)`` on axes of period
    ``L > 0`` (the points are binned with their periodic images, so minimum-image
    nearness is what the set is built on)."""
    k = 0
    for i in prange(n):
        a0 = _image(x[i, 0] - x_b[i, 0], period[0])
        a1 = _image(x[i, 1] - x_b[i, 1], period[1])
        b0 = _image(x_old[i, 0] - x_b[i, 0], period[0])
        b1 = _image(x_old[i, 1] - x_b[i, 1], period[1])
        if a0 * a0 + a1 * a1 > margin2 or b0 * b0 + b1 * b1 > margin2:
            k += 1
    return k


class NearRows:
    """The rows within ``radius + margin`` of the points ``r`` (segment midpoints and
    their periodic images) at the last build, kept while they stand (module docstring).

    Parameters
    ----------
    r : (S, 2) points; radius : the distance the kernels read up to; margin : how far a
        row may move from its position at the build before the set is built afresh.
    """

    def __init__(self, r: np.ndarray, radius: float, margin: float) -> None:
        if not margin > 0.0:
            raise ValueError(f"NearRows: margin must be positive, got {margin!r}")
        self.grid = PointGrid(r, float(radius) + float(margin))
        self.margin2 = float(margin) ** 2
        self.rows: np.ndarray | None = None
        #: how many times the set was built
        self.builds = 0

    def _stands(self, P: Any, n: int, x_old: np.ndarray, period: np.ndarray) -> bool:
        return (self.rows is not None and n == self.n and P.next_gid == self.next_gid
                and np.array_equal(P.gid[self.rows], self.gid)
                and moved_beyond(P.x, x_old, self.x_b, n, period, self.margin2) == 0)

    def get(self, P: Any, n: int, x_old: np.ndarray, period: np.ndarray
            ) -> np.ndarray | None:
        """Ascending rows ``i < n`` of the particles ``P`` that hold every row within
        ``radius`` of a point at ``P.x`` or at ``x_old`` (the step's old positions), the
        points binned with their images over ``period`` (0: not periodic); built
        afresh when the last set no longer stands. None when not even a fresh set stands
        (a row moved more than ``margin`` within the step): then the caller takes all
        rows."""
        if self._stands(P, n, x_old, period):
            return self.rows
        self.x_b = np.array(P.x[:n])
        self.rows = np.flatnonzero(np.isfinite(self.grid.d2(self.x_b, n))).astype(np.int64)
        self.n = int(n)
        self.next_gid = int(P.next_gid)
        self.gid = np.array(P.gid[self.rows])
        self.builds += 1
        return self.rows if self._stands(P, n, x_old, period) else None

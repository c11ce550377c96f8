r"""Cell-linked-list neighbour search with periodic wrap, and a Verlet list on top.

The domain (extended by the wall layers on non-periodic sides) is cut into cells of
size ``>= H + skin`` (the cell size ``H`` of a plain cell list, widened by the Verlet
skin; on periodic axes the cells tile the period exactly); particles are
counting-sorted into cells; each particle gathers the candidates of the 3x3
surrounding cells (wrapped on periodic axes) and keeps those within ``H + skin``
(minimum-image distance on periodic axes) in its row ``nbr[start[i]:end[i]]`` (fixed
stride ``start[i] = i * stride``, one parallel pass; the stride grows when a row
overflows). Particles outside the cell box on a wall axis are clamped into the edge
cells, which keeps the search correct.  The list is reused while no particle has moved
more than ``skin/2`` since it was built (Verlet 1967), so two stages and several steps
share one search.  Deactivated particles are never neighbours; the particle itself is
not listed.

Distances use :func:`min_image`, ``d - L`` if ``d > L/2`` and ``d + L`` if ``d < -L/2``
with ``L = inf`` on non-periodic axes.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit, prange

from hybrid.kernel_tuple import kernel_tuple
from hybrid.sph.particles import DEACTIVATED


@njit(cache=True, inline="always")
def min_image(d, length, half):
    """Minimum-image difference on an axis of period ``length`` (``half = length/2``)."""
    if d > half:
        return d - length
    if d < -half:
        return d + length
    return d


@njit(cache=True, parallel=True)
def _fill(x, rows, cell_of, cell_start, order, ncx, ncy, per_x, per_y, r2max, box, stride,
          start, end, nbr):
    """One gather pass: neighbours of ``i < rows`` into ``nbr[i*stride : end[i]]``.

    Returns the largest neighbour count; if it exceeds ``stride`` the rows were
    truncated and the caller must grow ``stride`` and call again.
    """
    lx, ly = box[0], box[1]
    hx, hy = 0.5 * lx, 0.5 * ly
    most = 0
    for i in prange(rows):
        base = i * stride
        start[i] = base
        c = cell_of[i]
        k = 0
        if c >= 0:
            cx = c % ncx
            cy = c // ncx
            xi = x[i, 0]
            yi = x[i, 1]
            for oy in range(-1, 2):
                ny = cy + oy
                if per_y:
                    ny = ny % ncy
                elif ny < 0 or ny >= ncy:
                    continue
                for ox in range(-1, 2):
                    nx = cx + ox
                    if per_x:
                        nx = nx % ncx
                    elif nx < 0 or nx >= ncx:
                        continue
                    cc = ny * ncx + nx
                    for a in range(cell_start[cc], cell_start[cc + 1]):
                        j = order[a]
                        if j == i:
                            continue
                        dx = min_image(xi - x[j, 0], lx, hx)
                        dy = min_image(yi - x[j, 1], ly, hy)
                        if dx * dx + dy * dy < r2max:
                            if k < stride:
                                nbr[base + k] = j
                            k += 1
        end[i] = base + min(k, stride)
        most = max(most, k)
    return most


@njit(cache=True, parallel=True)
def max_displacement(x, xref, n, box):
    """Largest minimum-image distance ``|x_i - xref_i|`` over the live particles."""
    lx, ly = box[0], box[1]
    hx, hy = 0.5 * lx, 0.5 * ly
    m = 0.0
    for i in prange(n):
        dx = min_image(x[i, 0] - xref[i, 0], lx, hx)
        dy = min_image(x[i, 1] - xref[i, 1], ly, hy)
        m = max(m, dx * dx + dy * dy)
    return np.sqrt(m)


@kernel_tuple
class Pairs(NamedTuple):
    """A neighbour list as the pair loops read it: the neighbours of row ``i`` are
    ``nbr[start[i]:end[i]]``; ``box`` holds the period per axis (``inf`` when not
    periodic) for the minimum image."""

    start: np.ndarray
    end: np.ndarray
    nbr: np.ndarray
    box: np.ndarray


class NeighbourList:
    """Verlet list over a cell-linked list; rebuilt when particles moved ``> skin/2``.

    Parameters
    ----------
    lo, hi : corners of the box the cells cover (domain plus wall layers).
    periodic : per axis; periodic axes wrap with period ``hi - lo``.
    H : kernel support; cells are ``>= H + skin`` wide.
    skin : Verlet skin (default ``0.15 H``).
    """

    def __init__(self, lo, hi, periodic, H: float, skin: float | None = None) -> None:
        from hybrid.errors import ConfigError

        self.H = float(H)
        self.skin = 0.15 * H if skin is None else float(skin)
        self.radius = self.H + self.skin
        self.lo = np.asarray(lo, dtype=float)
        size = np.asarray(hi, dtype=float) - self.lo
        self.per = (bool(periodic[0]), bool(periodic[1]))
        ncx = max(1, int(np.floor(size[0] / self.radius)))
        ncy = max(1, int(np.floor(size[1] / self.radius)))
        for axis, (nc, p) in enumerate(zip((ncx, ncy), self.per)):
            if p and nc < 3:
                raise ConfigError(
                    f"domain.size[{axis}] = {size[axis]!r} is not allowed: a periodic axis "
                    f"must be at least 3 (H + skin) = {3 * self.radius:.4g} long")
        self.ncx, self.ncy = ncx, ncy
        self.cell_x = size[0] / ncx
        self.cell_y = size[1] / ncy
        self.box = np.array([size[0] if self.per[0] else np.inf,
                             size[1] if self.per[1] else np.inf])
        self.cell_of = np.zeros(0, dtype=np.int64)
        self.order = np.zeros(0, dtype=np.int64)
        self.cell_start = np.zeros(ncx * ncy + 1, dtype=np.int64)
        self.start = np.zeros(0, dtype=np.int64)
        self.end = np.zeros(0, dtype=np.int64)
        self.stride = 0
        self.nbr = np.zeros(0, dtype=np.int32)
        self.xref = np.zeros((0, 2))
        self.valid = False
        self.builds = 0
        self.n = 0
        self.rows = 0

    def _ensure(self, capacity: int, stride: int) -> None:
        if len(self.cell_of) < capacity:
            self.cell_of = np.zeros(capacity, dtype=np.int64)
            self.order = np.zeros(capacity, dtype=np.int64)
            self.start = np.zeros(capacity, dtype=np.int64)
            self.end = np.zeros(capacity, dtype=np.int64)
            self.xref = np.zeros((capacity, 2))
        if len(self.nbr) < capacity * stride:
            self.nbr = np.zeros(capacity * stride, dtype=np.int32)
        self.stride = stride

    def build(self, x: np.ndarray, kind: np.ndarray, n: int, rows: int | None = None,
              visit: np.ndarray | None = None) -> None:
        """Bin the particles ``[0, n)`` and build the Verlet rows of ``[0, rows)``.

        ``rows`` defaults to ``n`` (on several ranks: the owned particles; the halo
        copies behind them are candidates only). ``visit`` is the order in which
        particles enter their cells (default ``0, 1, ..., n-1``), hence the order of
        each row: the distributed solver passes the global-id order, so that rows match
        the serial ones entry by entry.
        """
        if self.stride == 0:
            # lattice estimate of the count within H + skin, with room for disorder
            self.stride = 16
        rows = n if rows is None else int(rows)
        self._ensure(len(x), self.stride)
        visit = np.arange(n, dtype=np.int64) if visit is None else \
            np.ascontiguousarray(visit, dtype=np.int64)
        _bin_rect(x, kind, n, visit, self.lo, 1.0 / self.cell_x, 1.0 / self.cell_y, self.ncx,
                  self.ncy, self.per[0], self.per[1], self.cell_of, self.cell_start,
                  self.order)
        r2 = self.radius * self.radius
        while True:
            most = _fill(x, rows, self.cell_of, self.cell_start, self.order, self.ncx, self.ncy,
                         self.per[0], self.per[1], r2, self.box, self.stride, self.start,
                         self.end, self.nbr)
            if most <= self.stride:
                break
            self._ensure(len(x), int(most * 1.25) + 4)
        self.xref[:n] = x[:n]
        self.n = n
        self.rows = rows
        self.valid = True
        self.builds += 1

    def update(self, x: np.ndarray, kind: np.ndarray, n: int) -> bool:
        """Rebuild if invalid or any particle moved more than ``skin/2``; True if rebuilt."""
        if (not self.valid or n != self.n
                or max_displacement(x, self.xref, n, self.box) > 0.5 * self.skin):
            self.build(x, kind, n)
            return True
        return False

    def pairs(self) -> Pairs:
        """The list's current arrays as one :class:`Pairs` (make it afresh after a build:
        the arrays may be reallocated)."""
        return Pairs(self.start, self.end, self.nbr, self.box)

    def neighbours(self, i: int) -> np.ndarray:
        """Listed neighbours of particle ``i`` (within ``H + skin``)."""
        return self.nbr[self.start[i]: self.end[i]]

    def pairs_per_particle(self, n: int) -> float:
        """Mean number of list entries per particle."""
        return float(np.sum(self.end[:n] - self.start[:n])) / max(n, 1)


@njit(cache=True)
def _bin_rect(x, kind, n, visit, lo, inv_cx, inv_cy, ncx, ncy, per_x, per_y, cell_of,
              cell_start, order):
    """Counting sort into ``ncx x ncy`` cells of size ``1/inv_cx x 1/inv_cy``, the
    particles entering their cells in the order ``visit``."""
    ncell = ncx * ncy
    for c in range(ncell + 1):
        cell_start[c] = 0
    for i in range(n):
        if kind[i] == DEACTIVATED:
            cell_of[i] = -1
            continue
        cx = int(np.floor((x[i, 0] - lo[0]) * inv_cx))
        cy = int(np.floor((x[i, 1] - lo[1]) * inv_cy))
        if per_x:
            cx = cx % ncx
        else:
            cx = min(max(cx, 0), ncx - 1)
        if per_y:
            cy = cy % ncy
        else:
            cy = min(max(cy, 0), ncy - 1)
        c = cy * ncx + cx
        cell_of[i] = c
        cell_start[c + 1] += 1
    for c in range(ncell):
        cell_start[c + 1] += cell_start[c]
    fill = cell_start[:ncell].copy()
    for t in range(n):
        i = visit[t]
        c = cell_of[i]
        if c >= 0:
            order[fill[c]] = i
            fill[c] += 1

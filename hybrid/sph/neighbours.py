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

Rows removed (the order of the rest kept) and appended between steps, as the coupled
exchange does, need no new search (:meth:`NeighbourList.edit`): the kept rows keep
their entries, renumbered, without the removed ones, and each appended row ``a``
lists every row within ``H + skin`` of it, distances taken between reference positions
(``xref_a`` the row's position when appended), and is added to theirs. Since every
row stays within ``skin/2`` of its reference position until the next search, a pair
not listed is farther apart than ``H``, as after a build. A row that moved more than
``skin/2`` (a merge moved it, or it outran the rest) is listed afresh the same way,
dropped from the others' rows; between steps, without a renumbering, its stale entries
in rows now farther than ``H + skin`` stay, where they add nothing until the next
search (:meth:`NeighbourList.relist`): on the coupled
Kelvin–Helmholtz band late in a run 1–7 rows had passed ``skin/2`` when the list was
rebuilt, the median row 0.13–0.43 of it. Each row listed afresh is a pass over every
row, so at most :attr:`NeighbourList.EDIT_ROWS` are. A row may list its neighbours in
another order than a fresh search would, which changes sums in their last bits only.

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


@njit(cache=True)
def old_rows(g0, n0, g1, n1, old_of):
    """``old_of[i]``: the row ``k < n0`` whose global id ``g0[k]`` row ``i < n1`` has
    (``g1[i]``), -1 for an id not among them; both id lists strictly ascending (one
    merge pass). Returns False, ``old_of`` undefined, if either is not."""
    k = 0
    for i in range(n1):
        if i > 0 and g1[i] <= g1[i - 1]:
            return False
        while k < n0 and g0[k] < g1[i]:
            if k > 0 and g0[k] <= g0[k - 1]:
                return False
            k += 1
        old_of[i] = k if k < n0 and g0[k] == g1[i] else -1
    for k in range(max(k, 1), n0):
        if g0[k] <= g0[k - 1]:
            return False
    return True


@njit(cache=True)
def _far_rows(old_of, n, x, xref, box, half2, far):
    """Kept rows ``i < n`` farther than ``sqrt(half2)`` from their old row's reference
    position (minimum image) into ``far``; returns their count and the largest squared
    distance of the others."""
    lx, ly = box[0], box[1]
    hx, hy = 0.5 * lx, 0.5 * ly
    k = 0
    most = 0.0
    for i in range(n):
        o = old_of[i]
        if o < 0:
            continue
        dx = min_image(x[i, 0] - xref[o, 0], lx, hx)
        dy = min_image(x[i, 1] - xref[o, 1], ly, hy)
        d2 = dx * dx + dy * dy
        if d2 > half2:
            far[k] = i
            k += 1
        elif d2 > most:
            most = d2
    return k, most


@njit(cache=True, parallel=True)
def _renumber(old_of, n1, new_of, stride, end, nbr, x, xref, start2, end2, nbr2, xref2):
    """Kept rows' entries renumbered (``new_of`` of an old row, -1 removed) into the
    second buffers; appended rows (``old_of < 0``) empty, their reference the position
    ``x``."""
    for i in prange(n1):
        base = i * stride
        start2[i] = base
        k = 0
        o = old_of[i]
        if o >= 0:
            for a in range(o * stride, end[o]):
                j = new_of[nbr[a]]
                if j >= 0:
                    nbr2[base + k] = j
                    k += 1
            xref2[i, 0] = xref[o, 0]
            xref2[i, 1] = xref[o, 1]
        else:
            xref2[i, 0] = x[i, 0]
            xref2[i, 1] = x[i, 1]
        end2[i] = base + k


@njit(cache=True)
def _list_afresh(rows, n, kind, xref, r2max, box, stride, end, nbr, fresh):
    """Each of ``rows`` (flagged in ``fresh``, its row empty: ``end`` at its start)
    lists the rows within ``sqrt(r2max)`` of it (reference positions, minimum image;
    ascending; not deactivated ones) and joins the rows of those not ``fresh`` unless it
    is there already. Returns False if a row would overflow ``stride``."""
    lx, ly = box[0], box[1]
    hx, hy = 0.5 * lx, 0.5 * ly
    for t in range(len(rows)):
        i = rows[t]
        if kind[i] == DEACTIVATED:
            continue
        for j in range(n):
            if j == i or kind[j] == DEACTIVATED:
                continue
            dx = min_image(xref[i, 0] - xref[j, 0], lx, hx)
            dy = min_image(xref[i, 1] - xref[j, 1], ly, hy)
            if dx * dx + dy * dy >= r2max:
                continue
            if end[i] - i * stride >= stride:
                return False
            nbr[end[i]] = j
            end[i] += 1
            if fresh[j]:
                continue
            listed = False
            for a in range(j * stride, end[j]):
                if nbr[a] == i:
                    listed = True
                    break
            if not listed:
                if end[j] - j * stride >= stride:
                    return False
                nbr[end[j]] = i
                end[j] += 1
    return True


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

    #: the most rows :meth:`edit` and :meth:`relist` list afresh (each a pass over every
    #: row); more, and a build is about as cheap
    EDIT_ROWS = 16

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
        #: how many times rows were removed and appended without a search (:meth:`edit`)
        self.edits = 0
        self.n = 0
        self.rows = 0
        #: the second buffers :meth:`edit` writes into (then swapped with the list's)
        self._spare: tuple | None = None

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

    def edit(self, x: np.ndarray, kind: np.ndarray, n: int, gid_before: np.ndarray,
             gid: np.ndarray) -> float | None:
        """The list after rows were removed (the order of the rest kept), appended and
        moved, without a search (module docstring): ``gid_before`` are the global ids of
        the rows the list holds, ``gid`` those of the ``n`` rows now, both ascending.
        As :meth:`relist` for the kept rows. Returns the largest squared distance of a
        row from its reference position, or None, the list left invalid, when it cannot
        edit: it is not valid, holds fewer rows than its particles (a halo behind them),
        the ids are not ascending, the arrays have grown, more than :attr:`EDIT_ROWS`
        rows would be listed afresh, or a row would overflow the stride (then
        :meth:`build`)."""
        if not self._editable(x, n) or len(gid_before) != self.n:
            self.valid = False
            return None
        old_of = np.empty(n, dtype=np.int64)
        if not old_rows(gid_before, self.n, gid, n, old_of):
            self.valid = False
            return None
        return self._edit(x, kind, n, old_of)

    def relist(self, x: np.ndarray, kind: np.ndarray, n: int) -> float | None:
        """The rows farther than ``skin/2`` from their reference position listed afresh
        in place (:func:`_list_afresh`), the rest kept: the list stands for the few fast rows
        that would otherwise have it rebuilt. Returns as :meth:`edit`."""
        if not self._editable(x, n) or n != self.n:
            self.valid = False
            return None
        far = np.empty(n, dtype=np.int64)
        k, most = _far_rows(np.arange(n, dtype=np.int64), n, x, self.xref, self.box,
                            0.25 * self.skin**2, far)
        if k > self.EDIT_ROWS:
            self.valid = False
            return None
        rows = far[:k]
        self.xref[rows] = x[rows]
        self.end[rows] = rows * self.stride
        fresh = np.zeros(n, dtype=np.bool_)
        fresh[rows] = True
        # the others keep their stale entries of these rows: beyond H + skin of them
        # now, they stay beyond H until the next search and add nothing
        if not _list_afresh(rows, n, kind, self.xref, self.radius * self.radius, self.box,
                            self.stride, self.end, self.nbr, fresh):
            self.valid = False
            return None
        self.edits += 1
        return float(most)

    def _editable(self, x: np.ndarray, n: int) -> bool:
        return (self.valid and self.rows == self.n and len(x) <= len(self.start)
                and n * self.stride <= len(self.nbr))

    def _edit(self, x: np.ndarray, kind: np.ndarray, n: int, old_of: np.ndarray
              ) -> float | None:
        """:meth:`edit` for the map ``old_of`` of rows to the list's rows (-1 new)."""
        n0 = self.n
        far = np.empty(n, dtype=np.int64)
        k, most = _far_rows(old_of, n, x, self.xref, self.box, 0.25 * self.skin**2, far)
        if int(np.count_nonzero(old_of < 0)) + k > self.EDIT_ROWS:
            self.valid = False
            return None
        old_of[far[:k]] = -1  # listed afresh, and dropped from the others' rows
        kept = old_of >= 0
        new_of = np.full(n0, -1, dtype=np.int64)
        new_of[old_of[kept]] = np.flatnonzero(kept)
        if self._spare is None or len(self._spare[0]) < len(self.start) \
                or len(self._spare[2]) < len(self.nbr):
            self._spare = (np.empty_like(self.start), np.empty_like(self.end),
                           np.empty_like(self.nbr), np.empty_like(self.xref))
        start2, end2, nbr2, xref2 = self._spare
        _renumber(old_of, n, new_of, self.stride, self.end, self.nbr, x, self.xref, start2,
                  end2, nbr2, xref2)
        self._spare = (self.start, self.end, self.nbr, self.xref)
        self.start, self.end, self.nbr, self.xref = start2, end2, nbr2, xref2
        self.n = self.rows = n
        fresh = old_of < 0
        if not _list_afresh(np.flatnonzero(fresh), n, kind, self.xref,
                            self.radius * self.radius, self.box, self.stride, self.end,
                            self.nbr, fresh):
            self.valid = False
            return None
        self.edits += 1
        return float(most)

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

r"""The one cell grid of the coupling's neighbour searches.

Points are binned into a uniform grid of cells, ``(ix, iy) = floor((x - lo) / h)``
clamped to the grid, by a counting sort (:func:`bin_points`): cell ``c = ix * ny + iy``
holds ``order[start[c]:start[c + 1]]``, in ascending order. A search within a radius at
most the cell size looks at the 3 x 3 cells around a point. Its users:

* the Shepard sums at the segments (:mod:`hybrid.coupling.shepard`, cells of at least
  ``H`` over the SPH box);
* the exchange's candidates (:func:`candidate_grid`, cells of at least the largest
  search radius of the corrective increments and the particle-count rules), searched
  by :func:`nearest_of_fluid`; ties between equally distant particles go to the lower
  candidate index, the order of the (global-id ordered) layer, so every rank finds the
  same;
* the segment midpoints (:class:`PointGrid`), for the distance of every particle to
  the nearest segment, the segments each candidate may touch (:func:`near_lists`) and
  the particles a Shepard sum at the segments can see (:func:`near_rows`).

The squared distance ``d2 = (x_0 - r_0)^2 + (x_1 - r_1)^2`` of :meth:`PointGrid.d2` is
the arithmetic of ``scipy.spatial.cKDTree.query`` (which compares squared distances and
returns their square root), so ``d2 < b^2`` for a bound ``b <= radius`` selects exactly
the points that ``query(x, k=1, distance_upper_bound=b)`` finds. Distances are
Euclidean, not minimum-image (as the KD-tree's); :func:`periodic_images` makes
minimum-image nearness Euclidean nearness to the images.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange


@njit(cache=True)
def bin_points(x, rows, lo, h, ncell):
    """Counting sort of the points ``x[rows[a]]`` into ``ncell[0] x ncell[1]`` cells of
    size ``h`` (per axis) from ``lo``: ``(order, start)``, cell ``c = ix * ny + iy``
    holding the positions ``a`` in ``order[start[c]:start[c+1]]`` (ascending). A point
    outside the grid goes to the nearest cell."""
    nx, ny = ncell[0], ncell[1]
    R = rows.shape[0]
    cell = np.empty(R, dtype=np.int64)
    start = np.zeros(nx * ny + 1, dtype=np.int64)
    for a in range(R):
        i = rows[a]
        ix = min(max(int(math.floor((x[i, 0] - lo[0]) / h[0])), 0), nx - 1)
        iy = min(max(int(math.floor((x[i, 1] - lo[1]) / h[1])), 0), ny - 1)
        cell[a] = ix * ny + iy
        start[cell[a] + 1] += 1
    for c in range(nx * ny):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(R, dtype=np.int64)
    for a in range(R):
        order[fill[cell[a]]] = a
        fill[cell[a]] += 1
    return order, start


@njit(cache=True)
def candidate_grid(cand, x, h):
    """The grid of the candidates' positions ``x[cand]``, cells of size ``h`` from their
    smallest coordinates.

    Returns ``(origin, dims, order, start)``: candidate ``c`` is in cell
    ``(ix, iy) = floor((x - origin) / h)``, the cell ``ix * ny + iy`` holds the
    candidates ``order[start[g]:start[g+1]]`` (:func:`bin_points`).
    """
    C = cand.shape[0]
    origin = np.zeros(2)
    dims = np.ones(2, dtype=np.int64)
    if C > 0:
        lo0 = np.inf
        lo1 = np.inf
        hi0 = -np.inf
        hi1 = -np.inf
        for c in range(C):
            i = cand[c]
            lo0 = min(lo0, x[i, 0])
            lo1 = min(lo1, x[i, 1])
            hi0 = max(hi0, x[i, 0])
            hi1 = max(hi1, x[i, 1])
        origin[0] = lo0
        origin[1] = lo1
        dims[0] = int(math.floor((hi0 - lo0) / h)) + 1
        dims[1] = int(math.floor((hi1 - lo1) / h)) + 1
    hh = np.full(2, h)
    order, start = bin_points(x, cand, origin, hh, dims)
    return origin, dims, order, start


@njit(cache=True)
def nearest_of_fluid(p, k, cand, x, fluid, skip, radius, not_full, m, m_max, exclude, grid):
    """Index into ``cand`` of the candidate of fluid ``k`` (of any fluid for ``k < 0``)
    nearest to point ``p``, strictly within ``radius <= h``; -1 if none. With
    ``not_full`` (only for ``k >= 0``), only those lighter than ``m_max[k]``;
    ``exclude`` (a particle index, or -1) and those flagged in ``skip`` are left out.
    Equal distances: the lower candidate index. ``grid = (h, origin, dims, order,
    start)``: the :func:`candidate_grid` of cell size ``h``."""
    h, origin, dims, order, start = grid
    best = -1
    best_d = radius * radius
    cx = int(math.floor((p[0] - origin[0]) / h))
    cy = int(math.floor((p[1] - origin[1]) / h))
    for ix in range(max(cx - 1, 0), min(cx + 2, dims[0])):
        for iy in range(max(cy - 1, 0), min(cy + 2, dims[1])):
            g = ix * dims[1] + iy
            for q in range(start[g], start[g + 1]):
                c = order[q]
                j = cand[c]
                if (j != exclude and not skip[c] and (fluid[j] == k or k < 0)
                        and not (not_full and m[j] >= m_max[k])):
                    d2 = (x[j, 0] - p[0]) ** 2 + (x[j, 1] - p[1]) ** 2
                    if d2 < best_d or (d2 == best_d and best >= 0 and c < best):
                        best_d = d2
                        best = c
    return best


@njit(cache=True)
def _near_map(start, nx, ny, pad):
    """``near[cx + pad, cy + pad]``: some point lies in the ``(2 pad + 1)^2`` cells around
    cell ``(cx, cy)``, for ``cx in [-pad, nx + pad - 1]``, ``cy in [-pad, ny + pad - 1]``
    (``pad`` layers of padding: 1 for a 3x3 block, 2 for 5x5)."""
    w = 2 * pad + 1
    near = np.zeros((nx + 2 * pad, ny + 2 * pad), dtype=np.bool_)
    for ix in range(nx):
        for iy in range(ny):
            c = ix * ny + iy
            if start[c + 1] > start[c]:
                for a in range(w):
                    for b in range(w):
                        near[ix + a, iy + b] = True
    return near


@njit(cache=True, inline="always")
def _near_cell(x0, x1, lo, h, nx, ny, near):
    """Cell ``(cx, cy)`` of a point and whether any binned point is in its 3x3 cells."""
    cx = int(np.floor((x0 - lo[0]) / h[0]))
    cy = int(np.floor((x1 - lo[1]) / h[1]))
    ok = cx >= -1 and cx <= nx and cy >= -1 and cy <= ny and near[cx + 1, cy + 1]
    return cx, cy, ok


@njit(cache=True, parallel=True)
def nearest_d2(x, n, rs, lo, h, nx, ny, start, near, r2max, out):
    """``out[i] = min_s |x_i - r_s|^2`` if below ``r2max``, else ``inf`` (``i < n``).

    The points binned by :func:`bin_points` into cells at least ``sqrt(r2max) / 2``
    wide, ``rs`` their coordinates in bin order (cell ``c``'s at
    ``rs[start[c]:start[c+1]]``): the 5x5 cells around ``x_i`` hold every point within
    the radius, and the cells of one column of that block are one contiguous run of
    ``rs`` (about half the distance tests of a 3x3 block of radius-wide cells, and no
    index indirection; the minimum does not depend on the order). ``near``
    (:func:`_near_map`, ``pad = 2``) rejects a point whose 5x5 cells are empty with one look-up.
    Parallel over the points (each ``out[i]`` on its own, so the result does not depend
    on the threads): it runs over every particle each step (milliseconds at L/240).
    """
    lo0, lo1 = lo[0], lo[1]
    h0, h1 = h[0], h[1]
    for i in prange(n):
        best = np.inf
        x0 = x[i, 0]
        x1 = x[i, 1]
        cx = int(np.floor((x0 - lo0) / h0))
        cy = int(np.floor((x1 - lo1) / h1))
        if cx >= -2 and cx <= nx + 1 and cy >= -2 and cy <= ny + 1 and near[cx + 2, cy + 2]:
            y0 = max(cy - 2, 0)
            y1 = min(cy + 3, ny)
            for ix in range(max(cx - 2, 0), min(cx + 3, nx)):
                for a in range(start[ix * ny + y0], start[ix * ny + y1]):
                    d0 = x0 - rs[a, 0]
                    d1 = x1 - rs[a, 1]
                    d2 = d0 * d0 + d1 * d1
                    if d2 < best:
                        best = d2
        out[i] = best if best < r2max else np.inf
    return out


@njit(cache=True)
def block_max(start, nx, ny):
    """Most points in any 3x3 block of cells: the longest list :func:`near_lists` can
    give a query that is not ``full``."""
    best = 0
    for cx in range(nx):
        for cy in range(ny):
            k = 0
            for ix in range(max(cx - 1, 0), min(cx + 2, nx)):
                for iy in range(max(cy - 1, 0), min(cy + 2, ny)):
                    c = ix * ny + iy
                    k += start[c + 1] - start[c]
            best = max(best, k)
    return best


@njit(cache=True)
def near_lists(xc, r, lo, h, nx, ny, order, start, r2max, full, cap):
    """For each ``xc[c]``: the points of ``r`` within ``sqrt(r2max)`` (every point when
    ``full[c]``), ascending, as a CSR list ``idx[ptr[c]:ptr[c+1]]``.

    ``r`` binned by :func:`bin_points` into cells at least ``sqrt(r2max)`` wide; one
    pass into a buffer of ``cap`` entries, enough for the longest lists
    (``S`` per full query, :func:`block_max` per other one).
    """
    C = xc.shape[0]
    S = r.shape[0]
    ptr = np.zeros(C + 1, dtype=np.int64)
    idx = np.empty(cap, dtype=np.int64)
    k = 0
    for c in range(C):
        if full[c]:
            for s in range(S):
                idx[k] = s
                k += 1
        else:
            k0 = k
            cx = int(np.floor((xc[c, 0] - lo[0]) / h[0]))
            cy = int(np.floor((xc[c, 1] - lo[1]) / h[1]))
            for ix in range(max(cx - 1, 0), min(cx + 2, nx)):
                for iy in range(max(cy - 1, 0), min(cy + 2, ny)):
                    cell = ix * ny + iy
                    for a in range(start[cell], start[cell + 1]):
                        s = order[a]
                        d0 = xc[c, 0] - r[s, 0]
                        d1 = xc[c, 1] - r[s, 1]
                        if d0 * d0 + d1 * d1 < r2max:
                            # insertion into the ascending row
                            b = k
                            while b > k0 and idx[b - 1] > s:
                                idx[b] = idx[b - 1]
                                b -= 1
                            idx[b] = s
                            k += 1
        ptr[c + 1] = k
    return ptr, idx[:k]


@njit(cache=True, parallel=True)
def _mark_near(x, n, kind, kinds, lo, h, nx, ny, near, mark):
    """``mark[i]``: row ``i < n`` is of a kind in ``kinds`` and its 3x3 cells hold a
    binned point (parallel over the rows, each on its own)."""
    for i in prange(n):
        use = False
        for q in range(kinds.shape[0]):
            if kind[i] == kinds[q]:
                use = True
                break
        mark[i] = use and _near_cell(x[i, 0], x[i, 1], lo, h, nx, ny, near)[2]
    return mark


def near_rows(x, n, kind, kinds, lo, h, nx, ny, near):
    """Ascending indices ``i < n`` of kind in ``kinds`` whose 3x3 cells hold a binned
    point: a superset of those within the grid's radius of one (the rows marked in
    parallel by :func:`_mark_near`, then listed in order)."""
    mark = _mark_near(x, n, kind, kinds, lo, h, nx, ny, near, np.empty(n, dtype=np.bool_))
    return np.flatnonzero(mark).astype(np.int64)


def periodic_images(r: np.ndarray, period: tuple[float, float]) -> np.ndarray:
    """``r`` and its images shifted by ``-L, +L`` along each periodic axis (``L > 0``),
    so that Euclidean nearness to the images is minimum-image nearness to ``r``."""
    r = np.asarray(r, dtype=float)
    sx = (-period[0], 0.0, period[0]) if period[0] > 0 else (0.0,)
    sy = (-period[1], 0.0, period[1]) if period[1] > 0 else (0.0,)
    return np.concatenate([r + np.array([a, b]) for a in sx for b in sy])


def all_lists(C: int, S: int) -> tuple[np.ndarray, np.ndarray]:
    """Every point for every query, as a CSR list (the reference of :func:`near_lists`
    for the kernels that take one)."""
    ptr = np.arange(C + 1, dtype=np.int64) * S
    return ptr, np.tile(np.arange(S, dtype=np.int64), C)


class PointGrid:
    """Fixed points ``r`` binned for nearest-distance queries within ``radius``.

    Parameters
    ----------
    r : (S, 2) the fixed points (segment midpoints).
    radius : the largest distance a query needs to resolve; farther points get ``inf``.
    """

    def __init__(self, r: np.ndarray, radius: float) -> None:
        self.r = np.ascontiguousarray(r, dtype=float)
        self.radius = float(radius)
        if len(self.r) == 0:
            raise ValueError("PointGrid: no points")
        self.lo = self.r.min(axis=0)
        size = self.r.max(axis=0) - self.lo
        # cells strictly wider than radius (margin against rounding in the cell index)
        wide = self.radius * (1.0 + 1e-9)
        ncell = np.maximum(np.floor(size / wide).astype(np.int64), 1)
        h = np.maximum(size / ncell, wide)
        self.nx, self.ny = int(ncell[0]), int(ncell[1])
        self.h = h
        self.order, self.start = bin_points(self.r, np.arange(len(self.r)), self.lo, h,
                                            ncell)
        self.near = _near_map(self.start, self.nx, self.ny, 1)
        self.block_max = int(block_max(self.start, self.nx, self.ny))
        # nearest distances: cells half as wide, 5x5 blocks, coordinates in bin order
        half = 0.5 * wide
        fine = np.maximum(np.floor(size / half).astype(np.int64), 1)
        self._d2_h = np.maximum(size / fine, half)
        self._d2_nx, self._d2_ny = int(fine[0]), int(fine[1])
        order2, self._d2_start = bin_points(self.r, np.arange(len(self.r)), self.lo,
                                            self._d2_h, fine)
        self._d2_r = np.ascontiguousarray(self.r[order2])
        self._d2_near = _near_map(self._d2_start, self._d2_nx, self._d2_ny, 2)
        self._out = np.zeros(0)

    def d2(self, x: np.ndarray, n: int | None = None) -> np.ndarray:
        """Squared distance of ``x[:n]`` to the nearest point, ``inf`` beyond ``radius``.

        The returned array is a view of a buffer reused by the next call.
        """
        n = len(x) if n is None else int(n)
        if len(self._out) < n:
            self._out = np.zeros(max(n, int(1.25 * len(self._out))))
        x = np.ascontiguousarray(x, dtype=float) if not x.flags.c_contiguous else x
        nearest_d2(x, n, self._d2_r, self.lo, self._d2_h, self._d2_nx, self._d2_ny,
                   self._d2_start, self._d2_near, self.radius**2, self._out)
        return self._out[:n]

    def rows(self, x: np.ndarray, n: int, kind: np.ndarray, kinds: np.ndarray) -> np.ndarray:
        """Indices ``i < n`` of ``kinds`` that may lie within ``radius`` of a point (all
        those that do, and some more): see :func:`near_rows`."""
        return near_rows(x, int(n), kind, np.asarray(kinds, dtype=kind.dtype), self.lo,
                         self.h, self.nx, self.ny, self.near)


    def lists(self, xc: np.ndarray, full: np.ndarray | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
        """CSR lists of the points within ``radius`` of each of ``xc`` (ascending; all
        points where ``full``): see :func:`near_lists`."""
        xc = np.ascontiguousarray(xc, dtype=float)
        full = np.zeros(len(xc), dtype=np.bool_) if full is None else full
        n_full = int(np.count_nonzero(full))
        cap = n_full * len(self.r) + (len(xc) - n_full) * self.block_max
        return near_lists(xc, self.r, self.lo, self.h, self.nx, self.ny, self.order,
                          self.start, self.radius**2, full, cap)

r"""Distance from many points to the nearest of few fixed points (segment midpoints).

The exchange asks every step which particles are within reach of the interface, i.e.
the distance ``min_s |x_i - r_s|`` to the nearest segment midpoint, for every particle.
A KD-tree query over all particles costs far more than the answer is worth (most
particles are far from every segment); :class:`PointGrid` bins the midpoints once into a
uniform grid of cells at least ``radius`` wide (half as wide for :func:`nearest_d2`,
which visits only the 5x5 cells around each particle, in one pass).

The squared distance ``d2 = (x_0 - r_0)^2 + (x_1 - r_1)^2`` is returned where it is
below ``radius^2`` (``inf`` elsewhere): the same arithmetic as
``scipy.spatial.cKDTree.query`` (which compares squared distances and returns their
square root), so ``d2 < b^2`` for a bound ``b <= radius`` selects exactly the points that
``query(x, k=1, distance_upper_bound=b)`` finds, and ``sqrt(d2)`` is its distance.
Distances are Euclidean, not minimum-image (as the KD-tree's). The slow reference is
:func:`nearest_d2_reference` (all pairs).

:func:`near_lists` gives each query point the (ascending) indices of the fixed points
within ``radius``: the segments a boundary particle can touch, so the mass-flux kernels
loop over a few segments instead of all of them (their reference: :func:`all_lists`),
and :func:`near_rows` the particles that may be within ``radius`` of a segment (the
only ones a Shepard sum at the segments can see).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _bin_points(r, lo, inv_h, nx, ny):
    """Counting sort of ``r`` into ``nx x ny`` cells: ``(order, start)``, cell
    ``c = ix * ny + iy`` holding ``order[start[c]:start[c+1]]``."""
    S = r.shape[0]
    cell = np.empty(S, dtype=np.int64)
    start = np.zeros(nx * ny + 1, dtype=np.int64)
    for s in range(S):
        ix = min(max(int(np.floor((r[s, 0] - lo[0]) * inv_h[0])), 0), nx - 1)
        iy = min(max(int(np.floor((r[s, 1] - lo[1]) * inv_h[1])), 0), ny - 1)
        cell[s] = ix * ny + iy
        start[cell[s] + 1] += 1
    for c in range(nx * ny):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(S, dtype=np.int64)
    for s in range(S):
        order[fill[cell[s]]] = s
        fill[cell[s]] += 1
    return order, start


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
def _near_cell(x0, x1, lo, inv_h, nx, ny, near):
    """Cell ``(cx, cy)`` of a point and whether any binned point is in its 3x3 cells."""
    cx = int(np.floor((x0 - lo[0]) * inv_h[0]))
    cy = int(np.floor((x1 - lo[1]) * inv_h[1]))
    ok = cx >= -1 and cx <= nx and cy >= -1 and cy <= ny and near[cx + 1, cy + 1]
    return cx, cy, ok


@njit(cache=True)
def nearest_d2(x, n, rs, lo, inv_h, nx, ny, start, near, r2max, out):
    """``out[i] = min_s |x_i - r_s|^2`` if below ``r2max``, else ``inf`` (``i < n``).

    The points binned by :func:`_bin_points` into cells at least ``sqrt(r2max) / 2``
    wide, ``rs`` their coordinates in bin order (cell ``c``'s at
    ``rs[start[c]:start[c+1]]``): the 5x5 cells around ``x_i`` hold every point within
    the radius, and the cells of one column of that block are one contiguous run of
    ``rs`` (about half the distance tests of a 3x3 block of radius-wide cells, and no
    index indirection; the minimum does not depend on the order). ``near``
    (:func:`_near_map`, ``pad = 2``) rejects a point whose 5x5 cells are empty with one look-up.
    Serial on purpose: a few tens of microseconds of work, where waking worker threads
    costs more than it saves on a shared machine (docs/method/coupling.md).
    """
    lo0, lo1 = lo[0], lo[1]
    ih0, ih1 = inv_h[0], inv_h[1]
    for i in range(n):
        best = np.inf
        x0 = x[i, 0]
        x1 = x[i, 1]
        cx = int(np.floor((x0 - lo0) * ih0))
        cy = int(np.floor((x1 - lo1) * ih1))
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
def near_lists(xc, r, lo, inv_h, nx, ny, order, start, r2max, full, cap):
    """For each ``xc[c]``: the points of ``r`` within ``sqrt(r2max)`` (every point when
    ``full[c]``), ascending, as a CSR list ``idx[ptr[c]:ptr[c+1]]``.

    ``r`` binned by :func:`_bin_points` into cells at least ``sqrt(r2max)`` wide; one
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
            cx = int(np.floor((xc[c, 0] - lo[0]) * inv_h[0]))
            cy = int(np.floor((xc[c, 1] - lo[1]) * inv_h[1]))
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


def near_lists_reference(xc: np.ndarray, r: np.ndarray, r2max: float,
                         full: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """All-pairs NumPy reference of :func:`near_lists`."""
    d = np.asarray(xc, float)[:, None, :] - np.asarray(r, float)[None, :, :]
    hit = (d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1] < r2max) | np.asarray(full)[:, None]
    ptr = np.concatenate([[0], np.cumsum(hit.sum(axis=1))]).astype(np.int64)
    return ptr, np.nonzero(hit)[1].astype(np.int64)


@njit(cache=True)
def near_rows(x, n, kind, kinds, lo, inv_h, nx, ny, near):
    """Ascending indices ``i < n`` of kind in ``kinds`` whose 3x3 cells hold a binned
    point: a superset of those within the grid's radius of one."""
    out = np.empty(n, dtype=np.int64)
    k = 0
    for i in range(n):
        use = False
        for q in range(kinds.shape[0]):
            if kind[i] == kinds[q]:
                use = True
                break
        if use and _near_cell(x[i, 0], x[i, 1], lo, inv_h, nx, ny, near)[2]:
            out[k] = i
            k += 1
    return out[:k]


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
        self.inv_h = 1.0 / h
        self.order, self.start = _bin_points(self.r, self.lo, self.inv_h, self.nx, self.ny)
        self.near = _near_map(self.start, self.nx, self.ny, 1)
        self.block_max = int(block_max(self.start, self.nx, self.ny))
        # nearest distances: cells half as wide, 5x5 blocks, coordinates in bin order
        half = 0.5 * wide
        fine = np.maximum(np.floor(size / half).astype(np.int64), 1)
        self._d2_h = np.maximum(size / fine, half)
        self._d2_nx, self._d2_ny = int(fine[0]), int(fine[1])
        self._d2_inv_h = 1.0 / self._d2_h
        order2, self._d2_start = _bin_points(self.r, self.lo, self._d2_inv_h, self._d2_nx,
                                             self._d2_ny)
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
        nearest_d2(x, n, self._d2_r, self.lo, self._d2_inv_h, self._d2_nx, self._d2_ny,
                   self._d2_start, self._d2_near, self.radius**2, self._out)
        return self._out[:n]

    def rows(self, x: np.ndarray, n: int, kind: np.ndarray, kinds: np.ndarray) -> np.ndarray:
        """Indices ``i < n`` of ``kinds`` that may lie within ``radius`` of a point (all
        those that do, and some more): see :func:`near_rows`."""
        return near_rows(x, int(n), kind, np.asarray(kinds, dtype=kind.dtype), self.lo,
                         self.inv_h, self.nx, self.ny, self.near)


    def lists(self, xc: np.ndarray, full: np.ndarray | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
        """CSR lists of the points within ``radius`` of each of ``xc`` (ascending; all
        points where ``full``): see :func:`near_lists`."""
        xc = np.ascontiguousarray(xc, dtype=float)
        full = np.zeros(len(xc), dtype=np.bool_) if full is None else full
        n_full = int(np.count_nonzero(full))
        cap = n_full * len(self.r) + (len(xc) - n_full) * self.block_max
        return near_lists(xc, self.r, self.lo, self.inv_h, self.nx, self.ny, self.order,
                          self.start, self.radius**2, full, cap)


def nearest_d2_reference(x: np.ndarray, r: np.ndarray, radius: float) -> np.ndarray:
    """All-pairs NumPy reference of :func:`nearest_d2`."""
    d = np.asarray(x, float)[:, None, :] - np.asarray(r, float)[None, :, :]
    d2 = (d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]).min(axis=1)
    return np.where(d2 < radius**2, d2, np.inf)

r"""The cell grid of the coupling's neighbour searches.

Points are binned into square cells of size ``h`` at least the largest search radius,
so a search within ``radius <= h`` of a point looks at the 3 x 3 cells around it.
:func:`candidate_grid` bins the exchange's candidates (cells from their smallest
coordinates, each cell's list ascending) and :func:`nearest_of_fluid` is the search
the corrective increments and the particle-count rules make in it. Ties between
equally distant particles go to the lower candidate index, the order of the
(global-id ordered) layer, so every rank finds the same.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def candidate_grid(cand, x, h):
    """Cell lists of the candidates' positions ``x[cand]``, cells of size ``h``.

    Returns ``(origin, dims, head, nxt)``: candidate ``c`` is in cell
    ``(ix, iy) = floor((x - origin) / h)``; ``head[ix * ny + iy]`` is the cell's first
    candidate (-1 if none) and ``nxt[c]`` the next one (in ascending order).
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
    head = np.full(dims[0] * dims[1], -1, dtype=np.int64)
    nxt = np.full(C, -1, dtype=np.int64)
    # insert in descending order so that each cell's list ascends
    for c in range(C - 1, -1, -1):
        i = cand[c]
        ix = min(int((x[i, 0] - origin[0]) / h), dims[0] - 1)
        iy = min(int((x[i, 1] - origin[1]) / h), dims[1] - 1)
        g = ix * dims[1] + iy
        nxt[c] = head[g]
        head[g] = c
    return origin, dims, head, nxt


@njit(cache=True)
def nearest_of_fluid(p, k, cand, x, fluid, skip, radius, not_full, m, m_max, exclude,
                     h, origin, dims, head, nxt):
    """Index into ``cand`` of the candidate of fluid ``k`` (of any fluid for ``k < 0``)
    nearest to point ``p``, strictly within ``radius <= h``; -1 if none. With
    ``not_full`` (only for ``k >= 0``), only those lighter than ``m_max[k]``;
    ``exclude`` (a particle index, or -1) and those flagged in ``skip`` are left out.
    Equal distances: the lower candidate index."""
    best = -1
    best_d = radius * radius
    cx = int(math.floor((p[0] - origin[0]) / h))
    cy = int(math.floor((p[1] - origin[1]) / h))
    for ix in range(max(cx - 1, 0), min(cx + 2, dims[0])):
        for iy in range(max(cy - 1, 0), min(cy + 2, dims[1])):
            c = head[ix * dims[1] + iy]
            while c >= 0:
                j = cand[c]
                if (j != exclude and not skip[c] and (fluid[j] == k or k < 0)
                        and not (not_full and m[j] >= m_max[k])):
                    d2 = (x[j, 0] - p[0]) ** 2 + (x[j, 1] - p[1]) ** 2
                    if d2 < best_d or (d2 == best_d and best >= 0 and c < best):
                        best_d = d2
                        best = c
                c = nxt[c]
    return best

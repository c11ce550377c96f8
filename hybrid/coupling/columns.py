r"""The particles a segment's increments reach: its column and those around it.

The *column* of a segment ``s`` and fluid ``chi`` is the candidates of ``chi`` whose
projection on the interface falls on the segment (the strip ``|xi| <= A_s / 2`` along
its tangent), in order of depth ``(r_s - x) . n`` (``n`` out of the SPH region); the
*front* is the first (:func:`columns`, :func:`column_order`, :func:`column_fronts`).
What a column cannot take goes to the particles around the segment's midpoint that
are not full, nearest first (:func:`fill_around`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hybrid.coupling.cells import nearest_of_fluid


@njit(cache=True)
def columns(xc, r_s, n_s, t_s, area_s, reach, seg_ptr, seg_idx):
    """Column of each candidate: the segment whose strip ``|xi| <= A_s/2`` along the
    tangent holds it (nearest midpoint among those), with its depth ``(r_s - x) . n``
    (``n`` out of the SPH region); -1 when none within ``[-reach, reach]``.

    Candidate ``c`` is tested against ``seg_idx[seg_ptr[c]:seg_ptr[c+1]]`` (ascending; a
    superset of the segments within ``sqrt(reach^2 + (A_s/2)^2)``)."""
    C = xc.shape[0]
    col = np.full(C, -1, dtype=np.int64)
    depth = np.full(C, np.inf)
    for c in range(C):
        best = np.inf
        for a in range(seg_ptr[c], seg_ptr[c + 1]):
            s = seg_idx[a]
            dx_ = xc[c, 0] - r_s[s, 0]
            dy_ = xc[c, 1] - r_s[s, 1]
            xi = dx_ * t_s[s, 0] + dy_ * t_s[s, 1]
            if abs(xi) > 0.5 * area_s[s]:
                continue
            dep = -(dx_ * n_s[s, 0] + dy_ * n_s[s, 1])
            if dep > reach or dep < -reach:
                continue
            d2 = dx_ * dx_ + dy_ * dy_
            if d2 < best:
                best = d2
                col[c] = s
                depth[c] = dep
    return col, depth


@njit(cache=True)
def column_order(cand, col, depth, fluid, skip, S, F):
    """The columns as CSR lists over ``(s, k)``: ``order[ptr[s F + k]:ptr[s F + k + 1]]``
    are the candidates of fluid ``k`` in segment ``s``'s column by depth (ties in
    candidate order), without those flagged in ``skip``. A candidate is in one column and
    of one fluid, so draining the front of ``(s, k)`` never changes another pair's column."""
    C = cand.shape[0]
    ptr = np.zeros(S * F + 1, dtype=np.int64)
    for c in range(C):
        if col[c] >= 0 and not skip[c]:
            ptr[col[c] * F + fluid[cand[c]] + 1] += 1
    for g in range(S * F):
        ptr[g + 1] += ptr[g]
    order = np.empty(ptr[S * F], dtype=np.int64)
    fill = ptr[:-1].copy()
    for c in range(C):
        if col[c] >= 0 and not skip[c]:
            g = col[c] * F + fluid[cand[c]]
            # insertion by depth; equal depths keep candidate order
            a = fill[g]
            while a > ptr[g] and depth[order[a - 1]] > depth[c]:
                order[a] = order[a - 1]
                a -= 1
            order[a] = c
            fill[g] += 1
    return ptr, order


@njit(cache=True)
def column_fronts(cand, col, depth, skip, S):
    """Per segment, the shallowest candidate of its column, of any fluid (index into
    ``cand``, -1 if none; ties: the lower index) and its depth (``inf`` if none),
    without those flagged in ``skip``."""
    front = np.full(S, -1, dtype=np.int64)
    front_d = np.full(S, np.inf)
    for c in range(cand.shape[0]):
        s = col[c]
        if s >= 0 and not skip[c] and depth[c] < front_d[s]:
            front_d[s] = depth[c]
            front[s] = c
    return front, front_d


@njit(cache=True)
def fill_around(dm, p, k, cand, x, fluid, m, m_max, radius, skip, exclude, grid):
    """Give ``dm > 0`` to the candidates of fluid ``k`` within ``radius`` of point ``p``
    that are not full, nearest first, each up to ``m_max[k]`` (``m`` in place); return
    what is left."""
    while dm > 0.0:
        c = nearest_of_fluid(p, k, cand, x, fluid, skip, radius, True, m, m_max, exclude, grid)
        if c < 0:
            break
        j = cand[c]
        put = min(dm, m_max[k] - m[j])
        m[j] += put
        dm -= put
    return dm

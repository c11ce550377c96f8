r"""Keeping the particles at the coupled interface apart (rules 3, 5 and 6 of
:mod:`hybrid.coupling.correction`).

The spacing requirement is that no two particles come closer than ``dx / 2``.
At a straight interface the column rules alone keep it; where the flow crosses the
interface obliquely (a curved one) particles slide from column to column, and two
mechanisms bring them together (measured on the disc of
``tests/coupling/test_stepper.py``, docs/validation/coupled_disc.md):

* *births next to a particle*: a heavy particle's excess born on its segment while a
  light front was already filling there, or a birth next to a particle of a
  neighbouring column, which the depth of the column's own front does not see; and
* *attraction into light particles*: the shifting's concentration gradient
  ``sum_j V_j grad W_ij`` (seed eq. (3)) sees a light boundary particle, of volume
  ``m / rho << dx^2``, as a partial hole, and pulls its neighbours into it; two nearly
  coincident particles then hardly repel (``grad W -> 0`` as ``r -> 0``).

So a birth is only made where it crowds nobody (its column's front deep enough, and
:func:`crowded`), mass that cannot be born fills the particles around that are not
full (:func:`fill_around`), and two particles of one fluid closer than ``gap`` near the
interface become one (:func:`merge_close`), conserving mass and momentum.

All searches go through a cell grid over the exchange's candidates
(:func:`candidate_grid`), of cell size at least the largest search radius, so each
looks at 3 x 3 cells. Ties between equally distant particles go to the lower candidate
index, the order of the (global-id ordered) layer, so every rank finds the same.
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


@njit(cache=True)
def fill_around(dm, p, k, cand, x, fluid, m, m_max, radius, skip, exclude, h, origin, dims,
                head, nxt):
    """Give ``dm > 0`` to the candidates of fluid ``k`` within ``radius`` of point ``p``
    that are not full, nearest first, each up to ``m_max[k]`` (``m`` in place); return
    what is left."""
    while dm > 0.0:
        c = nearest_of_fluid(p, k, cand, x, fluid, skip, radius, True, m, m_max, exclude, h,
                             origin, dims, head, nxt)
        if c < 0:
            break
        j = cand[c]
        put = min(dm, m_max[k] - m[j])
        m[j] += put
        dm -= put
    return dm


@njit(cache=True)
def crowded(s, k, born, cand, x, fluid, skip, m, m_max, r_s, n_s, dx, clearance, gap, h,
            origin, dims, head, nxt):
    """The particle that a birth of fluid ``k`` and mass ``born`` on segment ``s`` would
    crowd, as an index into ``cand``; -1 if none.

    Crowded: a particle of any fluid within ``clearance`` of the segment's midpoint (at
    a straight interface this is the column rule "the front is at least ``clearance``
    deep"), or within ``gap`` of the new particle's centre, which sits half its cuboid
    height ``born / m_max dx`` inside (``n_s`` points out of the SPH). The nearest
    such. (Any fluid: where the two fluids meet the boundary, a birth next to a particle
    of the other fluid made close pairs no merge can undo; docs/method/coupling.md.)"""
    b = nearest_of_fluid(r_s[s], -1, cand, x, fluid, skip, clearance, False, m, m_max, -1, h,
                         origin, dims, head, nxt)
    if b >= 0:
        return b
    half = 0.5 * born / m_max[k] * dx
    p = np.empty(2)
    p[0] = r_s[s, 0] - n_s[s, 0] * half
    p[1] = r_s[s, 1] - n_s[s, 1] * half
    return nearest_of_fluid(p, -1, cand, x, fluid, skip, gap, False, m, m_max, -1, h, origin,
                            dims, head, nxt)


@njit(cache=True)
def merge_close(cand, x, u, fluid, m, gap, skip, h):
    """Merge candidates of one fluid closer than ``gap``; return the number of merges.

    For each candidate in order, its nearest unflagged partner of the same fluid within
    ``gap`` is found; the lighter of the two (the later one when equal) merges into the
    other: masses add, position and velocity become mass-weighted means (mass and
    momentum conserved exactly), and it is flagged in ``skip`` (the caller removes it).
    Merging moves a particle, so passes repeat until one finds no pair. ``x``, ``u``,
    ``m`` in place (rows ``cand``).
    """
    merged = 0
    g2 = gap * gap
    while True:
        origin, dims, head, nxt = candidate_grid(cand, x, h)
        found = 0
        for a in range(cand.shape[0]):
            if skip[a]:
                continue
            i = cand[a]
            k = fluid[i]
            best = -1
            best_d = g2
            cx = min(int((x[i, 0] - origin[0]) / h), dims[0] - 1)
            cy = min(int((x[i, 1] - origin[1]) / h), dims[1] - 1)
            for ix in range(max(cx - 1, 0), min(cx + 2, dims[0])):
                for iy in range(max(cy - 1, 0), min(cy + 2, dims[1])):
                    b = head[ix * dims[1] + iy]
                    while b >= 0:
                        j = cand[b]
                        if b != a and not skip[b] and fluid[j] == k:
                            d2 = (x[j, 0] - x[i, 0]) ** 2 + (x[j, 1] - x[i, 1]) ** 2
                            if d2 < best_d or (d2 == best_d and best >= 0 and b < best):
                                best_d = d2
                                best = b
                        b = nxt[b]
            if best < 0:
                continue
            # the lighter one goes; on equal masses the later candidate
            keep, gone = (a, best) if (m[i] > m[cand[best]]
                                       or (m[i] == m[cand[best]] and a < best)) else (best, a)
            ik = cand[keep]
            ig = cand[gone]
            M = m[ik] + m[ig]
            for d in range(2):
                x[ik, d] = (m[ik] * x[ik, d] + m[ig] * x[ig, d]) / M
                u[ik, d] = (m[ik] * u[ik, d] + m[ig] * u[ig, d]) / M
            m[ik] = M
            m[ig] = 0.0
            skip[gone] = True
            found += 1
        merged += found
        if found == 0:
            return merged


def merge_close_reference(cand, x, u, fluid, m, gap, skip):
    """Plain reference of :func:`merge_close`: every pair tested, one pass at a time,
    positions read as they change (the grid's cells are rebuilt only between passes,
    which changes nothing: a pass compares current positions in both)."""
    merged = 0
    while True:
        found = 0
        for a in range(len(cand)):
            if skip[a]:
                continue
            i = cand[a]
            near = [(float(((x[cand[b]] - x[i]) ** 2).sum()), b) for b in range(len(cand))
                    if b != a and not skip[b] and fluid[cand[b]] == fluid[i]]
            near = [(d2, b) for d2, b in near if d2 < gap * gap]
            if not near:
                continue
            _, best = min(near)
            j = cand[best]
            keep, gone = (a, best) if (m[i] > m[j] or (m[i] == m[j] and a < best)) else (best, a)
            ik, ig = cand[keep], cand[gone]
            M = m[ik] + m[ig]
            x[ik] = (m[ik] * x[ik] + m[ig] * x[ig]) / M
            u[ik] = (m[ik] * u[ik] + m[ig] * u[ig]) / M
            m[ik], m[ig] = M, 0.0
            skip[gone] = True
            found += 1
        merged += found
        if found == 0:
            return merged

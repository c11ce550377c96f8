r"""Every birth, removal and merge of particles at the coupled interface.

The corrective increments ``delta m**`` (:mod:`hybrid.coupling.correction`) change the
masses of existing particles; what they cannot place changes the particle count. The
rules that do, all here (their reasons and measurements: ``docs/method/coupling.md``,
"Particle count"):

* **Removal** (:func:`remove_leaving`, :func:`drain`): a candidate whose position after
  the step is more than ``dx`` outside the SPH region, or whose mass fell below
  ``m_min``, is removed and its mass enters the imbalance of its nearest segment; a
  column front drained below ``m_min`` is removed and its rest waits on the segment.
* **Birth** (:func:`birth`, :func:`crowded`): the rest of an inflow the particles
  around a segment cannot take is born on the segment (at most ``m_max``, from
  ``m_create``) when the birth crowds nobody: the column's front at least ``clearance``
  deep, no particle of either fluid within ``clearance`` of the midpoint nor within
  ``gap`` of the new centre. Otherwise the crowded particle (or, if it is of the other
  fluid, the nearest one of the birth's fluid) takes the mass. New particles sit half
  their cuboid height inside, one per segment and fluid (:func:`new_particles`).
* **Excess** (:func:`split_excess`): a particle heavier than ``m_max`` by ``m_min`` or
  more keeps ``m_max``; its excess fills the particles around it and the rest is born on
  its column's segment when that crowds nobody.
* **Close pairs** (:func:`merge_close`): two candidates of one fluid closer than
  ``gap`` merge.
* **Light particles away from the interface** (:func:`merge_light`, and over ranks
  :func:`merge_light_distributed`): a fluid particle lighter than ``m_0 / 2`` farther
  than ``reach`` from every segment merges into its nearest particle of its fluid.

Every merge is :func:`merge_pair` (serially and on several ranks): masses add,
position and velocity become mass-weighted means, so mass and momentum are conserved
exactly. :func:`compact` deletes the removed rows from the particle storage.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from numba import njit

from hybrid.coupling.cells import candidate_grid, nearest_of_fluid
from hybrid.coupling.columns import column_fronts, fill_around
from hybrid.sph.gather import gather_rows
from hybrid.sph.particles import FLUID


# ---------------------------------------------------------------------- merging
@njit(cache=True)
def merge_pair(x, u, m, keep, gone):
    r"""Row ``gone`` merges into row ``keep``:

    .. math:: M = m_k + m_g, \quad \vec x_k \leftarrow (m_k \vec x_k + m_g \vec x_g) / M,
              \quad \vec u_k \leftarrow (m_k \vec u_k + m_g \vec u_g) / M,

    ``m_k <- M``, ``m_g <- 0`` (mass and momentum conserved exactly). The one merge of
    the coupling, in place."""
    mk = m[keep]
    mg = m[gone]
    M = mk + mg
    for d in range(2):
        x[keep, d] = (mk * x[keep, d] + mg * x[gone, d]) / M
        u[keep, d] = (mk * u[keep, d] + mg * u[gone, d]) / M
    m[keep] = M
    m[gone] = 0.0


@njit(cache=True)
def merge_close(cand, x, u, fluid, m, gap, skip, h):
    """Merge candidates of one fluid closer than ``gap``; return the number of merges.

    For each candidate in order, its nearest unflagged partner of the same fluid within
    ``gap`` is found; the lighter of the two (the later one when equal) merges into the
    other (:func:`merge_pair`) and is flagged in ``skip`` (the caller removes it).
    Merging moves a particle, so passes repeat until one finds no pair. ``x``, ``u``,
    ``m`` in place (rows ``cand``).
    """
    merged = 0
    g2 = gap * gap
    while True:
        origin, dims, c_order, c_start = candidate_grid(cand, x, h)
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
                    g = ix * dims[1] + iy
                    for q in range(c_start[g], c_start[g + 1]):
                        b = c_order[q]
                        j = cand[b]
                        if b != a and not skip[b] and fluid[j] == k:
                            d2 = (x[j, 0] - x[i, 0]) ** 2 + (x[j, 1] - x[i, 1]) ** 2
                            if d2 < best_d or (d2 == best_d and best >= 0 and b < best):
                                best_d = d2
                                best = b
            if best < 0:
                continue
            # the lighter one goes; on equal masses the later candidate
            keep, gone = (a, best) if (m[i] > m[cand[best]]
                                       or (m[i] == m[cand[best]] and a < best)) else (best, a)
            merge_pair(x, u, m, cand[keep], cand[gone])
            skip[gone] = True
            found += 1
        merged += found
        if found == 0:
            return merged


@njit(cache=True)
def light_rows(kind, fluid, m, n, sel, limit):
    """Ascending rows ``i < n`` of kind ``sel`` with ``m_i < limit[fluid_i]`` (one pass;
    the merge of light particles asks for them every step)."""
    out = np.empty(n, dtype=np.int64)
    k = 0
    for i in range(n):
        if kind[i] == sel and m[i] < limit[fluid[i]]:
            out[k] = i
            k += 1
    return out[:k]


@njit(cache=True)
def merge_into_nearest(away, n, kind, sel, x, u, m, fluid, remove, k_near):
    """The merges of :func:`merge_light` by passes over the rows: for each row of
    ``away`` in order, its ``k_near`` nearest rows ``j < n`` of kind ``sel`` (Euclidean,
    at their positions before any merge of the call, from its current position; nearer
    first, on equal distances the lower row) are tried in order, and it merges
    (:func:`merge_pair`) into the first that is another row of its fluid not in
    ``remove``, which then marks it. Returns the number of merges. A pass costs ``n``
    distances, against a KD-tree's build of ``n log n``: the cheaper for the few light
    particles of a step."""
    k = k_near
    best_d = np.empty(k)
    best_j = np.empty(k, dtype=np.int64)
    # the rows a merge moved, with their positions before it
    moved = np.zeros(n, dtype=np.bool_)
    slot = np.empty(n, dtype=np.int64)
    x_before = np.empty((len(away), 2))
    n_moved = 0
    merged = 0
    for i in away:
        xi0 = x[i, 0]
        xi1 = x[i, 1]
        have = 0
        for j in range(n):
            if kind[j] != sel:
                continue
            if moved[j]:
                d0 = x_before[slot[j], 0] - xi0
                d1 = x_before[slot[j], 1] - xi1
            else:
                d0 = x[j, 0] - xi0
                d1 = x[j, 1] - xi1
            d2 = d0 * d0 + d1 * d1
            if have == k and d2 >= best_d[k - 1]:
                continue
            # insert after every kept one at most as near (ties: the lower row first)
            b = have if have < k else k - 1
            while b > 0 and best_d[b - 1] > d2:
                best_d[b] = best_d[b - 1]
                best_j[b] = best_j[b - 1]
                b -= 1
            best_d[b] = d2
            best_j[b] = j
            if have < k:
                have += 1
        for q in range(have):
            j = best_j[q]
            if j != i and not remove[j] and fluid[j] == fluid[i]:
                if not moved[j]:
                    moved[j] = True
                    slot[j] = n_moved
                    x_before[n_moved, 0] = x[j, 0]
                    x_before[n_moved, 1] = x[j, 1]
                    n_moved += 1
                merge_pair(x, u, m, j, i)
                remove[i] = True
                merged += 1
                break
    return merged


#: up to this many light particles away from the interface a step merges them by
#: passes over every row (:func:`merge_into_nearest`); more, through one KD-tree
PASSES_UP_TO = 32


def merge_light(P: Any, seg_tree: Any, m0: np.ndarray, reach: float,
                light: float = 0.5, k_near: int = 8) -> int:
    """Merge light fluid particles that are no longer at the interface.

    Particles created at the interface start light and grow while they are the front
    of their segment's column. An oblique flow can carry one out of the column before
    it is full; once farther than ``reach`` from every segment, a particle lighter than
    ``light m0`` merges (:func:`merge_pair`) into the first of its ``k_near`` nearest
    fluid particles (among the positions before any merge) that is of its fluid and
    not removed, or such particles would accumulate and lower the resolution. Removes
    the merged rows (:func:`compact`); returns the number of merges.

    A light particle with no particle of its fluid among its nearest stays, and is
    looked at again every step: the nearest are found by passes over the rows
    (:func:`merge_into_nearest`) for up to :data:`PASSES_UP_TO` particles, through a
    KD-tree for more (the same merges; tested).
    """
    from scipy.spatial import cKDTree

    n = P.n
    lt = light_rows(P.kind, P.fluid, P.m, n, FLUID, light * np.asarray(m0, dtype=float))
    if len(lt) == 0:
        return 0
    d_seg, _ = seg_tree.query(P.x[lt], k=1)
    away = lt[d_seg > reach]
    if len(away) == 0:
        return 0
    remove = np.zeros(n, dtype=bool)
    if len(away) <= PASSES_UP_TO:
        merged = merge_into_nearest(away, n, P.kind, FLUID, P.x, P.u, P.m, P.fluid, remove,
                                    k_near)
    else:
        rows = np.flatnonzero(P.kind[:n] == FLUID)
        if len(rows) < 2:
            return 0
        tree = cKDTree(P.x[rows])
        merged = 0
        for i in away:
            _, near = tree.query(P.x[i], k=min(k_near, len(rows)))
            for j in rows[np.atleast_1d(near)]:
                if j != i and not remove[j] and P.fluid[j] == P.fluid[i]:
                    merge_pair(P.x, P.u, P.m, j, i)
                    remove[i] = True
                    merged += 1
                    break
    if merged:
        compact(P, remove)
    return merged


def _rows_of(gid_sorted_order: np.ndarray, gid_local: np.ndarray, want: np.ndarray
             ) -> np.ndarray:
    """Local rows of the global ids ``want`` (-1 where not held)."""
    s = gid_local[gid_sorted_order]
    k = np.searchsorted(s, want)
    k = np.minimum(k, len(s) - 1) if len(s) else np.zeros(len(want), dtype=np.int64)
    ok = (s[k] == want) if len(s) else np.zeros(len(want), dtype=bool)
    return np.where(ok, gid_sorted_order[k] if len(s) else -1, -1)


class _Table:
    """The replicated table of :func:`merge_light_distributed`: per global id a slot of
    ``x (2), u (2), m, fluid``, grown as the search meets new particles."""

    def __init__(self, rows: np.ndarray) -> None:
        self.slot = {int(g): a for a, g in enumerate(rows[:, 0])}
        self.x = np.ascontiguousarray(rows[:, 1:3])
        self.u = np.ascontiguousarray(rows[:, 3:5])
        self.m = np.ascontiguousarray(rows[:, 5])
        self.fluid = rows[:, 6].copy()

    def add(self, gids: list[int], rows: list[np.ndarray]) -> None:
        if not gids:
            return
        r = np.array(rows)
        start = len(self.m)
        for a, g in enumerate(gids):
            self.slot[g] = start + a
        self.x = np.concatenate([self.x, r[:, 0:2]])
        self.u = np.concatenate([self.u, r[:, 2:4]])
        self.m = np.concatenate([self.m, r[:, 4]])
        self.fluid = np.concatenate([self.fluid, r[:, 5]])

    def row(self, g: int) -> np.ndarray:
        a = self.slot[g]
        return np.array([self.x[a, 0], self.x[a, 1], self.u[a, 0], self.u[a, 1], self.m[a]])


def merge_light_distributed(comm: Any, P: Any, seg_tree: Any, m0: np.ndarray, reach: float,
                            light: float = 0.5, k_near: int = 8, note: Any = None
                            ) -> tuple[np.ndarray, dict[int, np.ndarray], int, list]:
    """The merges of :func:`merge_light` over ranks.

    Each rank holds the fluid particles ``[0, P.n_own)``. Returns ``(remove, changed,
    merged, notes)``: this rank's rows to delete, for this rank's rows that received
    mass their new ``[x0, x1, u0, u1, m]``, the number of merges on all ranks, and every
    rank's ``note`` (any picklable object, carried by the first gather so that the
    caller needs no collective of its own). Collective; the same merges on every rank
    and, with one rank, the serial function's (tested).

    The serial rule, replayed on a replicated table: for each light fluid particle
    farther than ``reach`` from every segment, in global-id order, merge it
    (:func:`merge_pair`) into the first of its ``k_near`` nearest fluid particles
    (Euclidean, the KD-tree's, among the positions before any merge of the step,
    queried from its current position) that is another particle of its fluid not
    removed yet. The nearest are found per rank among its own particles and combined
    (ties by global id). A light particle moved by an earlier merge of the step is
    queried again from where it is now (a new round of the collective search).
    """
    from scipy.spatial import cKDTree

    n = P.n_own
    rows = np.flatnonzero(P.kind[:n] == FLUID)
    fl = P.fluid[rows]
    lt = P.m[rows] < light * m0[fl]
    away = np.zeros(0, dtype=np.int64)
    if lt.any():
        d_seg, _ = seg_tree.query(P.x[rows[lt]], k=1)
        away = rows[lt][d_seg > reach]
    # gid, x, u, m, fluid of the light particles, on every rank, in gid order
    mine = np.column_stack([P.gid[away], P.x[away], P.u[away], P.m[away], P.fluid[away]])
    if comm is None or comm.size == 1:
        table_rows, notes = mine, [note]
    else:
        both = comm.allgather((mine, note))
        table_rows = np.concatenate([b[0] for b in both])
        notes = [b[1] for b in both]
    remove_out = np.zeros(0, dtype=np.int64)
    if len(table_rows) == 0:
        return remove_out, {}, 0, notes
    table_rows = table_rows[np.argsort(table_rows[:, 0], kind="stable")]
    T = _Table(table_rows)
    away_g = [int(r[0]) for r in table_rows]
    tree = cKDTree(P.x[rows]) if len(rows) else None
    kq = min(k_near, len(rows))
    removed: set[int] = set()
    changed: set[int] = set()
    pos = 0
    while pos < len(away_g):
        q = np.array([T.x[T.slot[g]] for g in away_g[pos:]])
        # this rank's nearest own fluid particles of each query point
        if kq:
            d, j = tree.query(q, k=kq)
            d, j = d.reshape(len(q), kq), j.reshape(len(q), kq)
            r = rows[j]
            cand = np.column_stack([np.repeat(np.arange(len(q)), kq), d.ravel(),
                                    P.gid[r].ravel(), P.x[r].reshape(-1, 2),
                                    P.u[r].reshape(-1, 2), P.m[r].ravel(), P.fluid[r].ravel()])
        else:
            cand = np.zeros((0, 9))
        allc = cand if comm is None or comm.size == 1 else gather_rows(comm, cand, None)
        near: list[list[int]] = [[] for _ in range(len(q))]
        o = np.lexsort((allc[:, 2], allc[:, 1], allc[:, 0]))
        new_g: list[int] = []
        new_r: list[np.ndarray] = []
        seen: set[int] = set()
        for c in allc[o]:
            a = int(c[0])
            if len(near[a]) < k_near:
                g = int(c[2])
                near[a].append(g)
                if g not in T.slot and g not in seen:
                    seen.add(g)
                    new_g.append(g)
                    new_r.append(c[3:])
        T.add(new_g, new_r)
        dirty: set[int] = set()
        for a, i in enumerate(away_g[pos:]):
            if i in dirty:
                break  # moved by a merge of this round: query again from its place now
            si = T.slot[i]
            for jg in near[a]:
                sj = T.slot[jg]
                if jg != i and jg not in removed and T.fluid[sj] == T.fluid[si]:
                    merge_pair(T.x, T.u, T.m, sj, si)
                    removed.add(i)
                    changed.add(jg)
                    dirty.add(jg)
                    break
            pos += 1
    order = np.argsort(P.gid[:n], kind="stable")
    gone = np.array(sorted(removed), dtype=np.int64)
    r_gone = _rows_of(order, P.gid[:n], gone)
    remove_out = r_gone[r_gone >= 0]
    keep = np.array(sorted(changed - removed), dtype=np.int64)
    r_keep = _rows_of(order, P.gid[:n], keep)
    out = {int(r): T.row(int(g)) for r, g in zip(r_keep, keep) if r >= 0}
    return remove_out, out, len(removed), notes


# ---------------------------------------------------------------------- removal
def remove_leaving(cand: np.ndarray, x_new: np.ndarray, m: np.ndarray, fluid: np.ndarray,
                   inside: Callable[[np.ndarray], np.ndarray], seg_tree: Any, dx: float,
                   m_min: np.ndarray, imbalance: np.ndarray, remove: np.ndarray) -> None:
    """Candidates more than ``dx`` outside the SPH region after the step, or lighter
    than ``m_min`` of their fluid, are flagged in ``remove``; their mass enters the
    imbalance of the segment nearest to their new position (in candidate order).
    In place."""
    far_out = ~np.asarray(inside(x_new[cand]), dtype=bool)
    if far_out.any():
        d_out, _ = seg_tree.query(x_new[cand[far_out]], k=1)
        far_out[far_out] = d_out > dx
    gone = far_out | (m[cand] < m_min[fluid[cand]])
    if gone.any():
        _, nearest = seg_tree.query(x_new[cand[gone]], k=1)
        for i, s in zip(cand[gone], np.atleast_1d(nearest)):
            imbalance[s, fluid[i]] += m[i]
            remove[i] = True


@njit(cache=True)
def drain(dm, c, C, m_min_k, pending, s, k):
    """Take ``dm < 0`` from candidate ``c`` of the
    :class:`~hybrid.coupling.candidates.Candidates` ``C`` (at most its mass); below
    ``m_min_k`` it is flagged in ``C.skip`` (removed by the caller) and its rest waits in
    ``pending[s, k]``. Returns what is still to take."""
    m = C.m
    i = C.cand[c]
    put = max(dm, -m[i])
    m[i] += put
    dm -= put
    if m[i] < m_min_k:
        C.skip[c] = True
        pending[s, k] += m[i]
        m[i] = 0.0
    return dm


def compact(P: Any, remove: np.ndarray) -> None:
    """Delete the live particles flagged in ``remove`` (order of the rest kept)."""
    n = P.n
    keep = ~remove[:n]
    k = int(keep.sum())
    for name in ("x", "u", "rho", "m", "p", "V", "fluid", "kind", "gid"):
        a = getattr(P, name)
        a[:k] = a[:n][keep]
    P.kind[k:n] = 3  # DEACTIVATED beyond n, as Particles.reserve leaves spare rows
    P.n = k


# ---------------------------------------------------------------------- births
@njit(cache=True)
def crowded(s, k, born, C, r_s, n_s, R):
    """The particle that a birth of fluid ``k`` and mass ``born`` on segment ``s`` would
    crowd, as an index into ``C.cand``; -1 if none.

    Crowded: a particle of any fluid within ``clearance`` of the segment's midpoint (at
    a straight interface this is the column rule "the front is at least ``clearance``
    deep"), or within ``gap`` of the new particle's centre, which sits half its cuboid
    height ``born / m_max dx`` inside (``n_s`` points out of the SPH). The nearest
    such. (Any fluid: where the two fluids meet the boundary, a birth next to a
    particle of the other fluid makes close pairs no merge can undo.) Candidates
    flagged in ``C.skip`` do not crowd; ``C``, ``R``: the
    :class:`~hybrid.coupling.candidates.Candidates` and
    :class:`~hybrid.coupling.candidates.Rules`."""
    b = nearest_of_fluid(r_s[s], -1, C.cand, C.x, C.fluid, C.skip, R.clearance, False, C.m,
                         R.m_max, -1, C.grid)
    if b >= 0:
        return b
    half = 0.5 * born / R.m_max[k] * R.dx
    p = np.empty(2)
    p[0] = r_s[s, 0] - n_s[s, 0] * half
    p[1] = r_s[s, 1] - n_s[s, 1] * half
    return nearest_of_fluid(p, -1, C.cand, C.x, C.fluid, C.skip, R.gap, False, C.m, R.m_max,
                            -1, C.grid)


@njit(cache=True)
def birth(s, k, dm, front, front_d, C, r_s, n_s, R, pending, out, n_new):
    """The rest ``dm > 0`` of fluid ``k`` on segment ``s`` that no particle around could
    take: born (``min(dm, m_max)``, from ``m_create``; the rest waits in ``pending``)
    unless the birth would crowd a particle (the column's ``front``, an index into
    ``C.cand``, less than ``clearance`` deep at ``front_d``, or :func:`crowded`); then the
    crowded particle takes it, or, if it is of the other fluid, the nearest particle of
    fluid ``k`` within ``radius`` (without one it waits). Births go to entry ``n_new``
    of the :class:`~hybrid.coupling.candidates.Births` ``out``; returns the new number
    of births."""
    cand, fluid, m = C.cand, C.fluid, C.m
    born = min(dm, R.m_max[k])
    if front_d < R.clearance:
        b = front
    else:
        b = crowded(s, k, born, C, r_s, n_s, R)
    if b >= 0 and fluid[cand[b]] != k:
        # crowded by another fluid: the nearest particle of this one takes it
        b = nearest_of_fluid(r_s[s], k, cand, C.x, fluid, C.skip, R.radius, False, m,
                             R.m_max, -1, C.grid)
        if b < 0:
            pending[s, k] += dm
            return n_new
        m[cand[b]] += dm
    elif b >= 0:
        m[cand[b]] += dm
    elif dm >= R.m_create[k]:
        out.seg[n_new] = s
        out.fluid[n_new] = k
        out.mass[n_new] = born
        n_new += 1
        pending[s, k] += dm - born
    else:
        pending[s, k] += dm
    return n_new


@njit(cache=True)
def split_excess(C, r_s, n_s, R, born, out):
    """Candidates heavier than ``m_max`` by ``m_min`` or more keep ``m_max`` and
    hand the excess over.

    The excess fills the particles of their fluid within ``radius`` that are not full,
    nearest first; the rest (at most ``m_max``; from ``m_min``, the lightest particle
    kept) is born on their column's segment when the birth crowds nobody (that column's
    front at least ``clearance`` deep, and :func:`crowded`) and
    nothing was born there this step (``born[s, k]``, updated), and stays on the
    particle otherwise. Candidates flagged in ``C.skip`` take no part. Returns the
    number of births (to the :class:`~hybrid.coupling.candidates.Births` ``out``).
    """
    cand, x, fluid, m, skip = C.cand, C.x, C.fluid, C.m, C.skip
    m_min, m_max = R.m_min, R.m_max
    front, front_d = column_fronts(cand, C.col, C.depth, skip, r_s.shape[0])
    n = 0
    for c in range(cand.shape[0]):
        i = cand[c]
        k = fluid[i]
        if skip[c] or m[i] - m_max[k] < m_min[k]:
            continue
        excess = fill_around(m[i] - m_max[k], x[i], k, cand, x, fluid, m, m_max, R.radius,
                             skip, i, C.grid)
        m[i] = m_max[k]
        s = C.col[c]
        put = min(excess, m_max[k])
        if (excess >= m_min[k] and s >= 0 and not born[s, k] and front_d[s] >= R.clearance
                and crowded(s, k, put, C, r_s, n_s, R) < 0):
            out.seg[n] = s
            out.fluid[n] = k
            out.mass[n] = put
            born[s, k] = True
            n += 1
            excess -= put
        m[i] += excess
    return n


def new_particles(seg: np.ndarray, fluid: np.ndarray, mass: np.ndarray, r_s: np.ndarray,
                  n_s: np.ndarray, area_s: np.ndarray, rho_s: np.ndarray, u_s: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The births ``(seg, fluid, mass)`` of a step as particles, one per segment and
    fluid (masses of one pair added, in birth order): ``x, u, rho, m, fluid``.

    A new particle has the segment's velocity and phase density, and its cuboid touches
    the boundary: its centre sits half its height ``m / (rho A_s)`` inside (``n_s`` out
    of the SPH)."""
    new: dict[tuple[int, int], float] = {}
    for s_i, k, mm in zip(seg, fluid, mass):
        key = (int(s_i), int(k))
        new[key] = new.get(key, 0.0) + float(mm)
    new_seg = np.asarray([key[0] for key in new], dtype=np.int64)
    new_fluid = np.asarray([key[1] for key in new], dtype=np.int64)
    new_mass = np.asarray(list(new.values()), dtype=float)
    if len(new_seg) == 0:
        return np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), new_mass, new_fluid
    new_rho = rho_s[new_seg, new_fluid]
    height = new_mass / (np.maximum(new_rho, 1e-300) * area_s[new_seg])
    new_x = r_s[new_seg] - n_s[new_seg] * (0.5 * height)[:, None]
    return new_x, u_s[new_seg], new_rho, new_mass, new_fluid

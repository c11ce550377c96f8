r"""The SPH band of a coupled run decomposed over MPI ranks.

The particles are cut into slabs (:class:`~hybrid.sph.decomposition.Slabs`) across the
SPH region's longer extent, the axis along which a band such as the Kelvin–Helmholtz
one is long and, usually, periodic: each rank steps the particles of its slab with the
SPH-only machinery (halo each stage, migration at neighbour rebuilds, periodic wrap).
Ghosts are static lattice points and belong to the rank whose slab holds them; their
states still come from the outer domain's reconstruction of *all* ghosts, summed over
ranks (:meth:`~hybrid.coupling.vof_outer.VoFOuter.ghost_states`), so every rank knows
every ghost's state and refreshes its halo copies of ghosts too (their fluid is not
part of the halo's per-stage update).

What acts across the interface is replicated instead of split: after the SPH step every
rank sends the **boundary layer** of its particles (those a Shepard sum at a segment
can see, and the exchange's candidates, :func:`layer_rows`) to all ranks
(:func:`gather_layer`, one ``Allgatherv``), and every rank runs the Shepard sums at the
segments and the whole mass exchange (eqs. (5)–(8), III.B) on the same layer, in
global-id order. Because the serial run keeps its rows in global-id order too, the
layer holds the same particles in the same order as the rows the serial run's kernels
select, so segment states, mass changes, removals and creations are the serial ones bit
for bit. Each rank then applies them to the particles it owns; a created particle goes
to the rank whose slab holds it, with the global id the serial run gives it.

Merging light particles (:func:`~hybrid.coupling.stepper.merge_light`) needs the
nearest particles of each light one, which may sit on another rank:
:func:`merge_light_distributed` gathers the light particles, takes the 8 nearest of
each from every rank's own particles and keeps the 8 nearest overall (ties by global
id), then every rank replays the serial rule on that small replicated table.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hybrid.sph.decomposition import Slabs
from hybrid.sph.gather import gather_rows
from hybrid.sph.particles import FLUID


def coupled_slabs(scene: Any, size: int, width: float) -> Slabs:
    """Slabs across the longer extent of ``scene.regions.sph`` for ``size`` ranks.

    When the domain is periodic along that axis and the region spans the period (the
    Kelvin–Helmholtz band), the slabs tile the period and wrap; otherwise they tile the
    region's bounds and the edge slabs reach to infinity. Raises
    :class:`~hybrid.errors.ConfigError` when a slab would be thinner than ``width``.
    """
    (blo, bhi) = scene.regions.sph.bounds()
    ext = np.asarray(bhi, float) - np.asarray(blo, float)
    axis = 0 if ext[0] >= ext[1] else 1
    d = scene.domain
    span = float(d.hi[axis] - d.lo[axis])
    periodic = bool(d.periodic[axis]) and ext[axis] >= span - 1e-12 * span
    lo = np.array(blo, float)
    hi = np.array(bhi, float)
    other = 1 - axis
    # Slabs.for_domain picks the longer side of the box it gets: give it a box that is
    # the band along `axis` and shorter across
    lo[other], hi[other] = 0.0, 0.0
    if periodic:
        lo[axis], hi[axis] = float(d.lo[axis]), float(d.hi[axis])
    per = [False, False]
    per[axis] = periodic
    return Slabs.for_domain(lo, hi, (per[0], per[1]), size, width)


#: columns of a boundary-layer row: gid, kind, fluid, x (2), x_old (2), u (2), rho, m, p, V
LAYER_COLUMNS = 13


def pack_layer(P: Any, rows: np.ndarray, x_old: np.ndarray) -> np.ndarray:
    """Rows ``rows`` of the particles as layer rows (see :data:`LAYER_COLUMNS`)."""
    out = np.empty((len(rows), LAYER_COLUMNS))
    out[:, 0] = P.gid[rows]
    out[:, 1] = P.kind[rows]
    out[:, 2] = P.fluid[rows]
    out[:, 3:5] = P.x[rows]
    out[:, 5:7] = x_old[rows]
    out[:, 7:9] = P.u[rows]
    out[:, 9] = P.rho[rows]
    out[:, 10] = P.m[rows]
    out[:, 11] = P.p[rows]
    out[:, 12] = P.V[rows]
    return out


class Layer:
    """The boundary layer as contiguous arrays in global-id order (every rank the same).

    Attributes
    ----------
    gid, kind, fluid, x, x_old, u, rho, m, p, V : per-row arrays.
    mine : positions in the layer of this rank's rows, in the order of the rows sent.
    """

    def __init__(self, rows: np.ndarray, n_mine: int, start: int) -> None:
        order = np.argsort(rows[:, 0], kind="stable")
        r = rows[order]
        self.n = len(r)
        self.gid = np.rint(r[:, 0]).astype(np.int64)
        self.kind = np.rint(r[:, 1]).astype(np.int32)
        self.fluid = np.rint(r[:, 2]).astype(np.int32)
        self.x = np.ascontiguousarray(r[:, 3:5])
        self.x_old = np.ascontiguousarray(r[:, 5:7])
        self.u = np.ascontiguousarray(r[:, 7:9])
        self.rho = np.ascontiguousarray(r[:, 9])
        self.m = np.ascontiguousarray(r[:, 10])
        self.p = np.ascontiguousarray(r[:, 11])
        self.V = np.ascontiguousarray(r[:, 12])
        where = np.empty(len(order), dtype=np.int64)
        where[order] = np.arange(len(order))
        self.mine = where[start:start + n_mine]


class WholeLayer:
    """One rank: the live particles themselves as the layer (views, no copy; rows are
    in global-id order already), ``mine`` the slice of all of them."""

    def __init__(self, P: Any, x_old: np.ndarray) -> None:
        n = P.n
        self.n = n
        for name in ("gid", "kind", "fluid", "x", "u", "rho", "m", "p", "V"):
            setattr(self, name, getattr(P, name)[:n])
        self.x_old = x_old[:n]
        self.mine = slice(0, n)


def gather_layer(comm: Any, P: Any, rows: np.ndarray, x_old: np.ndarray) -> Layer:
    """Every rank's layer rows, on every rank, in global-id order (``Allgatherv``;
    serially just this rank's rows)."""
    mine = pack_layer(P, rows, x_old)
    if comm is None or comm.size == 1:
        return Layer(mine, len(rows), 0)
    counts = comm.allgather(len(rows))
    start = int(sum(counts[: comm.rank]))
    return Layer(gather_rows(comm, mine, root=None), len(rows), start)


def layer_rows(P: Any, n: int, x_old: np.ndarray, shepard_grid: Any, shepard_kinds: np.ndarray,
               exchange: Any) -> np.ndarray:
    """Rows ``i < n`` the interface kernels may read (ascending): the Shepard
    candidates at the new positions (:meth:`PointGrid.rows`) and the fluid particles
    the exchange takes as candidates (old position within ``reach + max A_s`` of a
    segment midpoint, :meth:`InterfaceExchange.candidates`)."""
    a = shepard_grid.rows(P.x, n, P.kind, shepard_kinds)
    b = exchange.candidates(x_old[:n], P.kind[:n] == FLUID)
    return np.union1d(a, b).astype(np.int64)


def _rows_of(gid_sorted_order: np.ndarray, gid_local: np.ndarray, want: np.ndarray
             ) -> np.ndarray:
    """Local rows of the global ids ``want`` (-1 where not held)."""
    s = gid_local[gid_sorted_order]
    k = np.searchsorted(s, want)
    k = np.minimum(k, len(s) - 1) if len(s) else np.zeros(len(want), dtype=np.int64)
    ok = (s[k] == want) if len(s) else np.zeros(len(want), dtype=bool)
    return np.where(ok, gid_sorted_order[k] if len(s) else -1, -1)


def merge_light_distributed(comm: Any, P: Any, seg_tree: Any, m0: np.ndarray, reach: float,
                            light: float = 0.5, k_near: int = 8, note: Any = None
                            ) -> tuple[np.ndarray, dict[int, np.ndarray], int, list]:
    """The merges of :func:`~hybrid.coupling.stepper.merge_light` over ranks.

    Each rank holds the fluid particles ``[0, P.n_own)``. Returns ``(remove, changed,
    merged, notes)``: this rank's rows to delete, for this rank's rows that received
    mass their new ``[x0, x1, u0, u1, m]``, the number of merges on all ranks, and every
    rank's ``note`` (any picklable object, carried by the first gather so that the
    caller needs no collective of its own). Collective; the same merges on every rank
    and, with one rank, the serial function's (tested).

    The serial rule, replayed on a replicated table: for each light fluid particle
    farther than ``reach`` from every segment, in global-id order, merge it into the
    first of its ``k_near`` nearest fluid particles (Euclidean, the KD-tree's,
    among the positions before any merge of the step, queried from its current
    position) that is another particle of its fluid not removed yet. The nearest are
    found per rank among its own particles and combined (ties by global id). A light
    particle moved by an earlier merge of the step is queried again from where it is
    now (a new round of the collective search).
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
    # the replicated table: gid -> current [x0, x1, u0, u1, m, fluid]
    table: dict[int, np.ndarray] = {int(r[0]): r[1:].copy() for r in table_rows}
    away_g = [int(r[0]) for r in table_rows]
    tree = cKDTree(P.x[rows]) if len(rows) else None
    kq = min(k_near, len(rows))
    removed: set[int] = set()
    changed: set[int] = set()
    pos = 0
    while pos < len(away_g):
        q = np.array([table[g][:2] for g in away_g[pos:]])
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
        for c in allc[o]:
            a = int(c[0])
            if len(near[a]) < k_near:
                g = int(c[2])
                near[a].append(g)
                if g not in table:
                    table[g] = c[3:].copy()
        dirty: set[int] = set()
        for a, i in enumerate(away_g[pos:]):
            if i in dirty:
                break  # moved by a merge of this round: query again from its place now
            ti = table[i]
            for jg in near[a]:
                tj = table[jg]
                if jg != i and jg not in removed and tj[5] == ti[5]:
                    mi, mj = ti[4], tj[4]
                    M = mi + mj
                    tj[0:2] = (mi * ti[0:2] + mj * tj[0:2]) / M
                    tj[2:4] = (mi * ti[2:4] + mj * tj[2:4]) / M
                    tj[4] = M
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
    out = {int(r): table[int(g)][:5].copy() for r, g in zip(r_keep, keep) if r >= 0}
    return remove_out, out, len(removed), notes

r"""The SPH band of a coupled run decomposed over MPI ranks .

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

Merging light particles needs the nearest particles of each light one, which may sit
on another rank: :func:`~hybrid.coupling.particle_count.merge_light_distributed`
replays the serial rule on a small replicated table.

A whole band (one rank, or replicated on the outer domain's ranks) takes the same kind
of superset as its layer: the rows near the interface, kept from step to step
(:class:`~hybrid.coupling.near_rows.NearRows`, :class:`RowsLayer`), or all its rows
when no such set stands.

The coupled stepper asks its **layout** (:class:`WholeBand` or :class:`SlabBand`, made
by :func:`band_layout`) every question whose answer depends on how the band is held:
which ghosts and new particles a rank owns, the boundary layer, how a failure is raised
and a particle named, the mass sums, and who writes the particles.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from hybrid.coupling.near_rows import NearRows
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


@njit(cache=True)
def _take_rows(rows, gid, kind, fluid, x, x_old, u, rho, m, p, V):
    """Rows ``rows`` of the per-row arrays, as new contiguous arrays (one pass)."""
    k = rows.shape[0]
    g, kd, fl = np.empty(k, np.int64), np.empty(k, np.int32), np.empty(k, np.int32)
    xs, xo, us = np.empty((k, 2)), np.empty((k, 2)), np.empty((k, 2))
    rs, ms, ps, vs = np.empty(k), np.empty(k), np.empty(k), np.empty(k)
    for a in range(k):
        i = rows[a]
        g[a], kd[a], fl[a] = gid[i], kind[i], fluid[i]
        for d in range(2):
            xs[a, d], xo[a, d], us[a, d] = x[i, d], x_old[i, d], u[i, d]
        rs[a], ms[a], ps[a], vs[a] = rho[i], m[i], p[i], V[i]
    return g, kd, fl, xs, xo, us, rs, ms, ps, vs


class RowsLayer:
    """One rank: the live rows ``rows`` (ascending, so in global-id order) as the layer,
    copies of their values (the :class:`Layer` of those rows without packing and
    sorting them)."""

    def __init__(self, P: Any, rows: np.ndarray, x_old: np.ndarray) -> None:
        (self.gid, self.kind, self.fluid, self.x, self.x_old, self.u, self.rho, self.m,
         self.p, self.V) = _take_rows(rows, P.gid, P.kind, P.fluid, P.x, x_old, P.u, P.rho,
                                      P.m, P.p, P.V)
        self.n = len(rows)
        self.mine = slice(0, self.n)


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


class WholeBand:
    """The whole SPH band on this rank: serial, or replicated on each rank of the outer
    domain's communicator (then rank 0 reports and writes the particles)."""

    #: the end-of-step checks travel with the merge's gather (:class:`SlabBand` only)
    checks_in_merge = False

    def __init__(self, rank: int = 0) -> None:
        self.comm = None
        self.rank = rank
        #: whether this rank's samples and field files hold the particles
        self.reports_particles = rank == 0
        #: the rows near the interface, kept from step to step (made at the first step)
        self.near: NearRows | None = None

    def owns(self, x: np.ndarray) -> np.ndarray:
        """Which of the points ``x`` this rank's particles take (all of them)."""
        return np.ones(len(x), dtype=bool)

    def boundary_layer(self, P: Any, n: int, x_old: np.ndarray, shepard_grid: Any,
                       shepard_kinds: np.ndarray, exchange: Any, period: np.ndarray
                       ) -> tuple[Any, Any]:
        """``(rows, layer)``: the rows near the interface (:class:`NearRows`, a layer of
        copies in global-id order, the rows' own order), or all live rows when no set of
        them stands (a row moved more than the margin, ``dx``, within the step)."""
        if self.near is None:
            radius = max(shepard_grid.radius, exchange.reach + float(np.max(exchange.area)))
            self.near = NearRows(shepard_grid.r, radius, exchange.dx)
        rows = self.near.get(P, n, x_old, period)
        if rows is None:
            return slice(0, n), WholeLayer(P, x_old)
        return rows, RowsLayer(P, rows, x_old)

    def raise_first(self, exc: Any) -> None:
        """Raise ``exc`` if there is one."""
        if exc is not None:
            raise exc

    def name(self, P: Any, i: int) -> int:
        """How a failure names particle row ``i``: its row."""
        return i

    def sum(self, values: np.ndarray) -> np.ndarray:
        """The sum over ranks of ``values`` (this rank's own)."""
        return values


class SlabBand:
    """The SPH band cut into slabs over the ranks of ``comm`` (``halo`` the SPH's)."""

    checks_in_merge = True
    reports_particles = True

    def __init__(self, comm: Any, halo: Any) -> None:
        self.comm = comm
        self.rank = comm.rank
        self.slabs = halo.slabs

    def owns(self, x: np.ndarray) -> np.ndarray:
        """Which of the points ``x`` lie in this rank's slab."""
        return self.slabs.owner(x) == self.rank

    def boundary_layer(self, P: Any, n: int, x_old: np.ndarray, shepard_grid: Any,
                       shepard_kinds: np.ndarray, exchange: Any, period: np.ndarray
                       ) -> tuple[Any, Any]:
        """``(rows, layer)``: this rank's :func:`layer_rows` and every rank's, gathered."""
        rows = layer_rows(P, n, x_old, shepard_grid, shepard_kinds, exchange)
        return rows, gather_layer(self.comm, P, rows, x_old)

    def raise_first(self, exc: Any) -> None:
        """The failure of the lowest rank that has one, raised on every rank
        (collective)."""
        from hybrid.errors import SolverFailure

        found = self.comm.allgather(None if exc is None else (str(exc), exc.step, exc.t))
        for f in found:
            if f is not None:
                raise SolverFailure(f[0], f[1], f[2])

    def name(self, P: Any, i: int) -> int:
        """How a failure names particle row ``i``: its global id."""
        return int(P.gid[i])

    def sum(self, values: np.ndarray) -> np.ndarray:
        """The sum over ranks of ``values``, in place (collective)."""
        from mpi4py import MPI

        self.comm.Allreduce(MPI.IN_PLACE, values, op=MPI.SUM)
        return values


def band_layout(sph: Any, comm: Any) -> WholeBand | SlabBand:
    """The layout of a coupled run's band: slabs when the SPH has a halo (decomposed),
    else the whole band on this rank of ``comm`` (the outer domain's, or None)."""
    if sph.halo is not None:
        return SlabBand(sph.comm, sph.halo)
    return WholeBand(0 if comm is None else comm.rank)

"""Coupled stepping of the SPH region and the outer domain (seed III.C).

One step ``t_n -> t_n+1`` with one ``dt`` for both domains:

1. ghost particles take the outer domain's state at ``t_n`` (``u``; ``rho`` from ``p`` by
   their fluid's EOS; fluid where ``alpha >= 0.5``);
2. the SPH advances (ghosts static, part of every sum);
3. Shepard interpolation of ``p, u, alpha`` at the segments from the SPH state at
   ``t_n+1`` (fluid particles and ghosts) gives the segment states ``X_s^{n+1}``;
4. the mass exchange (III.A–B, :class:`~hybrid.coupling.exchange.InterfaceExchange`)
   changes masses, removes and creates boundary particles so that the SPH gains exactly
   the prescribed ``sum_s Delta m_s``;
5. per facet, the mean of its segments' states is the outer domain's Dirichlet data and
   the sum of their ``Delta m`` the mass it gives up; the outer domain advances.
"""

from __future__ import annotations

import math
import time as _time
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit

from hybrid.coupling.exchange import InterfaceExchange
from hybrid.coupling.proximity import PointGrid, periodic_images
from hybrid.coupling.region import rows_outside_box
from hybrid.coupling.shepard import shepard_particles
from hybrid.eos import density
from hybrid.errors import SolverFailure
from hybrid.solver import Sample
from hybrid.sph.particles import FLUID, GHOST
from hybrid.sph.state import eos_pass_kind

#: the particles the segment states are interpolated from
_SHEPARD_KINDS = np.array([FLUID, GHOST], dtype=np.int32)


@njit(cache=True)
def transport_velocity(x, x_old, n, period, dt, out):
    """``out[i] = (x_i - x_old_i) / dt`` for ``i < n``, the displacement taken as its
    minimum image ``d - L rint(d / L)`` on axes of period ``L > 0``."""
    for i in range(n):
        for a in range(2):
            d = x[i, a] - x_old[i, a]
            L = period[a]
            if L > 0.0:
                d -= L * np.rint(d / L)
            out[i, a] = d / dt
    return out


def transport_velocity_reference(x: np.ndarray, x_old: np.ndarray,
                                 period: tuple[float, float], dt: float) -> np.ndarray:
    """NumPy reference of :func:`transport_velocity` (rows of ``x_old``)."""
    disp = x[: len(x_old)] - x_old
    for a in range(2):
        L = period[a]
        if L > 0:
            disp[:, a] -= L * np.round(disp[:, a] / L)
    return disp / dt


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


def _merge(P: Any, i: int, j: int) -> None:
    """Merge particle ``i`` into ``j``: masses add, position and velocity become
    mass-weighted means (mass and momentum conserved exactly), density is ``j``'s."""
    mi, mj = P.m[i], P.m[j]
    M = mi + mj
    P.x[j] = (mi * P.x[i] + mj * P.x[j]) / M
    P.u[j] = (mi * P.u[i] + mj * P.u[j]) / M
    P.m[j] = M


def merge_light(P: Any, seg_tree: Any, m0: np.ndarray, reach: float,
                light: float = 0.5) -> int:
    """Merge light fluid particles that are no longer at the interface.

    Rule (documented reasoning): particles created at the interface start light and
    grow while they are the front of their segment's column. An oblique flow can carry
    one out of the column before it is full; once farther than ``reach`` from every
    segment, a particle lighter than ``light m0`` merges into its nearest particle of the
    same fluid, or such particles would accumulate and lower the resolution. Merging
    conserves mass and momentum exactly (:func:`_merge`). Returns the number of merges.
    """
    from scipy.spatial import cKDTree

    n = P.n
    rows = np.flatnonzero(P.kind[:n] == FLUID)
    if len(rows) < 2:
        return 0
    fl = P.fluid[rows]
    lt = P.m[rows] < light * m0[fl]
    if not lt.any():
        return 0
    d_seg, _ = seg_tree.query(P.x[rows[lt]], k=1)
    away = rows[lt][d_seg > reach]
    if len(away) == 0:
        return 0
    remove = np.zeros(n, dtype=bool)
    tree = cKDTree(P.x[rows])
    merged = 0
    for i in away:
        _, near = tree.query(P.x[i], k=8)
        for j in rows[np.atleast_1d(near)]:
            if j != i and not remove[j] and P.fluid[j] == P.fluid[i]:
                _merge(P, i, j)
                remove[i] = True
                merged += 1
                break
    if merged:
        compact(P, remove)
    return merged


class CoupledStepper:
    """SPH region + outer domain, exchanging Dirichlet data and mass every step.

    Parameters
    ----------
    sph : the SPH solver of the region (its particles get the ghosts appended).
    outer : the outer domain (:class:`~hybrid.coupling.outer.Outer`).
    segments : midpoints, normals *into* the SPH region, tangents, areas, and the facet
        index of each segment (``facet``, 0..F-1 in the outer domain's facet order).
    ghost_x : (G, 2) ghost positions.
    inside : ``f(x) -> bool`` for the SPH region.
    box, period : the SPH domain box and periods (for Shepard).
    """

    mode = "coupled"

    def __init__(self, sph: Any, outer: Any, seg_x: np.ndarray, seg_n_in: np.ndarray,
                 seg_t: np.ndarray, seg_area: np.ndarray, seg_facet: np.ndarray,
                 n_facets: int, ghost_x: np.ndarray, inside: Any, box: tuple,
                 period: tuple[float, float], fluid_names: tuple[str, ...],
                 comm: Any = None) -> None:
        self.sph = sph
        #: the outer domain's communicator; the SPH region is replicated on its ranks
        #: (every rank steps the same particles), so only rank 0 reports them
        self.rank = 0 if comm is None else comm.rank
        self.outer = outer
        self.fluid_names = fluid_names
        P = sph.particles
        self.F = len(fluid_names)
        self.seg_x = np.ascontiguousarray(seg_x, float)
        self.seg_facet = np.asarray(seg_facet, np.int64)
        self.n_facets = int(n_facets)
        self.per_facet = np.bincount(self.seg_facet, minlength=self.n_facets).astype(float)
        self.exchange = InterfaceExchange(self.seg_x, -np.asarray(seg_n_in, float),
                                          np.asarray(seg_t, float), np.asarray(seg_area, float),
                                          sph.rho0_f, sph.dx, inside)
        self.box = box
        self.period = period
        self._period = np.asarray(period, dtype=float)
        self.H = sph.kernel.H
        self._cell_area = sph.dx ** 2
        # the particles a segment's Shepard sum can see: within H of a segment or of
        # one of its periodic images
        self._shepard_grid = PointGrid(periodic_images(self.seg_x, period), self.H)
        # ghosts go first, so that removing and appending fluid particles never moves
        # them: their rows stay [0, G)
        G = len(ghost_x)
        p_g, u_g, a_g = outer.ghost_states(ghost_x)
        fl_g = self._ghost_fluid(a_g)
        rho_g = self._rho(p_g, fl_g)
        n = P.n
        saved = [getattr(P, k)[:n].copy() for k in ("x", "u", "rho", "m", "fluid", "kind")]
        P.n = 0
        self.ghosts = P.append(ghost_x, u_g, rho_g, rho_g * sph.dx**2, fl_g, GHOST)
        P.append(*saved)
        sph.invalidate_neighbours()
        sph.refresh()
        self.t = 0.0
        self.step_index = 0
        self.stats = {"created": 0, "removed": 0, "merged": 0, "exchanged": np.zeros(self.F)}
        #: wall seconds per part of a step: the SPH, the coupling (ghosts, Shepard,
        #: exchange, merging, facet data) and the outer domain
        self.timers = {"sph": 0.0, "coupling": 0.0, "outer": 0.0}

    # ------------------------------------------------------------------ helpers
    def _ghost_fluid(self, alpha: np.ndarray) -> np.ndarray:
        return np.argmax(alpha, axis=1).astype(np.int32)

    def _rho(self, p: np.ndarray, fl: np.ndarray) -> np.ndarray:
        s = self.sph
        return np.asarray(density(p, s.rho0_f[fl], s.c_f[fl], s.gamma_f[fl], s.p_b), float)

    def segment_states(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Shepard ``p, u, alpha`` at the segments (fluid particles and ghosts)."""
        s = self.sph
        P = s.particles
        # the solver's p and V are those of the state after the step: its final update
        # evaluates the EOS of every fluid particle, and the ghosts' at the step's start
        rows = self._shepard_grid.rows(P.x, P.n, P.kind, _SHEPARD_KINDS)
        out, wsum = shepard_particles(self.seg_x, rows, P.x, P.u, P.p, P.V, P.fluid, self.F,
                                      self.H, self.box, self.period)
        if np.any(wsum <= 0):
            bad = int(np.flatnonzero(wsum <= 0)[0])
            raise SolverFailure(f"coupled step {self.step_index + 1} t={self.t:.6g}: segment "
                                f"{bad} at {tuple(self.seg_x[bad])} has no SPH neighbour",
                                self.step_index + 1, self.t)
        p_s, u_s, a_s = out[:, 0], out[:, 1:3], out[:, 3:]
        rho_s = np.column_stack([density(p_s, s.rho0_f[k], s.c_f[k], s.gamma_f[k], s.p_b)
                                 for k in range(self.F)])
        return p_s, u_s, a_s, rho_s

    # --------------------------------------------------------------- stepping
    def stable_dt(self) -> float:
        return min(self.sph.stable_dt(), self.outer.stable_dt())

    def advance(self, dt: float) -> None:
        s = self.sph
        P = s.particles
        g = self.ghosts
        self._check_mass(0.0)
        t0 = _time.perf_counter()
        # 1. ghosts at t_n
        p_g, u_g, a_g = self.outer.ghost_states(P.x[g])
        fl_g = self._ghost_fluid(a_g)
        P.u[g] = u_g
        P.fluid[g] = fl_g
        P.rho[g] = self._rho(p_g, fl_g)
        P.m[g] = P.rho[g] * self._cell_area
        n = P.n
        x_old = P.x[:n].copy()
        # 2. SPH step
        t1 = _time.perf_counter()
        s.advance(dt)
        t2 = _time.perf_counter()
        # transport velocity over the step, minimum image across periodic sides
        ut = transport_velocity(P.x, x_old, n, self._period, dt, np.empty((n, 2)))
        # 3. segment states at t_n+1
        p_s, u_s, a_s, rho_s = self.segment_states()
        # 4. mass exchange
        active = P.kind[:n] == FLUID
        res = self.exchange.step(x_old, P.x[:n], ut, P.rho[:n], P.m[:n], P.fluid[:n].astype(np.int64),
                                 active, a_s, rho_s, u_s, dt, self._alpha_in())
        P.m[:n] = res.m
        if res.n_removed:
            compact(P, res.remove)
        if len(res.new_m):
            P.append(res.new_x, res.new_u, res.new_rho, res.new_m,
                     res.new_fluid.astype(np.int32), FLUID)
        merged = merge_light(P, self.exchange._tree, self.exchange.m0, 1.5 * s.dx)
        if res.n_removed or len(res.new_m) or merged:
            s.invalidate_neighbours()
        # the exchange changed masses (and merging positions): volumes m / rho and
        # pressures of the fluid particles for the next step's first stage
        eos_pass_kind(P.n, FLUID, P.rho, P.m, P.p, P.V, P.fluid, P.kind, s.rho0_f, s.c_f,
                      s.gamma_f, s.p_b)
        self.stats["merged"] += merged
        self._check_outside()
        self._check_mass(dt)
        self.stats["created"] += len(res.new_m)
        self.stats["removed"] += res.n_removed
        self.stats["exchanged"] += res.prescribed
        # 5. the outer domain: facet Dirichlet data and the mass it gives up
        dm = np.zeros((self.n_facets, self.F))
        np.add.at(dm, self.seg_facet, self.exchange._dm)
        pf = np.bincount(self.seg_facet, weights=p_s, minlength=self.n_facets) / self.per_facet
        uf = np.column_stack([np.bincount(self.seg_facet, weights=u_s[:, a],
                                          minlength=self.n_facets) for a in range(2)]) / self.per_facet[:, None]
        af = np.column_stack([np.bincount(self.seg_facet, weights=a_s[:, k],
                                          minlength=self.n_facets) for k in range(self.F)]) / self.per_facet[:, None]
        self.outer.set_interface(pf, uf, af, dm)
        t3 = _time.perf_counter()
        self.outer.advance(dt)
        tm = self.timers
        tm["sph"] += t2 - t1
        tm["coupling"] += (t1 - t0) + (t3 - t2)
        tm["outer"] += _time.perf_counter() - t3
        self.t += dt
        self.step_index += 1

    def _check_mass(self, dt: float) -> None:
        """Stop on a particle of negative mass (a bookkeeping error, never physics)."""
        P = self.sph.particles
        negative = np.flatnonzero(P.m[: P.n] < 0)
        if len(negative):
            i = int(negative[0])
            raise SolverFailure(f"coupled step {self.step_index + 1} t={self.t + dt:.6g}: "
                                f"particle {i} at {tuple(P.x[i])} has negative mass "
                                f"{P.m[i]!r}", self.step_index + 1, self.t + dt)

    def _check_outside(self) -> None:
        """A fluid particle outside the SPH region and farther than ``H`` from every
        segment is stuck there (the exchange removes those within reach): stop."""
        P = self.sph.particles
        n = P.n
        box = getattr(self.exchange.inside, "box", None)
        if box is not None:  # only rows outside the closed box can be outside the region
            rows = rows_outside_box(P.x, P.kind, n, FLUID, box[0], box[1])
        else:
            rows = np.flatnonzero(P.kind[:n] == FLUID)
        out = rows[~np.asarray(self.exchange.inside(P.x[rows]), dtype=bool)]
        if len(out) == 0:
            return
        d, _ = self.exchange._tree.query(P.x[out], k=1)
        far = out[d > self.H]
        if len(far):
            i = int(far[0])
            raise SolverFailure(f"coupled step {self.step_index + 1} t={self.t:.6g}: particle "
                                f"{i} (fluid {self.fluid_names[P.fluid[i]]!r}) at "
                                f"{tuple(np.round(P.x[i], 9))} is outside the SPH region, "
                                f"farther than H from the coupled interface",
                                self.step_index + 1, self.t)

    # --------------------------------------------------------------- bookkeeping
    def sph_mass(self) -> np.ndarray:
        """SPH mass per fluid including the mass pending on segments."""
        P = self.sph.particles
        n = P.n
        own = P.kind[:n] == FLUID
        m = np.bincount(P.fluid[:n][own], weights=P.m[:n][own], minlength=self.F)
        return m + self.exchange.pending_mass()

    def mass(self) -> dict[str, float]:
        total = self.sph_mass() + self.outer.mass()
        return {name: float(total[k]) for k, name in enumerate(self.fluid_names)}

    def _alpha_in(self) -> np.ndarray | None:
        """Per segment, the outer domain's volume fractions next to its facet (the
        composition of what flows into the SPH), or None for an analytic outer flow."""
        if not hasattr(self.outer, "facet_alpha"):
            return None
        return self.outer.facet_alpha()[self.seg_facet]

    def net_inflow(self) -> dict[str, float]:
        """Mass per fluid that entered through the outer domain's open boundaries."""
        m = self.outer.net_inflow() if hasattr(self.outer, "net_inflow") else np.zeros(self.F)
        return {name: float(m[k]) for k, name in enumerate(self.fluid_names)}

    def on_checkpoint(self) -> None:
        if hasattr(self.outer, "on_checkpoint"):
            self.outer.on_checkpoint()

    def restore_last_good(self) -> None:
        self.sph.restore_last_good()
        if hasattr(self.outer, "restore_last_good"):
            self.outer.restore_last_good()

    def sample(self) -> Sample:
        """This rank's share: the particles on rank 0 (replicated), the VoF cells it owns."""
        parts = [self.sph.sample()]
        if self.rank != 0:
            parts = [Sample.concatenate(parts).take(np.zeros(0, dtype=np.int64))]
        if hasattr(self.outer, "sample"):
            parts.append(self.outer.sample())
        return Sample.concatenate(parts)

    def counts(self) -> dict[str, int]:
        c = self.sph.counts()
        if hasattr(self.outer, "counts"):
            c["n_cells"] = self.outer.counts()["n_cells"]
        return c

    def write_fields(self, directory: Path, index: int) -> None:
        if self.rank == 0:  # the particles are the same on every rank
            self.sph.write_fields(directory, index)
        if hasattr(self.outer, "write_fields"):
            self.outer.write_fields(directory, index)


def min_spacing(x: np.ndarray) -> float:
    """Smallest distance between two points (KD-tree)."""
    from scipy.spatial import cKDTree

    if len(x) < 2:
        return math.inf
    d, _ = cKDTree(x).query(x, k=2)
    return float(d[:, 1].min())

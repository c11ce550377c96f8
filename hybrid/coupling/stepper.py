"""Coupled stepping of the SPH region and the outer domain (seed III.C).

One step ``t_n -> t_n+1`` with one ``dt`` for both domains:

1. ghost particles take the outer domain's state at ``t_n`` (``u``; ``rho`` from ``p`` by
   their fluid's EOS; fluid where ``alpha >= 0.5``; mass ``rho dx^2``, so that a ghost's
   volume ``m / rho`` stays the lattice's ``dx^2`` when its fluid changes);
2. the SPH advances (ghosts static, part of every sum);
3. Shepard interpolation of ``p, u, alpha`` at the segments from the SPH state at
   ``t_n+1`` (fluid particles and ghosts) gives the segment states ``X_s^{n+1}``;
4. the mass exchange (III.A–B, :class:`~hybrid.coupling.exchange.InterfaceExchange`)
   changes masses, removes and creates boundary particles so that the SPH gains exactly
   the prescribed ``sum_s Delta m_s``; light particles away from the interface merge
   (:mod:`hybrid.coupling.particle_count`);
5. per facet, the mean of its segments' states is the outer domain's Dirichlet data and
   the sum of their ``Delta m`` the mass it gives up; the outer domain advances.

Multi-rate (``Time.substeps`` other than 1): one outer step ``Dt`` holds ``K`` SPH steps
``t_n + tau_k -> t_n + tau_k+1`` (steps 1–4 each), and step 5 once:

- the ghosts of sub-step ``k`` take the outer state linearly extrapolated in time from
  the last two outer states, ``q(t_n + tau) = q_n + tau (q_n - q_n-1) / Dt_n-1``
  (``q_n`` alone in the first outer step); the outer state at ``t_n+1`` is not known
  while the SPH runs ahead of it;
- the Dirichlet data are the time average of the sub-steps' segment states,
  ``sum_k (dt_k / Dt) X_s^k``, and each facet gives up the sum of its segments' sub-step
  ``Delta m``, so the mass per fluid is conserved exactly as in the single-rate step;
- the outer step is at most the outer domain's stable step and an acoustic Courant
  number ``c Dt / Dx_f = COUPLED_ACOUSTIC_COURANT`` on the narrowest coupled facet
  ``Dx_f`` at the fluids' largest speed of sound ``c``: the exchange is explicit, and a
  longer step lets a wave cross a facet's cell unseen by the other side (measured on
  the Kelvin–Helmholtz case: stable at 1.0, unstable at 1.5 with either ghost choice).
  ``Dx_f`` is the facet's length or, if smaller, the width of its cell across it
  (:func:`coupled_width`), two thirds of the height of a triangle;
- ``"auto"``: the planned ``Dt`` (:meth:`CoupledStepper.stable_dt`) is the longest whole
  number ``K`` of SPH steps ``dt_sph`` within that step (that step itself if it is
  shorter than one). A step of that planned length takes exactly ``K`` sub-steps, each
  the planned ``Dt / K`` or the SPH's stable step at its start if that is shorter, and
  ends when they are done: early, by what the stable step fell within it. The SPH's
  stable step moves by 1-3 % over ten steps once the Kelvin–Helmholtz layer has rolled
  up; filling a fixed ``Dt`` instead would cost an extra sub-step whenever it fell (7 %
  more SPH steps than single-rate at L/120 to t = 4, measured). Any other ``dt`` (a step
  shortened to land on an output time, or the scene's fixed ``dt``) is advanced exactly,
  each sub-step the rest split evenly into as many SPH steps as the stable step needs
  (``rest / ceil(rest / dt_sph)``); a fixed ``K``: ``Dt = min(that step, K dt_sph)`` and
  ``K`` equal sub-steps, exactly.
"""

from __future__ import annotations

import math
import time as _time
from pathlib import Path
from typing import Any, Iterator, NamedTuple

import numpy as np
from numba import njit, prange

from hybrid.coupling.cells import PointGrid, periodic_images
from hybrid.coupling.decomposition import band_layout
from hybrid.coupling.exchange import ExchangeResult, InterfaceExchange
from hybrid.coupling.ghosts import ghost_fluid_density, set_ghost_rows
from hybrid.coupling.mass_flux import segment_densities
from hybrid.coupling.outer import Outer, facet_data
from hybrid.coupling.particle_count import compact, merge_light, merge_light_distributed
from hybrid.coupling.region import as_inside, rows_outside_box
from hybrid.coupling.shepard import shepard_grid, shepard_particles
from hybrid.eos import density, pressure
from hybrid.errors import SolverFailure
from hybrid.scene import GHOST_TIMES
from hybrid.solver import Sample
from hybrid.sph.particles import FLUID, GHOST

#: the acoustic Courant number ``c Dt / Dx_facet`` the outer step of the multi-rate
#: scheme may not exceed (measured stability limit, docs/method/coupling.md)
COUPLED_ACOUSTIC_COURANT = 0.8

#: whether a whole band keeps its neighbour list through the exchange's removals, births
#: and merges (``SPHSolver.edit_rows``): 50 searches instead of 253 in 400 SPH steps of
#: the coupled Kelvin–Helmholtz band at L/120 from t = 3.33. It orders some rows'
#: neighbours otherwise than a search, so a serial run compared bit for bit with one in
#: slabs (which always searches) sets it off.
EDIT_NEIGHBOURS = True


def coupled_width(facet_len: np.ndarray, cell_width: np.ndarray | None) -> float:
    """The length the acoustic limit of the outer step is measured on: the smallest over
    the coupled facets of the facet length and the width of the outer cell across it
    (``Outer.facet_width``). A width within 1e-9 of its facet's length (a rectangle) is
    the length itself, so a Cartesian mesh's limit is its facet length, bit for bit."""
    if cell_width is None or len(facet_len) == 0:
        return float(facet_len.min())
    w = np.asarray(cell_width, float)
    narrower = w < (1.0 - 1e-9) * facet_len
    return float(np.where(narrower, w, facet_len).min())


#: the particles the segment states are interpolated from
_SHEPARD_KINDS = np.array([FLUID, GHOST], dtype=np.int32)


@njit(cache=True, parallel=True)
def transport_velocity(x, x_old, n, period, dt, out):
    """``out[i] = (x_i - x_old_i) / dt`` for ``i < n``, the displacement taken as its
    minimum image ``d - L rint(d / L)`` on axes of period ``L > 0``."""
    for i in prange(n):
        for a in range(2):
            d = x[i, a] - x_old[i, a]
            L = period[a]
            if L > 0.0:
                d -= L * np.rint(d / L)
            out[i, a] = d / dt
    return out


@njit(cache=True, parallel=True)
def refresh_fluid_rows(n, first, sel, rho, m, p, V, fluid, kind, eos):
    """After the exchange: ``V_i = m_i / rho_i`` for every particle ``i < n`` of kind
    ``sel``, and ``p_i = p(rho_i)`` for those at ``i >= first`` only (rows appended by
    the exchange; below ``first`` no density changed since the SPH's own final EOS
    pass, so their ``p`` is already that value). ``first = 0`` is the full pass
    (:func:`hybrid.sph.state.eos_pass_kind`)."""
    for i in prange(n):
        if kind[i] != sel:
            continue
        f = fluid[i]
        if i >= first:
            p[i] = pressure(rho[i], eos.rho0[f], eos.c[f], eos.gamma[f], eos.p_b)
        V[i] = m[i] / rho[i]



class Interface(NamedTuple):
    """The coupled interface as the stepping sees it.

    ``seg_x`` (S, 2) segment midpoints, ``seg_n_in`` (S, 2) unit normals *into* the SPH
    region, ``seg_t`` (S, 2) tangents, ``seg_area`` (S,) areas, ``seg_facet`` (S,) the
    facet of each segment (0..``n_facets``-1 in the outer domain's facet order);
    ``ghost_x`` (G, 2) the ghost positions; ``inside`` ``f(x) -> bool`` for the SPH
    region; ``box`` the SPH domain's ``(lo, hi)`` and ``period`` its periods (0: none).
    """

    seg_x: np.ndarray
    seg_n_in: np.ndarray
    seg_t: np.ndarray
    seg_area: np.ndarray
    seg_facet: np.ndarray
    n_facets: int
    ghost_x: np.ndarray
    inside: Any
    box: tuple
    period: tuple[float, float]


class CoupledStepper:
    """SPH region + outer domain, exchanging Dirichlet data and mass every step.

    Parameters
    ----------
    sph : the SPH solver of the region (its particles get the ghosts appended).
    outer : the outer domain (:class:`~hybrid.coupling.outer.Outer`).
    interface : the segments, ghosts, region and box (:class:`Interface`).
    fluid_names : the scene's fluids, in order.
    comm : the outer domain's communicator (None: serial).
    merge_close_pairs : the merge of close pairs at the interface
        (:class:`~hybrid.coupling.exchange.InterfaceExchange`); on by default.
    substeps : SPH steps per outer step, ``"auto"`` or a positive integer (module
        docstring); 1 is the single-rate step.
    ghost_time : multi-rate ghosts from the outer state extrapolated in time
        (``"extrapolate"``, default) or held at ``t_n`` (``"lag"``).
    """

    mode = "coupled"

    def __init__(self, sph: Any, outer: Outer, interface: Interface,
                 fluid_names: tuple[str, ...], comm: Any = None,
                 merge_close_pairs: bool = True, substeps: int | str = 1,
                 ghost_time: str = "extrapolate") -> None:
        (seg_x, seg_n_in, seg_t, seg_area, seg_facet, n_facets, ghost_x, inside, box,
         period) = interface
        self.sph = sph
        if ghost_time not in GHOST_TIMES:
            raise ValueError(f"ghost_time = {ghost_time!r}: one of {GHOST_TIMES}")
        self.ghost_time = ghost_time
        if substeps != "auto" and not (isinstance(substeps, (int, np.integer))
                                       and not isinstance(substeps, bool) and substeps >= 1):
            raise ValueError(f"substeps = {substeps!r}: 'auto' or a positive integer")
        #: SPH steps per outer step: "auto" or K (1: single-rate)
        self.substeps = substeps if substeps == "auto" else int(substeps)
        #: how the band is held (:mod:`hybrid.coupling.decomposition`): whole on this
        #: rank, or in slabs over several ranks (``sph.halo``), the interface work then
        #: replicated on a gathered boundary layer. ``comm`` is the outer domain's.
        self.layout = band_layout(sph, comm)
        #: the SPH's communicator when the band is in slabs, else None
        self.comm = self.layout.comm
        # a whole band's neighbour list follows the exchange's rows and its fastest rows
        # without a search (NeighbourList.edit, relist)
        sph.edit_rows = EDIT_NEIGHBOURS and sph.halo is None
        self.outer = outer
        self.fluid_names = fluid_names
        P = sph.particles
        self.F = len(fluid_names)
        self.seg_x = np.ascontiguousarray(seg_x, float)
        self.seg_facet = np.asarray(seg_facet, np.int64)
        self.n_facets = int(n_facets)
        self.per_facet = np.bincount(self.seg_facet, minlength=self.n_facets).astype(float)
        #: the longest outer step of the multi-rate scheme: an acoustic Courant number
        #: of COUPLED_ACOUSTIC_COURANT on the narrowest coupled facet at the fluids'
        #: fastest speed of sound (module docstring)
        self.acoustic_dt = (COUPLED_ACOUSTIC_COURANT * coupled_width(
            np.bincount(self.seg_facet, weights=np.asarray(seg_area, float),
                        minlength=self.n_facets), outer.facet_width())
            / float(np.max(sph.c_f)))
        self.exchange = InterfaceExchange(self.seg_x, -np.asarray(seg_n_in, float),
                                          np.asarray(seg_t, float), np.asarray(seg_area, float),
                                          sph.rho0_f, sph.dx, as_inside(inside),
                                          merge_close_pairs=merge_close_pairs)
        self.box = box
        self.period = period
        self._period = np.asarray(period, dtype=float)
        self.H = sph.kernel.H
        self._cell_area = sph.dx ** 2
        # the particles a segment's Shepard sum can see: within H of a segment or of
        # one of its periodic images
        self._shepard_grid = PointGrid(periodic_images(self.seg_x, period), self.H)
        self._shepard_bins = shepard_grid(box, self.H, period)
        # ghosts go first, so that removing and appending fluid particles never moves
        # them: their rows stay [0, G) (migration keeps the order of the rows it keeps,
        # and ghosts never leave their slab). Global ids: ghosts N..N+G-1, then the SPH
        # build's particles N+G+gid, then created particles (N the build's count)
        self.ghost_x = np.ascontiguousarray(ghost_x, dtype=float)
        G = len(ghost_x)
        self.ghost_idx = np.flatnonzero(self.layout.owns(self.ghost_x)).astype(np.int64)
        p_g, u_g, a_g = outer.ghost_states(self.ghost_x)
        fl_g = self._ghost_fluid(a_g)
        rho_g = self._rho(p_g, fl_g)
        gi = self.ghost_idx
        P.n = P.n_own
        P.n_halo = 0
        n = P.n
        base = int(P.next_gid)
        self.gid0 = base
        saved = [getattr(P, k)[:n].copy() for k in ("x", "u", "rho", "m", "fluid", "kind", "gid")]
        P.n = 0
        self.ghosts = P.append(self.ghost_x[gi], u_g[gi], rho_g[gi], rho_g[gi] * sph.dx**2,
                               fl_g[gi], GHOST, gid=base + gi)
        saved[-1] = saved[-1] + base + G
        P.append(*saved[:-1], gid=saved[-1])
        P.next_gid = 2 * base + G
        sph.invalidate_neighbours()
        sph.refresh()
        self.t = 0.0
        self.step_index = 0
        self.stats = {"created": 0, "removed": 0, "merged": 0, "merged_close": 0,
                      "exchanged": np.zeros(self.F)}
        #: SPH steps taken (one per outer step when single-rate)
        self.sph_steps = 0
        #: the outer state at the ghosts at the previous outer step and that step's
        #: length (0: none yet), for the multi-rate ghosts' extrapolation in time
        self.ghost_prev_p = np.zeros(G)
        self.ghost_prev_u = np.zeros((G, 2))
        self.ghost_prev_alpha = np.zeros((G, self.F))
        self.ghost_prev_dt = 0.0
        #: wall seconds per part of a step: the SPH, the coupling (ghosts, Shepard,
        #: exchange, merging, facet data) and the outer domain
        self.timers = {"sph": 0.0, "coupling": 0.0, "outer": 0.0}
        #: per segment, the outer composition of the inflow during the current step
        self._alpha_seg: np.ndarray | None = None
        #: the ``"auto"`` step :meth:`stable_dt` planned, ``(t, Dt, K)``, until it is taken
        self._plan: tuple[float, float, int] | None = None

    # ------------------------------------------------------------------ helpers
    def _ghost_fluid(self, alpha: np.ndarray) -> np.ndarray:
        return np.argmax(alpha, axis=1).astype(np.int32)

    def _rho(self, p: np.ndarray, fl: np.ndarray) -> np.ndarray:
        s = self.sph
        return np.asarray(density(p, s.rho0_f[fl], s.c_f[fl], s.gamma_f[fl], s.p_b), float)

    def segment_states(self, layer: Any = None
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Shepard ``p, u, alpha`` at the segments (fluid particles and ghosts) from the
        particle arrays, or from a boundary ``layer``
        (:class:`~hybrid.coupling.decomposition.Layer`, the same rows in the same
        order, hence the same sums)."""
        s = self.sph
        Q = s.particles if layer is None else layer
        n = Q.n
        # the solver's p and V are those of the state after the step: its final update
        # evaluates the EOS of every fluid particle, and the ghosts' at the step's start
        rows = self._shepard_grid.rows(Q.x, n, Q.kind, _SHEPARD_KINDS)
        out, wsum = shepard_particles(self.seg_x, rows, Q.x, Q.u, Q.p, Q.V, Q.fluid, self.F,
                                      self.H, self.box, self.period, self._shepard_bins)
        if np.any(wsum <= 0):
            bad = int(np.flatnonzero(wsum <= 0)[0])
            raise SolverFailure(f"coupled step {self.step_index + 1} t={self.t:.6g}: segment "
                                f"{bad} at {tuple(self.seg_x[bad])} has no SPH neighbour",
                                self.step_index + 1, self.t)
        p_s, u_s, a_s = out[:, 0], out[:, 1:3], out[:, 3:]
        rho_s = segment_densities(p_s, s.eos, np.empty((len(p_s), self.F)))
        return p_s, u_s, a_s, rho_s

    def _set_ghosts(self, p_g: np.ndarray, u_g: np.ndarray, a_g: np.ndarray) -> None:
        """Ghost ``u, fluid, rho`` (and mass ``rho dx^2``: the volume stays ``dx^2``
        when the fluid changes) from the outer state ``p_g, u_g, a_g`` at the ghosts (all
        ghosts on every rank; this rank's ghosts and, on several ranks, its halo copies
        of others')."""
        P = self.sph.particles
        s = self.sph
        G = len(p_g)
        fl_g, rho_g = ghost_fluid_density(p_g, a_g, s.eos, np.empty(G, np.int32),
                                          np.empty(G))
        g = self.ghosts
        set_ghost_rows(np.arange(g.start, g.stop), self.ghost_idx, u_g, fl_g, rho_g,
                       self._cell_area, P.u, P.fluid, P.rho, P.m)
        if P.n_halo:
            h = P.n_own + np.flatnonzero(P.kind[P.n_own:P.n] == GHOST)
            k = P.gid[h] - self.gid0
            P.u[h] = u_g[k]
            P.fluid[h] = fl_g[k]
            P.rho[h] = rho_g[k]
            P.m[h] = P.rho[h] * self._cell_area

    def _drop_halo(self) -> None:
        """Forget the halo copies (before rows are removed or appended; the next stage
        rebuilds the halo, on every rank since the decision is replicated)."""
        P = self.sph.particles
        P.n = P.n_own
        P.n_halo = 0

    def _raise_first(self, exc: SolverFailure | None) -> None:
        """Raise ``exc``, or in slabs the failure of the lowest rank that has one, on
        every rank (collective)."""
        self.layout.raise_first(exc)

    # --------------------------------------------------------------- stepping
    def stable_dt(self) -> float:
        """The step of :meth:`advance`: single-rate the smaller of both domains' stable
        steps; multi-rate the outer domain's, at most :attr:`acoustic_dt`, and with a
        fixed ``K`` at most ``K`` SPH steps; ``"auto"`` the longest whole number ``K`` of
        SPH steps within that, which :meth:`advance` may end early (module docstring)."""
        self._plan = None
        if self.substeps == 1:
            return min(self.sph.stable_dt(), self.outer.stable_dt())
        dt = min(self.outer.stable_dt(), self.acoustic_dt)
        h = self.sph.stable_dt()
        if self.substeps == "auto":
            K = math.floor(dt / h)
            if K >= 1:
                dt = K * h
            self._plan = (self.t, dt, max(K, 1))
            return dt
        return min(self.substeps * h, dt)

    def advance(self, dt: float) -> None:
        """One coupled step ``t_n -> t_n + dt`` in the order of the module docstring
        (single-rate, or ``dt`` the outer step of the multi-rate scheme). A ``"auto"``
        step of the length :meth:`stable_dt` just planned ends early if the SPH's stable
        step fell within it; :attr:`t` is the time reached."""
        self._raise_first(self._check_mass(0.0))
        t0 = _time.perf_counter()
        ghosts = self.outer.ghost_states(self.ghost_x)  # 1. the outer state at t_n
        # what flows into the SPH has the outer domain's composition at t_n, the same
        # over the step's SPH steps
        self._alpha_seg = self._alpha_in()
        self.timers["coupling"] += _time.perf_counter() - t0
        if self.substeps == 1:
            p_s, u_s, a_s = self._sph_step(dt, ghosts)  # 1.-4.
            dm = self.exchange.dm
        else:
            # a step of the planned length takes the plan's K sub-steps, however long
            plan = self._plan
            K = plan[2] if plan is not None and plan[:2] == (self.t, dt) else None
            p_s, u_s, a_s, dm, dt = self._sph_substeps(dt, ghosts, K)
        self._plan = None
        t3 = _time.perf_counter()
        self._hand_over(p_s, u_s, a_s, dm)  # 5. the outer domain's data, then its step
        t4 = _time.perf_counter()
        self.outer.advance(dt)
        self.timers["coupling"] += t4 - t3
        self.timers["outer"] += _time.perf_counter() - t4
        self.t += dt
        self.step_index += 1

    def _sph_step(self, dt: float, ghosts: tuple[np.ndarray, np.ndarray, np.ndarray]
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Steps 1–4 for one SPH step ``dt``: the ghosts from the outer state ``ghosts``,
        the SPH step, the segment states after it and the mass exchange. Returns the
        segment states ``p_s, u_s, alpha_s``; the exchange's ``Delta m`` per segment is
        ``self.exchange.dm``."""
        s = self.sph
        t0 = _time.perf_counter()
        self._set_ghosts(*ghosts)  # 1. ghosts
        t1 = _time.perf_counter()
        s.advance(dt)  # 2. the SPH step
        t2 = _time.perf_counter()
        rows, L = self._boundary_layer()
        # transport velocity over the step, minimum image across periodic sides
        ut = transport_velocity(L.x, L.x_old, L.n, self._period, dt, np.empty((L.n, 2)))
        p_s, u_s, a_s, rho_s = self.segment_states(L)  # 3. segment states after the step
        # 4. mass exchange (the same on every rank), applied to this rank's particles
        res = self.exchange.step(L.x_old, L.x, ut, L.rho, L.m, L.fluid.astype(np.int64),
                                 L.kind == FLUID, a_s, rho_s, u_s, dt, self._alpha_seg, L.u)
        gid_before = s.particles.gid[: s.particles.n].copy()
        changed, first_new = self._apply_exchange(res, rows, L)
        merged, failure = self._merge_light(dt)
        if changed or merged:  # the neighbour list follows the removed and new rows
            s.rows_changed(gid_before)
        # the light merges removed rows before the new ones (at most one each); the
        # rows they moved kept their density, hence their pressure
        self._refresh_rows(max(first_new - merged, 0))
        self.stats["merged"] += merged + res.n_merged
        self.stats["merged_close"] += res.n_merged
        self._end_of_step_checks(dt, merged, failure)
        self.stats["created"] += len(res.new_m)
        self.stats["removed"] += res.n_removed
        self.stats["exchanged"] += res.prescribed
        self.sph_steps += 1
        tm = self.timers
        tm["sph"] += t2 - t1
        tm["coupling"] += (t1 - t0) + (_time.perf_counter() - t2)
        return p_s, u_s, a_s

    def _substep_sizes(self, dt: float, K: int | None) -> Iterator[float]:
        """The SPH steps of the outer step ``dt`` (module docstring): ``K`` given (the
        planned ``"auto"`` step), ``K`` steps each ``dt / K`` or the SPH's current stable
        step if shorter; a fixed ``K``, ``K`` steps of ``dt / K``; otherwise each time
        the rest split evenly into as many SPH steps as the SPH's current stable step
        needs."""
        if K is not None:
            for _ in range(K):
                yield min(dt / K, self.sph.stable_dt())
            return
        if self.substeps != "auto":
            h = dt / self.substeps
            for _ in range(self.substeps):
                yield h
            return
        tau = 0.0
        while dt - tau > 1e-12 * dt:
            rest = dt - tau
            h = rest / math.ceil(rest / self.sph.stable_dt() * (1.0 - 1e-12))
            yield h
            tau += h

    def _sph_substeps(self, dt: float, ghosts: tuple[np.ndarray, np.ndarray, np.ndarray],
                      K: int | None = None
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
        """The SPH steps of one outer step ``dt`` (module docstring; ``K`` the planned
        step's sub-steps, which may end it early): ghosts extrapolated in time from the
        last two outer states, the segment states averaged in time and the exchanged
        ``Delta m`` summed. Returns ``p_s, u_s, alpha_s, Delta m`` and the step taken."""
        p_n, u_n, a_n = ghosts
        S, F = len(self.seg_x), self.F
        p_sum, u_sum, a_sum = np.zeros(S), np.zeros((S, 2)), np.zeros((S, F))
        dm_sum = np.zeros((S, F))
        rate = self._ghost_rates(p_n, u_n, a_n)
        tau = 0.0
        for h in self._substep_sizes(dt, K):
            if rate is None or tau == 0.0:
                g = ghosts
            else:
                t0 = _time.perf_counter()
                g = (p_n + tau * rate[0], u_n + tau * rate[1],
                     np.clip(a_n + tau * rate[2], 0.0, 1.0))
                self.timers["coupling"] += _time.perf_counter() - t0
            p_s, u_s, a_s = self._sph_step(h, g)
            w = h / dt
            p_sum += w * p_s
            u_sum += w * u_s
            a_sum += w * a_s
            dm_sum += self.exchange.dm
            tau += h
        if K is not None and tau < dt * (1.0 - 1e-12):  # ended early: the mean over it
            p_sum *= dt / tau
            u_sum *= dt / tau
            a_sum *= dt / tau
            dt = tau
        self.ghost_prev_p[:], self.ghost_prev_u[:], self.ghost_prev_alpha[:] = p_n, u_n, a_n
        self.ghost_prev_dt = float(dt)
        return p_sum, u_sum, a_sum, dm_sum, dt

    def _ghost_rates(self, p_n: np.ndarray, u_n: np.ndarray, a_n: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """``(q_n - q_n-1) / Dt_n-1`` of the outer state at the ghosts, or None before
        the second outer step."""
        if self.ghost_prev_dt <= 0.0 or self.ghost_time == "lag":
            return None
        d = self.ghost_prev_dt
        return ((p_n - self.ghost_prev_p) / d, (u_n - self.ghost_prev_u) / d,
                (a_n - self.ghost_prev_alpha) / d)

    # ------------------------------------------------------------ step phases
    def _boundary_layer(self) -> tuple[Any, Any]:
        """The rows the interface kernels read, with their positions at ``t_n`` (the
        integrator's saved state, which migrates with its particles): on a whole band
        the rows near the interface (or all rows), in global-id order, on several ranks
        the gathered layer (:mod:`hybrid.coupling.decomposition`). Returns
        ``(rows, layer)``."""
        P = self.sph.particles
        return self.layout.boundary_layer(P, P.n_own, self.sph.integrator.x0,
                                          self._shepard_grid, _SHEPARD_KINDS, self.exchange,
                                          self._period)

    def _apply_exchange(self, res: ExchangeResult, rows: Any, L: Any) -> tuple[bool, int]:
        """This rank's share of the exchange: masses, the moves of merged pairs, removals
        and births. Returns whether rows were removed or appended, and the first new
        row (whose pressure is not yet set)."""
        s = self.sph
        P = s.particles
        n = P.n_own
        P.m[rows] = res.m[L.mine]
        if res.n_merged:
            # particles that took in a close neighbour moved to the pair's centre of mass
            x_l, u_l = np.array(L.x), np.array(L.u)
            x_l[res.moved], u_l[res.moved] = res.moved_x, res.moved_u
            P.x[rows], P.u[rows] = x_l[L.mine], u_l[L.mine]
        n_new = len(res.new_m)
        changed = bool(res.n_removed or n_new)
        if P.n_halo and not changed:
            # halo copies of layer particles take their new masses (m is not among the
            # per-stage halo values)
            h = P.n_own + np.arange(P.n_halo)
            k = np.minimum(np.searchsorted(L.gid, P.gid[h]), max(L.n - 1, 0))
            hit = L.gid[k] == P.gid[h] if L.n else np.zeros(len(h), dtype=bool)
            P.m[h[hit]] = res.m[k[hit]]
        if changed:
            self._drop_halo()
        if res.n_removed:
            remove = np.zeros(n, dtype=bool)
            remove[rows] = res.remove[L.mine]
            compact(P, remove)
        first_new = P.n
        if n_new:
            gid = P.next_gid + np.arange(n_new, dtype=np.int64)
            own = self.layout.owns(res.new_x)
            P.append(res.new_x[own], res.new_u[own], res.new_rho[own], res.new_m[own],
                     res.new_fluid[own].astype(np.int32), FLUID, gid=gid[own])
            P.next_gid = int(gid[-1]) + 1
        return changed, first_new

    def _merge_light(self, dt: float) -> tuple[int, SolverFailure | None]:
        """The merge of light particles away from the interface
        (:func:`~hybrid.coupling.particle_count.merge_light`): the number of merges and,
        on several ranks without merges, the end-of-step failure found on the way
        (:meth:`_merge_distributed`)."""
        if self.layout.checks_in_merge:
            return self._merge_distributed(dt)
        s = self.sph
        return merge_light(s.particles, self.exchange.seg_tree, self.exchange.m0,
                           1.5 * s.dx), None

    def _refresh_rows(self, first: int) -> None:
        """The exchange changed masses (and merging positions): volumes ``m / rho`` of
        the fluid particles for the next step's first stage, and pressures of the rows
        from ``first`` (the new rows; a merge changes no density)."""
        s = self.sph
        P = s.particles
        refresh_fluid_rows(P.n, first, FLUID, P.rho, P.m, P.p, P.V, P.fluid, P.kind, s.eos)

    def _end_of_step_checks(self, dt: float, merged: int,
                            failure: SolverFailure | None) -> None:
        """Negative masses and particles stuck outside stop the run (on several ranks
        without merges the checks already travelled with the merge's gather)."""
        if merged or not self.layout.checks_in_merge:
            self._raise_first(self._check_outside() or self._check_mass(dt))
        elif failure is not None:
            raise failure

    def _hand_over(self, p_s: np.ndarray, u_s: np.ndarray, a_s: np.ndarray,
                   dm_s: np.ndarray) -> None:
        """Per facet the mean of its segments' states as the outer domain's Dirichlet
        data, and the sum of their ``Delta m`` (``dm_s``, per segment and fluid) as the
        mass it gives up."""
        nf, F = self.n_facets, self.F
        pf, uf, af, dm = facet_data(self.seg_facet, self.per_facet, p_s, u_s,
                                    np.ascontiguousarray(a_s), dm_s,
                                    np.empty(nf), np.empty((nf, 2)), np.empty((nf, F)),
                                    np.empty((nf, F)))
        self.outer.set_interface(pf, uf, af, dm)

    def _merge_distributed(self, dt: float) -> tuple[int, SolverFailure | None]:
        """:func:`merge_light` over ranks (:func:`merge_light_distributed`); returns the
        number of merges on all ranks and, when there were none, the failure of the
        end-of-step checks of the lowest rank with one (their messages travel with the
        merge's gather; after merges the caller checks again). Collective."""
        s = self.sph
        P = s.particles
        n0 = P.n_own
        bad = self._check_outside() or self._check_mass(dt)
        note = None if bad is None else (str(bad), bad.step, bad.t)
        remove, moved, merged, notes = merge_light_distributed(
            self.comm, P, self.exchange.seg_tree, self.exchange.m0, 1.5 * s.dx, note=note)
        if not merged:
            first = next((f for f in notes if f is not None), None)
            return 0, None if first is None else SolverFailure(first[0], first[1], first[2])
        self._drop_halo()
        for r, v in moved.items():
            P.x[r] = v[0:2]
            P.u[r] = v[2:4]
            P.m[r] = v[4]
        if len(remove):
            mask = np.zeros(n0, dtype=bool)
            mask[remove] = True
            compact(P, mask)
        return int(merged), None

    def _name(self, i: int) -> int:
        """How a failure names particle row ``i``: its row, or in slabs its global id."""
        return self.layout.name(self.sph.particles, i)

    def _check_mass(self, dt: float) -> SolverFailure | None:
        """A particle of negative mass (a bookkeeping error, never physics) stops the
        run: the failure to raise, or None."""
        P = self.sph.particles
        negative = np.flatnonzero(P.m[: P.n_own] < 0)
        if len(negative):
            i = int(negative[0])
            return SolverFailure(f"coupled step {self.step_index + 1} t={self.t + dt:.6g}: "
                                 f"particle {self._name(i)} at {tuple(P.x[i])} has negative "
                                 f"mass {P.m[i]!r}", self.step_index + 1, self.t + dt)
        return None

    def _check_outside(self) -> SolverFailure | None:
        """A fluid particle outside the SPH region and farther than ``H`` from every
        segment is stuck there (the exchange removes those within reach): the failure
        to raise, or None."""
        P = self.sph.particles
        n = P.n_own
        box = self.exchange.inside.box
        if box is not None:  # only rows outside the closed box can be outside the region
            rows = rows_outside_box(P.x, P.kind, n, FLUID, box[0], box[1])
        else:
            rows = np.flatnonzero(P.kind[:n] == FLUID)
        out = rows[~np.asarray(self.exchange.inside(P.x[rows]), dtype=bool)]
        if len(out) == 0:
            return None
        d, _ = self.exchange.seg_tree.query(P.x[out], k=1)
        far = out[d > self.H]
        if len(far):
            i = int(far[0])
            return SolverFailure(f"coupled step {self.step_index + 1} t={self.t:.6g}: particle "
                                f"{self._name(i)} (fluid {self.fluid_names[P.fluid[i]]!r}) at "
                                f"{tuple(np.round(P.x[i], 9))} is outside the SPH region, "
                                f"farther than H from the coupled interface",
                                self.step_index + 1, self.t)
        return None

    # --------------------------------------------------------------- bookkeeping
    def sph_mass(self) -> np.ndarray:
        """SPH mass per fluid including the mass pending on segments."""
        P = self.sph.particles
        n = P.n_own
        own = P.kind[:n] == FLUID
        m = self.layout.sum(np.bincount(P.fluid[:n][own], weights=P.m[:n][own],
                                        minlength=self.F))
        return m + self.exchange.pending_mass()

    def mass(self) -> dict[str, float]:
        total = self.sph_mass() + self.outer.mass()
        return {name: float(total[k]) for k, name in enumerate(self.fluid_names)}

    def _alpha_in(self) -> np.ndarray | None:
        """Per segment, the outer domain's volume fractions next to its facet (the
        composition of what flows into the SPH), or None (the SPH's own)."""
        a = self.outer.facet_alpha()
        return None if a is None else a[self.seg_facet]

    def net_inflow(self) -> dict[str, float]:
        """Mass per fluid that entered through the outer domain's open boundaries."""
        m = self.outer.net_inflow()
        return {name: float(m[k]) for k, name in enumerate(self.fluid_names)}

    def on_checkpoint(self) -> None:
        self.outer.on_checkpoint()

    def restore_last_good(self) -> None:
        self.sph.restore_last_good()
        self.outer.restore_last_good()

    def sample(self) -> Sample:
        """This rank's share: its particles (on rank 0 only when the SPH is replicated),
        the VoF cells it owns."""
        parts = [self.sph.sample()]
        if not self.layout.reports_particles:
            parts = [Sample.concatenate(parts).take(np.zeros(0, dtype=np.int64))]
        parts.append(self.outer.sample())
        return Sample.concatenate(parts)

    def counts(self) -> dict[str, int]:
        """The SPH's counts, the outer domain's cells and the SPH steps taken."""
        c = self.sph.counts()
        outer = self.outer.counts()
        c["n_cells"] = outer["n_cells"]
        if "vof_mass_clipped" in outer:
            c["vof_mass_clipped"] = outer["vof_mass_clipped"]
        c["sph_steps"] = int(self.sph_steps)
        return c

    def write_fields(self, directory: Path, index: int) -> None:
        # in slabs: gathered to rank 0 (collective); replicated: rank 0 writes its copy
        if self.layout.reports_particles:
            self.sph.write_fields(directory, index)
        self.outer.write_fields(directory, index)


def min_spacing(x: np.ndarray) -> float:
    """Smallest distance between two points (KD-tree)."""
    from scipy.spatial import cKDTree

    if len(x) < 2:
        return math.inf
    d, _ = cKDTree(x).query(x, k=2)
    return float(d[:, 1].min())

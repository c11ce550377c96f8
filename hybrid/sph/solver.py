"""``SPHSolver``: the seed's ALE weakly-compressible multiphase SPH behind the Solver
protocol of :mod:`hybrid.solver`.

The solver owns the particle arrays (:class:`hybrid.sph.particles.Particles`), the
Verlet/cell list, the specialised rate kernel and the two-stage integrator. Nothing in
:meth:`SPHSolver.advance` reads the scene: constants were unpacked by
:func:`hybrid.sph.build`.

On several MPI ranks (``halo`` given) the solver holds the particles of its slab
(:mod:`hybrid.sph.decomposition`) plus a halo (:mod:`hybrid.sph.halo`): at every
neighbour-list rebuild (a collective decision: some particle on some rank moved more
than half the skin) particles migrate (:mod:`hybrid.sph.migration`), the halo is
rebuilt and the list is built in global-id order; in between, the halo values are
refreshed before every neighbour sum. Kernels loop over the owned particles only; the
step limits, the stability check, ``mass``, ``counts`` are reduced over ranks and
``write_fields`` gathers to rank 0 (:mod:`hybrid.sph.gather`).
"""

from __future__ import annotations

import math
import time as _time
from pathlib import Path
from typing import Any, Callable

import numpy as np
from numba import parallel_chunksize

from hybrid.eos import EosTable
from hybrid.errors import SolverFailure
from hybrid.solver import Sample
from hybrid.sph.gather import gather_rows
from hybrid.sph.halo import FULL, Halo
from hybrid.sph.integrator import Heun
from hybrid.sph.kernels import Kernel
from hybrid.sph.migration import migrate
from hybrid.sph.neighbours import NeighbourList, max_displacement
from hybrid.sph.particles import DEACTIVATED, FLUID, GHOST, KIND_NAMES, Particles
from hybrid.sph.rates import TermSet
from hybrid.sph.shifting import SHIFT_CAP
from hybrid.sph.state import Rates, check, eos_pass, eos_pass_kind, max_speed_terms
from hybrid.sph.walls import WallSides, wall_states

_QUANTITY = {1: "position", 2: "velocity", 3: "density", 4: "density ratio rho/rho0"}

#: rows per chunk of the threads' dynamic schedule of the rate loop: rows that are not
#: fluid (the coupled run's ghosts, the first rows) cost nothing, so equal static halves
#: leave one thread idle part of the loop; the loop writes only its own row, so the
#: result does not depend on the schedule
RATES_CHUNK = 256


class SPHSolver:
    """Weakly-compressible ALE SPH (seed section II.A).

    Parameters are the unpacked scene; use :func:`hybrid.sph.build` to make one.

    Attributes
    ----------
    particles : the structure-of-arrays particle set (spare capacity; see
        :meth:`Particles.reserve`, :meth:`Particles.append`).
    terms : the :class:`TermSet` the rate kernel was specialised for.
    last_step : ``{"step", "t", "dt", "dt_acoustic", "dt_viscous", "dt_force", "limit"}``
        of the latest step (the per-step time-step report).
    timers : accumulated wall seconds per part of a stage (``comm``: halo exchanges,
        migration and the step's reductions on several ranks).
    halo : the :class:`~hybrid.sph.halo.Halo` on several ranks, else None.
    """

    mode = "sph"

    def __init__(self, *, particles: Particles, fluid_names: tuple[str, ...],
                 rho0_f: np.ndarray, c_f: np.ndarray, gamma_f: np.ndarray, mu_f: np.ndarray,
                 p_b: float, kernel: Kernel, terms: TermSet, rates: Callable,
                 neighbours: NeighbourList, lo: np.ndarray, period: np.ndarray, dx: float,
                 gravity: tuple[float, float], delta: float, epsilon: float,
                 epsilon_rif: float, density_band: tuple[float, float], cfl: float,
                 viscous: float, force: float, has_walls: bool, comm: Any = None,
                 halo: Halo | None = None, shifting_step: str = "acoustic",
                 wall_sides: WallSides, surface_tension: float = 0.0,
                 surface_normal: str = "mean") -> None:
        self.particles = particles
        self.fluid_names = fluid_names
        self.rho0_f, self.c_f, self.gamma_f, self.mu_f = rho0_f, c_f, gamma_f, mu_f
        self.p_b = float(p_b)
        #: the fluids' Tait constants for the kernels (the same arrays as ``rho0_f``, ...)
        self.eos = EosTable(rho0_f, c_f, gamma_f, self.p_b)
        self.kernel = kernel
        self.terms = terms
        self.rates = rates
        self.nl = neighbours
        self.lo = lo
        self.period = period
        self.dx = float(dx)
        self.gx, self.gy = float(gravity[0]), float(gravity[1])
        self.diff_f = delta * kernel.h_sigma * c_f
        self.epsilon = float(epsilon)
        self.eps_rif = float(epsilon_rif)
        #: the ``delta t`` of eq. (3): the acoustic step of the fluids at rest, fixed
        #: (None: the step being taken; see ``Physics.shifting_step``)
        self.shift_dt = (float(cfl) * float(dx) / float(np.max(c_f))
                         if shifting_step == "acoustic" else None)
        self.band = (float(density_band[0]), float(density_band[1]))
        self.cfl, self.c_visc, self.c_force = cfl, viscous, force
        self.has_walls = has_walls
        #: the domain's sides, slip or no-slip, as the wall kernel reads them
        self.wall_sides = wall_sides
        self.comm = comm
        self.halo = halo
        self.migrated = 0
        # several ranks: the integrator's moved2/vmax/amax are already reduced over ranks
        # (one fused reduction at the end of a step or in refresh), so the next stage-1
        # rebuild decision and the step limits need no reduction of their own
        self._reduced = False
        self.t = 0.0
        self.step_index = 0
        self.H2 = kernel.H**2
        self.inv_H = 1.0 / kernel.H
        nu = [m / r for m, r in zip(mu_f, rho0_f) if m > 0]
        self.nu_max = max(nu) if (nu and terms.viscous) else 0.0
        self.last_step: dict[str, Any] = {}
        #: the step limits of the step being taken (from stable_dt), None for a given dt
        self._limits: dict[str, float] | None = None
        self.timers = {"neighbours": 0.0, "eos": 0.0, "walls": 0.0, "rates": 0.0,
                       "update": 0.0, "check": 0.0, "comm": 0.0}
        #: ``comm`` split: halo updates (``halo``), reductions (``reduce``; the
        #: stage-2 one completes with the halo update and counts there), migration and
        #: halo builds (``rebuild``)
        self.comm_split = {"halo": 0.0, "reduce": 0.0, "rebuild": 0.0}
        self._half_skin2 = (0.5 * neighbours.skin) ** 2
        #: keep the neighbour list through rows removed, appended and moved
        #: (:meth:`rows_changed`) and list the few rows that passed half the skin afresh
        #: instead of rebuilding it (:meth:`NeighbourList.relist`); set by a coupled
        #: run's whole band, whose exchange changes rows every few steps. Off, a serial
        #: run's rows equal a distributed run's entry by entry.
        self.edit_rows = False
        #: the Adami et al. (2010) CSF term (:mod:`hybrid.sph.surface_tension`), built
        #: only for ``surface_tension > 0`` (None: nothing of it runs)
        self.sigma = float(surface_tension)
        self.surface_tension = None
        if self.sigma > 0:
            from hybrid.scene import capillary_dt
            from hybrid.sph.surface_tension import CAPILLARY_SAFETY, SurfaceTension

            self.surface_tension = SurfaceTension(self.sigma, kernel, dx, particles.capacity,
                                                  normal=surface_normal)
            self.dt_capillary = CAPILLARY_SAFETY * capillary_dt(
                0.5 * float(rho0_f[0] + rho0_f[1]), float(dx), self.sigma)
            self.timers["surface_tension"] = 0.0
        self.integrator = Heun(particles, self._evaluate, neighbours, lo, period, self.eos,
                               self.band)
        self._amax = math.hypot(self.gx, self.gy)
        self.refresh()

    # ------------------------------------------------------------------ stages
    def shift_coef(self, dt: float) -> float:
        """``epsilon h_sigma^2 / delta t`` of eq. (3) for a step of size ``dt``."""
        step = self.shift_dt if self.shift_dt is not None else dt
        return self.epsilon * self.kernel.h_sigma**2 / step

    def invalidate_neighbours(self) -> None:
        """Force a neighbour rebuild (after changing ``x``, ``kind`` or ``n`` outside)."""
        self.nl.valid = False
        self._reduced = False
        if self.integrator.capacity != self.particles.capacity:
            self.integrator.resize()

    def rows_changed(self, gid_before: np.ndarray) -> None:
        """Rows were removed (the order of the rest kept), appended and moved since the
        last step, ``gid_before`` the global ids the rows had then: with
        :attr:`edit_rows` the neighbour list edited to match
        (:meth:`NeighbourList.edit`), else, or when it cannot be (grown arrays, a full
        row), rebuilt at the next evaluation; as :meth:`invalidate_neighbours` for the
        rest."""
        P = self.particles
        moved2 = None
        if self.edit_rows and self.halo is None:
            moved2 = self.nl.edit(P.x, P.kind, P.n, gid_before, P.gid[: P.n])
        self.invalidate_neighbours()
        if moved2 is not None:  # the edited list stands
            self.nl.valid = True
            self.integrator.moved2 = moved2

    def refresh(self) -> None:
        """Neighbours, EOS and walls for the current state (no time advance).

        Call after changing particle arrays from outside (ghost states, masses, kinds,
        positions, count): it also invalidates the step-limit reductions. The neighbour
        list is rebuilt only when it is invalid (:meth:`invalidate_neighbours`, a new
        particle count) or a particle moved more than half the skin. Collective on
        several ranks.
        """
        if self.halo is not None:
            self._refresh_distributed()
            return
        P = self.particles
        t0 = _time.perf_counter()
        nl = self.nl
        if not nl.valid or nl.n != P.n:
            nl.build(P.x, P.kind, P.n)
            moved = 0.0
        else:
            moved = max_displacement(P.x, nl.xref, P.n, nl.box)
            if moved > 0.5 * nl.skin:
                nl.build(P.x, P.kind, P.n)
                moved = 0.0
        self.integrator.moved2 = moved * moved
        self.integrator.vmax = 0.0
        t1 = _time.perf_counter()
        eos_pass(P.n, P.rho, P.m, P.p, P.V, P.fluid, P.kind, self.eos)
        t2 = _time.perf_counter()
        if self.has_walls:
            nl = self.nl
            wall_states(P.n, P.arrays(), nl.pairs(), self.H2, self.inv_H,
                        self.kernel.w_scale, self.kernel.w, self.gx, self.gy, self.eos,
                        self.dx**2, self.wall_sides)
        t3 = _time.perf_counter()
        tm = self.timers
        tm["neighbours"] += t1 - t0
        tm["eos"] += t2 - t1
        tm["walls"] += t3 - t2

    def _evaluate(self, dt: float, drho: np.ndarray, du: np.ndarray, ds: np.ndarray,
                  moved2: float) -> None:
        """Stage rates: neighbours (rebuilt if moved ``> skin/2``), walls, fused loop.

        EOS and volumes of the fluid particles were refreshed by the previous update.
        """
        if self.halo is not None:
            self._evaluate_distributed(dt, drho, du, ds, moved2)
            return
        P = self.particles
        nl = self.nl
        t0 = _time.perf_counter()
        if not nl.valid or nl.n != P.n or moved2 > self._half_skin2:
            if not (self.edit_rows and nl.relist(P.x, P.kind, P.n) is not None):
                nl.build(P.x, P.kind, P.n)
        t1 = _time.perf_counter()
        if self.has_walls:
            wall_states(P.n, P.arrays(), nl.pairs(), self.H2, self.inv_H,
                        self.kernel.w_scale, self.kernel.w, self.gx, self.gy, self.eos,
                        self.dx**2, self.wall_sides)
        t2 = _time.perf_counter()
        with parallel_chunksize(RATES_CHUNK):
            self.rates(P.n, P.arrays(), nl.pairs(), self.H2, self.inv_H, self.kernel.f_scale,
                       self.mu_f, self.diff_f, self.shift_coef(dt), self.eps_rif,
                       SHIFT_CAP * self.dx / dt, self.gx, self.gy, Rates(drho, du, ds))
        t3 = _time.perf_counter()
        tm = self.timers
        tm["neighbours"] += t1 - t0
        tm["walls"] += t2 - t1
        tm["rates"] += t3 - t2
        st = self.surface_tension
        if st is not None:
            with parallel_chunksize(RATES_CHUNK):
                st.colour(P, nl, P.n)
                st.add_force(P, nl, P.n, du)
            tm["surface_tension"] += _time.perf_counter() - t3

    # ------------------------------------------------------------- distributed
    def _reserve_rows(self, rows: int) -> list[np.ndarray]:
        """Capacity for ``rows`` particles (particles and stage buffers keep their rows);
        returns the arrays a migrating particle takes along."""
        P = self.particles
        if rows > P.capacity:
            P.reserve(int(1.25 * rows) + 64)
        self.integrator.resize()
        it = self.integrator
        return [getattr(P, k) for k in FULL] + [getattr(it, k) for k in it.BUFFERS]

    def _rebuild_distributed(self) -> None:
        """Migration, halo and neighbour list from the current positions (collective)."""
        P = self.particles
        halo = self.halo
        t0 = _time.perf_counter()
        P.n = P.n_own
        P.n_halo = 0
        n_own, sent, _ = migrate(self.comm, halo.slabs, halo.nbrs, P.n, P.x,
                                 self._reserve_rows)
        P.n = n_own
        self.migrated += sent
        n_halo = halo.plan(P)
        self._reserve_rows(n_own + n_halo)
        halo.build(P)
        t1 = _time.perf_counter()
        visit = np.argsort(P.gid[: P.n], kind="stable")
        self.nl.build(P.x, P.kind, P.n, rows=n_own, visit=visit)
        tm = self.timers
        tm["comm"] += t1 - t0
        self.comm_split["rebuild"] += t1 - t0
        tm["neighbours"] += _time.perf_counter() - t1

    def _halo_update(self) -> None:
        t0 = _time.perf_counter()
        self.halo.update(self.particles)
        dt = _time.perf_counter() - t0
        self.timers["comm"] += dt
        self.comm_split["halo"] += dt

    def _global_max(self, v: float) -> float:
        from mpi4py import MPI

        t0 = _time.perf_counter()
        v = self.comm.allreduce(v, op=MPI.MAX)
        dt = _time.perf_counter() - t0
        self.timers["comm"] += dt
        self.comm_split["reduce"] += dt
        return v

    def _halo_update_and_max(self, v: float, fresh: bool) -> float:
        """The halo update and the global maximum of ``v`` in one wait: the update's
        messages and a non-blocking ``Iallreduce`` are posted together and completed
        together (one synchronisation instead of two in a row). ``fresh``: this rank's
        list and halo are current; if not, its stale buffers are sent unpacked and
        nothing is written (the caller's ``v = inf`` forces a rebuild everywhere, and
        every rank posts the same messages, so none waits for a missing one). The
        received rows are written only when no rank needs a rebuild.

        Returns the global maximum (collective).
        """
        from mpi4py import MPI

        P = self.particles
        halo = self.halo
        t0 = _time.perf_counter()
        if fresh:
            reqs = halo.start_update(P)
        else:
            reqs = halo.post_stale()
        mine = np.array([v])
        glob = np.empty(1)
        red = self.comm.Iallreduce(mine, glob, op=MPI.MAX)
        MPI.Request.Waitall(reqs + [red])
        g = float(glob[0])
        halo.finish_update(P, done=True, write=fresh and g <= self._half_skin2)
        dt = _time.perf_counter() - t0
        self.timers["comm"] += dt
        self.comm_split["halo"] += dt
        return g

    def _walls_distributed(self) -> None:
        """Adami states of the owned wall particles, then to the halo copies."""
        if not self.has_walls:
            return
        P = self.particles
        nl = self.nl
        t0 = _time.perf_counter()
        wall_states(P.n_own, P.arrays(), nl.pairs(), self.H2, self.inv_H, self.kernel.w_scale,
                    self.kernel.w, self.gx, self.gy, self.eos, self.dx**2, self.wall_sides)
        self.timers["walls"] += _time.perf_counter() - t0
        self._halo_update()

    def _refresh_distributed(self) -> None:
        """:meth:`refresh` on several ranks: EOS of the owned particles, then the halo
        (rebuilt with migration when needed, else refreshed), then walls."""
        P = self.particles
        nl = self.nl
        t0 = _time.perf_counter()
        eos_pass(P.n_own, P.rho, P.m, P.p, P.V, P.fluid, P.kind, self.eos)
        self.timers["eos"] += _time.perf_counter() - t0
        if nl.valid and nl.n == P.n and nl.rows == P.n_own:
            moved = float(max_displacement(P.x, nl.xref, P.n_own, nl.box))
        else:
            moved = math.inf
        moved = self._global_max(moved)
        if moved > 0.5 * nl.skin:
            self._rebuild_distributed()
            moved = 0.0
        else:
            self._halo_update()
        self.integrator.moved2 = moved * moved
        self.integrator.vmax = 0.0
        self._reduced = True
        self._walls_distributed()

    def _evaluate_distributed(self, dt: float, drho: np.ndarray, du: np.ndarray,
                              ds: np.ndarray, moved2: float) -> None:
        """:meth:`_evaluate` on several ranks (collective)."""
        P = self.particles
        nl = self.nl
        it = self.integrator
        ok = nl.valid and nl.n == P.n and nl.rows == P.n_own
        if self._reduced:  # stage 1: moved2 is the global value
            self._reduced = False
            moved2 = moved2 if ok else math.inf
            updated = False
        else:  # stage 2: the rebuild decision's reduction completes with the halo update
            moved2 = self._halo_update_and_max(moved2 if ok else math.inf, ok)
            updated = True
        if moved2 > self._half_skin2:
            names = [next(k for k in it.BUFFERS if getattr(it, k) is a) for a in (drho, du, ds)]
            self._rebuild_distributed()
            drho, du, ds = (getattr(it, k) for k in names)  # buffers may have grown
        elif not updated:
            self._halo_update()
        self._walls_distributed()
        t0 = _time.perf_counter()
        with parallel_chunksize(RATES_CHUNK):
            self.rates(P.n_own, P.arrays(), nl.pairs(), self.H2, self.inv_H,
                       self.kernel.f_scale, self.mu_f, self.diff_f, self.shift_coef(dt),
                       self.eps_rif, SHIFT_CAP * self.dx / dt, self.gx, self.gy,
                       Rates(drho, du, ds))
        t1 = _time.perf_counter()
        self.timers["rates"] += t1 - t0
        st = self.surface_tension
        if st is not None:
            # pass 2 reads the normals of the halo rows: sent between the passes
            with parallel_chunksize(RATES_CHUNK):
                st.colour(P, nl, P.n_own)
            t2 = _time.perf_counter()
            self.halo.swap_arrays(P, [st.n_hat, st.ok])
            t3 = _time.perf_counter()
            with parallel_chunksize(RATES_CHUNK):
                st.add_force(P, nl, P.n_own, du)
            tm = self.timers
            tm["surface_tension"] += (t2 - t1) + (_time.perf_counter() - t3)
            tm["comm"] += t3 - t2
            self.comm_split["halo"] += t3 - t2

    # --------------------------------------------------------------- protocol
    def dt_limits(self) -> dict[str, float]:
        """The three step limits of :mod:`hybrid.sph.integrator` for the current state,
        and with surface tension the capillary one, ``dt_capillary = CAPILLARY_SAFETY
        capillary_dt(rho_mean, dx, sigma)`` (:mod:`hybrid.sph.surface_tension`; fixed,
        ``rho_mean`` the mean of the two reference densities)."""
        P = self.particles
        it = self.integrator
        self._limits_reduced = False
        if self.step_index == 0 or it.vmax == 0.0:
            vmax, amax = max_speed_terms(P.n_own, P.kind, P.fluid, P.u, it.ds, it.du, P.rho,
                                         self.eos)
            amax = max(amax, self._amax)
        else:
            vmax, amax = it.vmax, it.amax
            self._limits_reduced = self.halo is not None
        out = {"dt_acoustic": self.cfl * self.dx / vmax if vmax > 0 else math.inf,
               "dt_viscous": (self.c_visc * self.dx**2 / self.nu_max
                              if self.nu_max > 0 else math.inf),
               "dt_force": (self.c_force * math.sqrt(self.dx / amax)
                            if amax > 0 else math.inf)}
        if self.surface_tension is not None:
            out["dt_capillary"] = self.dt_capillary
        return out

    def stable_dt(self) -> float:
        """``min(acoustic CFL, viscous, force[, capillary])`` limit (see
        :mod:`hybrid.sph.integrator`)."""
        lim = self.dt_limits()
        dt = min(lim.values())
        if self.comm is not None and not self._limits_reduced:
            from mpi4py import MPI

            dt = self.comm.allreduce(dt, op=MPI.MIN)
        self._limits = lim
        return float(dt)

    def advance(self, dt: float) -> None:
        """One two-stage step of size ``dt``; raises :class:`SolverFailure` on a bad state."""
        if not (dt > 0 and math.isfinite(dt)):
            raise SolverFailure(f"SPH step {self.step_index + 1} t={self.t:.6g}: time step "
                                f"dt = {dt!r} is not a finite positive number",
                                self.step_index + 1, self.t)
        t0 = _time.perf_counter()
        tm = self.timers
        P = self.particles
        # ghost densities may have been set from outside since the last refresh
        eos_pass_kind(P.n, GHOST, P.rho, P.m, P.p, P.V, P.fluid, P.kind, self.eos)
        parts = ("neighbours", "walls", "rates", "comm", "eos")
        if self.surface_tension is not None:
            parts += ("surface_tension",)
        before = sum(tm[k] for k in parts)
        self.integrator.step(dt)
        t1 = _time.perf_counter()
        tm["update"] += (t1 - t0) - (sum(tm[k] for k in parts) - before)
        bad = self.integrator.bad
        if self.halo is not None:
            bad = self._reduce_step()
            t2 = _time.perf_counter()
            tm["comm"] += t2 - t1
            self.comm_split["reduce"] += t2 - t1
        if bad:
            P = self.particles
            t2 = _time.perf_counter()
            i, code = check(P.n_own, P.kind, P.fluid, P.x, P.u, P.rho, self.rho0_f,
                            self.band[0], self.band[1])
            tm["check"] += _time.perf_counter() - t2
            if self.halo is not None:
                self._fail_distributed(int(i), int(code), dt)
            elif i >= 0:
                self._fail(int(i), int(code), dt)
        self.t += dt
        self.step_index += 1
        lim = self._limits or {}
        self.last_step = {"step": self.step_index, "t": self.t, "dt": dt, **lim,
                          "limit": min(lim, key=lim.get) if lim else "fixed"}
        self._limits = None

    def _reduce_step(self) -> int:
        """One reduction (max over ranks) of the final update's displacement, bad flag,
        signal speed and acceleration; returns the global bad flag."""
        from mpi4py import MPI

        it = self.integrator
        v = np.array([it.moved2, float(it.bad), it.vmax, it.amax])
        g = np.empty_like(v)
        self.comm.Allreduce(v, g, op=MPI.MAX)
        it.moved2, it.vmax, it.amax = float(g[0]), float(g[2]), float(g[3])
        it.bad = int(g[1])
        self._reduced = True
        return it.bad

    def _fail_distributed(self, i: int, code: int, dt: float) -> None:
        """Raise the failure of the lowest rank holding a bad particle on every rank."""
        from mpi4py import MPI

        first = self.comm.allreduce(self.comm.rank if i >= 0 else self.comm.size,
                                    op=MPI.MIN)
        if first == self.comm.size:
            return
        info = None
        if self.comm.rank == first:
            try:
                self._fail(i, code, dt)
            except SolverFailure as exc:
                info = (str(exc), exc.step, exc.t, exc.particle, exc.fluid,  # type: ignore
                        exc.quantity, exc.value)  # type: ignore[attr-defined]
        info = self.comm.bcast(info, root=first)
        exc = SolverFailure(info[0], info[1], info[2])
        for k, v in zip(("particle", "fluid", "quantity", "value"), info[3:]):
            setattr(exc, k, v)
        raise exc

    def _fail(self, i: int, code: int, dt: float) -> None:
        """Raise the failure of local particle ``i`` (named by its row serially, by its
        global id on several ranks)."""
        P = self.particles
        f = self.fluid_names[int(P.fluid[i])]
        if code == 1:
            val = tuple(P.x[i])
        elif code == 2:
            val = tuple(P.u[i])
        elif code == 3:
            val = float(P.rho[i])
        else:
            val = float(P.rho[i] / self.rho0_f[P.fluid[i]])
        extra = (f" outside physics.density_band {self.band}" if code == 4
                 else " is not finite")
        step = self.step_index + 1
        t = self.t + dt
        gid = int(P.gid[i]) if self.halo is not None else i
        msg = (f"SPH step {step} t={t:.6g}: particle {gid} (fluid {f!r}) "
               f"{_QUANTITY[code]} = {val}{extra}")
        exc = SolverFailure(msg, step, t)
        exc.particle = gid  # type: ignore[attr-defined]
        exc.fluid = f  # type: ignore[attr-defined]
        exc.quantity = _QUANTITY[code]  # type: ignore[attr-defined]
        exc.value = val  # type: ignore[attr-defined]
        raise exc

    def restore_last_good(self) -> None:
        """Put back the state at the start of the failed step (the last good one)."""
        self.integrator.restore()
        self.invalidate_neighbours()
        self.refresh()

    def _active(self) -> np.ndarray:
        P = self.particles
        return np.flatnonzero(P.kind[: P.n_own] == FLUID)

    def sample(self) -> Sample:
        """Active fluid particles: ``x, u, volume = m/rho, alpha`` one-hot, ``rho, p``."""
        from hybrid.eos import pressure

        P = self.particles
        idx = self._active()
        fl = P.fluid[idx]
        rho = P.rho[idx].copy()
        alpha = np.zeros((len(idx), len(self.fluid_names)))
        alpha[np.arange(len(idx)), fl] = 1.0
        p = pressure(rho, self.rho0_f[fl], self.c_f[fl], self.gamma_f[fl], self.p_b)
        return Sample(x=P.x[idx].copy(), u=P.u[idx].copy(), volume=P.m[idx] / rho,
                      alpha=alpha, rho=rho, p=np.asarray(p, dtype=float))

    def mass(self) -> dict[str, float]:
        """``sum m`` per fluid over fluid and deactivated particles (reduced over ranks)."""
        P = self.particles
        n = P.n_own
        own = (P.kind[:n] == FLUID) | (P.kind[:n] == DEACTIVATED)
        out = {}
        for k, name in enumerate(self.fluid_names):
            sel = own & (P.fluid[:n] == k)
            v = float(np.sum(P.m[:n][sel]))
            if self.comm is not None:
                v = self.comm.allreduce(v)
            out[name] = v
        return out

    def net_inflow(self) -> dict[str, float]:
        """Zeros: an SPH-only domain is closed or periodic (open sides are the coupled
        stepper's, with a prescribed outer state)."""
        return {name: 0.0 for name in self.fluid_names}

    def on_checkpoint(self) -> None:
        """Nothing to drop: the SPH state is its arrays, all of them written."""

    def counts(self) -> dict[str, int]:
        n = int(np.count_nonzero(self.particles.kind[: self.particles.n_own] == FLUID))
        if self.comm is not None:
            n = self.comm.allreduce(n)
        return {"n_particles": n, "n_cells": 0}

    def write_fields(self, directory: Path, index: int) -> None:
        """All live particles as ``directory/particles_{index:05d}.vtu`` (meshio): ``u,
        rho, p, m, fluid, kind`` and their global ``id``; on several ranks the owned particles are gathered to rank 0
        and written there in id order, one file as serially (collective)."""
        from hybrid.io.vtu import write_particles

        P = self.particles
        self.refresh()
        n = P.n_own
        if self.halo is None:
            x, u, rho, p, m, fluid, kind, gid = (P.x[:n], P.u[:n], P.rho[:n], P.p[:n],
                                                 P.m[:n], P.fluid[:n], P.kind[:n], P.gid[:n])
        else:
            rows = np.column_stack([P.x[:n], P.u[:n], P.rho[:n], P.p[:n], P.fluid[:n],
                                    P.kind[:n], P.gid[:n], P.m[:n]])
            rows = gather_rows(self.comm, rows, root=0)
            if rows is None:
                return
            rows = rows[np.argsort(rows[:, 8], kind="stable")]
            x, u, rho, p, m = rows[:, 0:2], rows[:, 2:4], rows[:, 4], rows[:, 5], rows[:, 9]
            fluid, kind, gid = (np.rint(rows[:, k]).astype(np.int64) for k in (6, 7, 8))
        write_particles(Path(directory) / f"particles_{index:05d}.vtu", x,
                        {"u": u, "rho": rho, "p": p, "m": m, "fluid": fluid.astype(np.int32),
                         "kind": kind.astype(np.int32), "id": gid.astype(np.int64)})

    def describe(self) -> dict[str, Any]:
        """Terms built, kernel constants, particle counts by kind."""
        P = self.particles
        kinds = {KIND_NAMES[k]: int(np.count_nonzero(P.kind[: P.n_own] == k))
                 for k in KIND_NAMES}
        extra = (["surface_tension"] if self.surface_tension is not None else []) + (
            ["walls"] if self.has_walls else [])
        return {"terms": list(self.terms.names()) + extra,
                "kernel": self.kernel.name, "H": self.kernel.H,
                "h_sigma": self.kernel.h_sigma, "kinds": kinds}

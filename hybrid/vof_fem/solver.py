"""The VoF solver: geometric VoF on DG-0 fields of a dolfinx mesh (Solver protocol).

Two modes, chosen at set-up from the scene:

- *prescribed*: the scene declares a ``prescribed_flow`` (single vortex, Zalesak;
  :mod:`hybrid.vof_fem.prescribed`); only ``alpha`` is advected by the exact face
  fluxes, no pressure system is built;
- *coupled* pressure–velocity (compressibleInterIsoFoam without energy equation):
  :mod:`hybrid.vof_fem.flow` builds the momentum predictor, the implicit PETSc pressure
  equation and the corrections.
"""

from __future__ import annotations

import functools

import time
from pathlib import Path
from typing import Any

import numpy as np

from hybrid.errors import ConfigError, SolverFailure
from hybrid.solver import Sample
from hybrid.vof_fem import advection as adv
from hybrid.vof_fem.boundary import boundary_kinds
from hybrid.vof_fem.faces import FVMesh, build_fv_mesh
from hybrid.vof_fem.flow_kernels import alpha_ok
from hybrid.vof_fem.initial import cell_fractions
from hybrid.vof_fem.prescribed import PrescribedFlow, trace_back
from hybrid.vof_fem.reconstruction import Reconstruction

#: alpha may leave [0, 1] by this much before the run stops
ALPHA_TOL = 1e-10
#: bounding sweeps per step (each one halo exchange)
BOUND_SWEEPS = 8


def periods_of(scene: Any) -> list[np.ndarray]:
    """Translation vectors of the scene's periodic directions."""
    lx, ly = scene.domain.size
    out = []
    if scene.domain.periodic[0]:
        out.append(np.array([lx, 0.0]))
    if scene.domain.periodic[1]:
        out.append(np.array([0.0, ly]))
    return out


class VoFSolver:
    """Finite-volume VoF on a dolfinx mesh (see module docstring)."""

    mode = "vof"

    def __init__(self, scene: Any, comm: Any, mesh: Any, facet_tags: Any,
                 groups: dict[str, int]) -> None:
        self.scene = scene
        self.comm = comm
        self.mesh = mesh
        self.t = 0.0
        self.step_index = 0
        self.fluid_names = [f.name for f in scene.fluids]
        if len(self.fluid_names) > 2:
            raise ConfigError(f"fluids = {self.fluid_names!r} is not allowed: the VoF "
                              "solver takes one or two fluids")
        kinds = boundary_kinds(dict(scene.regions.boundaries))
        self.fv: FVMesh = build_fv_mesh(mesh, facet_tags, groups, kinds, periods_of(scene),
                                        comm)
        fv = self.fv
        #: the mesh arrays of the swept-region fluxes, in one named tuple
        self.swept = adv.swept_mesh(fv)
        self._check_coupled_lengths(kinds)
        self.timers = {"reconstruction": 0.0, "advection": 0.0, "assembly": 0.0,
                       "solve": 0.0, "momentum": 0.0, "curvature": 0.0}
        self.ksp_iterations = 0
        self.clip_count = 0
        self.clip_volume = 0.0
        self.two_fluid = len(self.fluid_names) == 2
        # ---- initial condition (extended cells, then halo for consistency)
        frac = cell_fractions(scene.initial, self.fluid_names, fv.cvx, fv.cvy, fv.nvert,
                              np.arange(fv.n_own))
        self.alpha = np.zeros(fv.n_ext)
        self.alpha[: fv.n_own] = frac[:, 0]
        fv.halo.update(self.alpha)
        self.recon = Reconstruction(fv)
        self.flux = np.zeros(len(fv.fo))
        self._work = np.zeros(fv.n_own)
        # bounding sweeps visit the faces of the cells out of [0, 1] only
        self._cf_ptr, self._cf = adv.cell_faces(fv.fo, fv.fn, fv.n_ext)
        self._fmark = np.zeros(len(fv.fo), dtype=np.bool_)
        self._cmark = np.zeros(fv.n_own, dtype=np.bool_)
        self._cells = np.empty(2 * fv.n_own, dtype=np.int64)
        self._exact, self._tiny = adv.exact_rescale(fv.vol)
        self._winv = 1.0 / fv.nvert
        x = np.column_stack([fv.cx, fv.cy])
        self._u_stale = False
        self.u = np.asarray(scene.initial.velocity(x), dtype=float).copy()
        self.prescribed: PrescribedFlow | None = scene.prescribed_flow
        if self.prescribed is not None:
            pf = self.prescribed
            self._psi_a = pf.stream(fv.fa)
            self._psi_b = pf.stream(fv.fb)
            self._dpsi = self._psi_a - self._psi_b
            self._vflux = np.zeros(len(fv.fo))
            self._fm = np.column_stack([fv.fmx, fv.fmy])
            self._xc = x
            # the faces' end points are shared (each vertex by up to ~8 face ends): trace
            # each distinct point once per step, and only those of faces near the
            # interface (the others carry Phi dt or nothing: no swept polygon)
            ends = np.concatenate([fv.fa, fv.fb])
            self._ends, inv = np.unique(ends, axis=0, return_inverse=True)
            nf = len(fv.fa)
            self._end_a = inv[:nf].astype(np.int64)
            self._end_b = inv[nf:].astype(np.int64)
            self._faces = np.empty(nf, dtype=np.int64)
            self._ia = np.empty(nf, dtype=np.int64)
            self._ib = np.empty(nf, dtype=np.int64)
            self._slot = np.full(len(self._ends), -1, dtype=np.int64)
            self._end_list = np.empty(len(self._ends), dtype=np.int64)
            # |Phi| summed per owned cell at g = g_max (convective Courant number)
            self._co_sum = _abs_flux_sum(fv, np.abs(self._dpsi) * pf.g_max)
            co = self._co_sum / fv.vol[: fv.n_own]
            self._co_max = comm.allreduce(float(np.max(co)) if len(co) else 0.0, op=_max())
            self.u = pf.velocity(x) * pf.g(0.0)
            self.flow = None
            self.p = np.zeros(fv.n_ext)
            self.rho = self._mixture_density_const()
        else:
            from hybrid.vof_fem.flow import Flow

            self.flow = Flow(self)
            self.p = self.flow.p
            self.rho = self.flow.rho
        self._last_good = self._state()
        self._dg0 = None

    # ------------------------------------------------------------------ protocol
    def stable_dt(self) -> float:
        tm = self.scene.time
        if tm.dt is not None:
            return float(tm.dt)
        if self.flow is not None:
            return self.flow.stable_dt()
        return self._prescribed_dt()

    def advance(self, dt: float) -> None:
        self._last_good = self._state(self._last_good)
        if self.flow is not None:
            self.flow.open.apply(self.t)
            self.flow.advance(dt)
        else:
            self._advance_prescribed(dt)
        self.t += dt
        self.step_index += 1
        self.check()

    def on_checkpoint(self) -> None:
        """A checkpoint is being written: the pressure preconditioner is set up afresh at
        the next solve (as it must be in a run resumed from it)."""
        if self.flow is not None:
            self.flow.pressure.rebuild_next()

    def restore_last_good(self) -> None:
        t, step, alpha, rest = self._last_good
        self.t, self.step_index = t, step
        self.alpha[:] = alpha
        if self.flow is not None:
            self.flow.restore(rest)
        else:
            self._u_stale = True

    @property
    def u(self) -> np.ndarray:
        """Cell velocities (n_ext, 2); with a prescribed flow evaluated when read.

        Returns
        -------
        ndarray
            ``u(x_c, t)`` of every extended cell (the array itself: writes stick).
        """
        if self._u_stale:
            pf = self.prescribed
            self._u = pf.velocity(self._xc) * pf.g(self.t)
            self._u_stale = False
        return self._u

    @u.setter
    def u(self, value: np.ndarray) -> None:
        self._u = value
        self._u_stale = False

    def sample(self) -> Sample:
        fv = self.fv
        n = fv.n_own
        a = self.alpha[:n]
        alpha = np.column_stack([a, 1.0 - a]) if self.two_fluid else a[:, None].copy()
        return Sample(x=np.column_stack([fv.cx[:n], fv.cy[:n]]), u=self.u[:n].copy(),
                      volume=fv.vol[:n].copy(), alpha=alpha, rho=self.rho[:n].copy(),
                      p=self.p[:n].copy())

    @functools.cached_property
    def curvature_stencil(self) -> tuple[np.ndarray, np.ndarray]:
        """The vertex rings of the owned cells, the curvature fit's stencil
        (:func:`~hybrid.vof_fem.curvature.vertex_stencil`), made once."""
        from hybrid.vof_fem import curvature as cu

        return cu.vertex_stencil(self.fv)

    def interface_length(self) -> float:
        """Length of the interface of ``alpha`` over the owned cells of this rank: the
        circles fitted to the fractions (:mod:`hybrid.vof_fem.curvature`, exact on a
        circle) inside each mixed cell (reduce over ranks yourself)."""
        from hybrid.vof_fem import curvature as cu

        fv = self.fv
        if not self.two_fluid:
            return 0.0
        plic = self.recon(self.alpha)
        sptr, scells = self.curvature_stencil
        kappa = np.zeros(fv.n_ext)
        params = np.zeros((fv.n_own, 3))
        cu.fit_curvatures(self.alpha, fv.vol, fv.nvert, fv.cvx, fv.cvy, fv.cx, fv.cy, plic,
                          sptr, scells, fv.n_own, kappa, params)
        out = np.zeros(fv.n_own)
        cu.interface_lengths(fv.vol, fv.nvert, fv.cvx, fv.cvy, fv.cx, fv.cy, plic, params,
                             fv.n_own, out)
        return float(out.sum())

    def mass(self) -> dict[str, float]:
        n = self.fv.n_own
        if self.flow is not None:  # the conserved phase masses
            local = [float(np.sum(self.flow.mk[k][:n])) for k in range(len(self.fluid_names))]
        else:
            v = self.fv.vol[:n]
            a = self.alpha[:n]
            fr = (a, 1.0 - a) if self.two_fluid else (np.ones(n),)
            local = [float(np.sum(fr[k] * f.rho0 * v)) for k, f in enumerate(self.scene.fluids)]
        return {name: self.comm.allreduce(val) for name, val in zip(self.fluid_names, local)}

    def net_inflow(self, given: bool = True) -> dict[str, float]:
        """Mass per fluid that entered through the boundary since t = 0 (negative when
        it left); ``given=False`` leaves out the faces whose mass the coupling set."""
        if self.flow is None:
            return {k: 0.0 for k in self.fluid_names}
        out = self.flow.outflow_open + (self.flow.outflow_given if given else 0.0)
        return {k: -self.comm.allreduce(float(out[i])) for i, k in enumerate(self.fluid_names)}

    def set_boundary_mass(self, name: str, dm: np.ndarray) -> None:
        """Mass per phase leaving through the faces of boundary ``name`` in the next step
        (arrays ordered as :meth:`boundary_facets`, shape (faces, fluids)): the coupled
        boundary's exchange, so that what the SPH gains the VoF loses exactly."""
        self._need_flow("set_boundary_mass")
        self.flow.set_boundary_mass(name, dm)

    def boundary_facets(self, name: str) -> np.ndarray:
        """Midpoints (k, 2) of this rank's faces of boundary ``name``: the order of the
        arrays :meth:`set_dirichlet` takes."""
        self._need_flow("boundary_facets")
        return self.flow.bd.midpoints(name)

    def set_dirichlet(self, name: str, p=None, u=None, alpha=None) -> None:
        """Dirichlet values on the faces of boundary ``name`` (coupled/dirichlet kind),
        arrays ordered as :meth:`boundary_facets`; used from the next step on."""
        self._need_flow("set_dirichlet")
        self.flow.bd.set(name, p=p, u=u, alpha=alpha)

    def _check_coupled_lengths(self, kinds: dict[str, str]) -> None:
        """Coupled facets must be ``Δx = resolution.cell`` long (k SPH segments each)."""
        dx = float(self.scene.resolution.cell)
        fv = self.fv
        msg = None
        for name, kind in kinds.items():
            if kind != "coupled":
                continue
            idx = fv.boundary_faces(name)
            bad = idx[np.abs(fv.blen[idx] - dx) > 1e-9 * dx]
            if len(bad):
                j = int(bad[0])
                msg = (f"regions.boundaries[{name!r}] (coupled): the facet at "
                       f"({fv.bmx[j]:.6g}, {fv.bmy[j]:.6g}) is {fv.blen[j]:.6g} long, not "
                       f"Δx = resolution.cell = {dx:.6g}")
                break
        first = next((m for m in self.comm.allgather(msg) if m is not None), None)
        if first is not None:
            raise ConfigError(first)

    def _need_flow(self, what: str) -> None:
        if self.flow is None:
            raise ConfigError(f"{what}: scene {self.scene.name!r} runs a prescribed "
                              "velocity; it has no pressure/velocity boundary data")

    def volume(self) -> float:
        """Global volume of fluid 0, ``sum alpha V``."""
        n = self.fv.n_own
        return self.comm.allreduce(float(np.sum(self.alpha[:n] * self.fv.vol[:n])))

    def counts(self) -> dict[str, Any]:
        """Cell count, and the mass per fluid the floor of the phase masses clipped (what
        its sweeps could not repair; lost, so part of ``mass_drift``)."""
        out: dict[str, Any] = {"n_particles": 0, "n_cells": int(self.fv.n_global)}
        if self.flow is not None:
            clipped = [self.comm.allreduce(float(c)) for c in self.flow.mass_clipped]
            out["vof_mass_clipped"] = dict(zip(self.fluid_names, clipped))
        return out

    def write_fields(self, directory: Path, index: int) -> None:
        from hybrid.vof_fem.output import write_xdmf

        write_xdmf(self, Path(directory), index)

    # ---------------------------------------------------------------- internals
    def _prescribed_dt(self) -> float:
        """Fixed step at the scene's Courant number for the flow's peak speed.

        ``Co = 0.5 sum_f |Phi_f| dt / V`` (OpenFOAM's definition) with ``|g| = g_max``.
        (An adjustable step following ``|g(t)|`` was tried: fewer steps, larger E1.)
        """
        tm = self.scene.time
        return float(tm.courant / (0.5 * self._co_max)) if self._co_max > 0 else tm.t_end

    def _prescribed_geometry(self, dt: float):
        """Face volumes and traced-back end points and midpoints of *all* faces.

        The slow reference of what :meth:`_advance_prescribed` traces (only the faces
        near the interface); same values.

        Parameters
        ----------
        dt : float
            Step from ``self.t``.

        Returns
        -------
        vflux, a_back, b_back, m_back : ndarray
            ``Phi dt`` (nf,) and the departure points (nf, 2) of the ends and midpoints.
        """
        pf = self.prescribed
        vflux = self._dpsi * (pf.G(self.t + dt) - pf.G(self.t))
        back = trace_back(self._ends, pf, self.t, dt)
        a_back = back[self._end_a]
        b_back = back[self._end_b]
        m_back = trace_back(self._fm, pf, self.t, dt)
        return vflux, a_back, b_back, m_back

    def _advance_prescribed(self, dt: float) -> None:
        """One step of pure advection with the prescribed flow from ``self.t``.

        The reconstruction comes first: faces whose candidate cells are all full or all
        empty carry ``Phi dt`` or nothing, so only the end points and midpoints of the
        faces near the interface are traced back (``face_fluxes`` of all faces with
        all of them traced gives the same bits: the velocity is evaluated point by
        point).

        Parameters
        ----------
        dt : float
            The step.
        """
        fv = self.fv
        pf = self.prescribed
        t0 = time.perf_counter()
        plic = self.recon(self.alpha)
        t1 = time.perf_counter()
        vflux = self._vflux
        np.multiply(self._dpsi, pf.G(self.t + dt) - pf.G(self.t), out=vflux)
        k = adv.split_faces(fv.cand_ptr, fv.cand, plic, vflux, self.flux, self._faces)
        faces = self._faces[:k]
        ia, ib = self._ia[:k], self._ib[:k]
        ne = adv.face_end_points(faces, self._end_a, self._end_b, self._slot,
                                 self._end_list, ia, ib)
        # one trace of the end points and the midpoints (the points are independent)
        back = trace_back(np.concatenate([self._ends[self._end_list[:ne]], self._fm[faces]]),
                          pf, self.t, dt)
        adv.face_fluxes_listed(faces, self.swept, back[ia], back[ib], back[ne:], vflux,
                               self.alpha, plic, self.flux)
        self._update()
        self._u_stale = True
        self.timers["reconstruction"] += t1 - t0
        self.timers["advection"] += time.perf_counter() - t1

    def advect(self, vflux: np.ndarray, a_back: np.ndarray, b_back: np.ndarray,
               m_back: np.ndarray) -> None:
        """One geometric advection step of ``alpha`` with face volumes ``vflux``, every
        face traced (``a_back, b_back, m_back``): the reference of the prescribed step,
        which traces only the faces near the interface."""
        fv = self.fv
        t0 = time.perf_counter()
        plic = self.recon(self.alpha)
        t1 = time.perf_counter()
        adv.face_fluxes(self.swept, a_back, b_back, m_back, vflux, self.alpha, plic, self.flux)
        self._update()
        self.timers["reconstruction"] += t1 - t0
        self.timers["advection"] += time.perf_counter() - t1

    def _update(self) -> None:
        """Apply ``self.flux`` to ``alpha``, then the halo exchange and the bounding."""
        fv = self.fv
        new = self._work
        adv.apply_fluxes(self.alpha, fv.vol, fv.fo, fv.fn, self.flux, fv.n_own, new)
        self.alpha[: fv.n_own] = new
        fv.halo.update(self.alpha)
        self._bound()

    def _bound(self) -> None:
        fv = self.fv
        n = fv.n_own
        op = _max()
        worst = adv.violation(self.alpha, n)
        for _ in range(BOUND_SWEEPS):
            if self.comm.allreduce(float(worst), op=op) <= 0.0:
                break
            worst = adv.bound_sweep(self.alpha, fv.vol, self._exact, self._tiny, self._winv,
                                    fv.fo, fv.fn, n, self._cf_ptr, self._cf, self._fmark,
                                    self._cmark, self._cells, self._work)
            fv.halo.update(self.alpha)
        count, dv = adv.clip_alpha(self.alpha, fv.vol, n, adv.CLIP_TOL, adv.CLIP_MAX)
        count = self.comm.allreduce(int(count))
        if count:
            self.clip_count += count
            self.clip_volume += self.comm.allreduce(float(dv))
            fv.halo.update(self.alpha)

    def check(self) -> None:
        """Raise :class:`SolverFailure` on NaN/inf or alpha out of bounds."""
        n = self.fv.n_own
        a = self.alpha[:n]
        where = None
        if alpha_ok(self.alpha, n, ALPHA_TOL):
            pass
        elif (bad := ~np.isfinite(a)).any():
            i = int(np.flatnonzero(bad)[0])
            where = ("alpha", i, a[i])
        else:
            lo, hi = int(np.argmin(a)), int(np.argmax(a))
            if a[lo] < -ALPHA_TOL:
                where = ("alpha (below 0)", lo, a[lo])
            elif a[hi] > 1.0 + ALPHA_TOL:
                where = ("alpha (above 1)", hi, a[hi])
        if where is None and self.flow is not None:
            where = self.flow.check()
        msg = None
        if where is not None:
            q, i, v = where
            msg = (f"VoF step {self.step_index}, t = {self.t:.6g}: {q} = {v!r} in cell at "
                   f"({self.fv.cx[i]:.6g}, {self.fv.cy[i]:.6g})")
        msgs = self.comm.allgather(msg) if self.comm.size > 1 else [msg]
        first = next((m for m in msgs if m is not None), None)
        if first is not None:
            raise SolverFailure(first, step=self.step_index, t=self.t)

    def _state(self, into: tuple | None = None) -> tuple:
        """``(t, step, alpha, flow state)`` copied, into the arrays of an earlier
        state ``into`` when given."""
        if into is None:
            rest = self.flow.snapshot() if self.flow is not None else None
            return (self.t, self.step_index, self.alpha.copy(), rest)
        np.copyto(into[2], self.alpha)
        rest = self.flow.snapshot(into[3]) if self.flow is not None else None
        return (self.t, self.step_index, into[2], rest)

    def _mixture_density_const(self) -> np.ndarray:
        r = [f.rho0 for f in self.scene.fluids]
        if self.two_fluid:
            return self.alpha * r[0] + (1.0 - self.alpha) * r[1]
        return np.full(self.fv.n_ext, r[0])


def _abs_flux_sum(fv: FVMesh, absflux: np.ndarray) -> np.ndarray:
    s = np.zeros(fv.n_own)
    own_o = fv.fo < fv.n_own
    own_n = fv.fn < fv.n_own
    np.add.at(s, fv.fo[own_o], absflux[own_o])
    np.add.at(s, fv.fn[own_n], absflux[own_n])
    return s


def _max():
    from mpi4py import MPI

    return MPI.MAX

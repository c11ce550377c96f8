"""Pressure–velocity coupling of the VoF solver (one step, explicit predictor).

Per step (compressibleInterIsoFoam's order, no energy equation):

1. geometric advection of ``alpha`` with the old face fluxes and the compressible
   source (:mod:`hybrid.vof_fem.advection`), two-fluid scenes only;
2. mixture density and viscosity from ``alpha`` and the phase densities ``rho_k(p^n)``;
3. momentum predictor without the pressure force (Heun's two stages; the first stage
   carries the old pressure/gravity acceleration): :mod:`hybrid.vof_fem.momentum`;
4. implicit pressure equation (:mod:`hybrid.vof_fem.pressure`);
5. face fluxes and cell velocities corrected with the new face accelerations;
6. phase densities from the EOS (:mod:`hybrid.eos`) at the new pressure.

Only the terms the scene needs are built: no viscous kernel when every ``mu`` is 0 or
``physics.viscosity`` is off, no gravity term without gravity, no advection for one
fluid.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from hybrid import eos
from hybrid.vof_fem import momentum as mo
from hybrid.vof_fem.boundary import DIRICHLET, BoundaryData
from hybrid.vof_fem.pressure import PressureSystem, face_coefficients


class Flow:
    """State and operators of the pressure-coupled solver (see module docstring)."""

    def __init__(self, solver: Any) -> None:
        self.S = solver
        sc = solver.scene
        fv = self.fv = solver.fv
        nf, nb, n_own, n_ext = len(fv.fo), len(fv.bc), fv.n_own, fv.n_ext
        self.fluids = sc.fluids
        self.pb = float(sc.physics.background_pressure)
        self.band = sc.physics.density_band
        self.g = np.asarray(sc.physics.gravity, dtype=float)
        self.has_gravity = bool(np.any(self.g != 0.0))
        self.viscous = bool(sc.physics.viscosity) and any(f.mu > 0 for f in sc.fluids)
        self.bd = BoundaryData(fv, dict(sc.regions.boundaries))
        x = np.column_stack([fv.cx, fv.cy])
        if sc.initial.pressure is not None:
            self.p = np.asarray(sc.initial.pressure(x), dtype=float).copy()
        else:
            self.p = np.full(n_ext, self.pb)
        fv.halo.update(self.p)
        solver.u = np.ascontiguousarray(solver.u)
        fv.halo.update(solver.u)
        self.rho_k = np.zeros((len(self.fluids), n_ext))
        self._eos()
        self.rho = np.zeros(n_ext)
        self._mixture()
        self.phi = np.zeros(nf)
        mo.face_interp_normal(solver.u, fv.fo, fv.fn, fv.fw, fv.fnx, fv.fny, fv.flen, self.phi)
        self.bphi = np.zeros(nb)
        self.acc = np.zeros((n_own, 2))  # R(a) of the last step
        # gravity along e = d / (d . n): balances the pressure difference exactly
        self.gn = (fv.fe @ self.g) if self.has_gravity else np.zeros(nf)
        self.bgn = (fv.be @ self.g) if self.has_gravity and nb else np.zeros(nb)
        # operators built once
        self.ls_minv = np.zeros((n_own, 2, 2))
        mo.ls_matrices(fv.fo, fv.fn, fv.cx, fv.cy, n_own, self.ls_minv)
        self.r_minv = np.zeros((n_own, 2, 2))
        be_recon = fv.be.copy()
        if nb:  # walls: the acceleration is the normal one that stops the flux
            wall = self.bd.kind != DIRICHLET
            be_recon[wall] = np.column_stack([fv.bnx[wall], fv.bny[wall]])
        mo.recon_matrices(fv.fo, fv.fn, fv.fnx, fv.fny, fv.fe, fv.flen, fv.bc, fv.bnx,
                          fv.bny, be_recon, fv.blen, n_own, self.r_minv)
        self.pressure = PressureSystem(fv)
        # work arrays
        self._grad = np.zeros((n_ext, 2, 2))
        self._H = np.zeros((n_own, 2))
        self._rho_f = np.zeros(nf)
        self._mu_f = np.zeros(nf)
        self._coef = np.zeros(nf)
        self._phis = np.zeros(nf)
        self._af = np.zeros(nf)
        self._div = np.zeros(n_own)
        self._pconv = np.zeros(n_own)
        self._va = np.zeros((nf, 2))
        self._vb = np.zeros((nf, 2))
        self._vm = np.zeros((nf, 2))
        self._fm = np.column_stack([fv.fmx, fv.fmy])

    # -------------------------------------------------------------- properties
    def _eos(self) -> None:
        for k, f in enumerate(self.fluids):
            base = (self.p - self.pb) * f.gamma / (f.rho0 * f.c * f.c) + 1.0
            with np.errstate(invalid="ignore"):
                self.rho_k[k] = f.rho0 * np.where(base > 0, base, np.nan) ** (1.0 / f.gamma)

    def _mixture(self) -> None:
        a = self.S.alpha
        if len(self.fluids) == 2:
            np.add(a * self.rho_k[0], (1.0 - a) * self.rho_k[1], out=self.rho)
        else:
            self.rho[:] = self.rho_k[0]

    def _mu(self) -> np.ndarray:
        a = self.S.alpha
        if len(self.fluids) == 2:
            return a * self.fluids[0].mu + (1.0 - a) * self.fluids[1].mu
        return np.full_like(a, self.fluids[0].mu)

    def _compressibility(self) -> np.ndarray:
        """``C = sum_k alpha_k psi_k / rho_k`` per extended cell."""
        a = self.S.alpha
        out = np.zeros_like(a)
        fr = (a, 1.0 - a) if len(self.fluids) == 2 else (np.ones_like(a),)
        for k, f in enumerate(self.fluids):
            r = self.rho_k[k]
            out += fr[k] * eos.compressibility(r, f.rho0, f.c, f.gamma) / r
        return out

    def phase_densities(self) -> list[np.ndarray]:
        return [self.rho_k[k] for k in range(len(self.fluids))]

    # --------------------------------------------------------------- stepping
    def stable_dt(self) -> float:
        fv = self.fv
        n = fv.n_own
        s = np.zeros(n)
        own_o, own_n = fv.fo < n, fv.fn < n
        ap = np.abs(self.phi)
        np.add.at(s, fv.fo[own_o], ap[own_o])
        np.add.at(s, fv.fn[own_n], ap[own_n])
        np.add.at(s, fv.bc, np.abs(self.bphi))
        co = 0.5 * s / fv.vol[:n]
        from mpi4py import MPI

        cmax = fv.comm.allreduce(float(co.max()) if n else 0.0, op=MPI.MAX)
        tm = self.S.scene.time
        dt = tm.courant / cmax if cmax > 0 else tm.t_end
        if self.viscous:
            nu = np.max([f.mu / f.rho0 for f in self.fluids])
            h2 = fv.comm.allreduce(float(np.min(fv.vol[:n])) if n else np.inf, op=MPI.MIN)
            dt = min(dt, 0.2 * h2 / nu)
        return float(min(dt, tm.t_end))

    def _H_of(self, u: np.ndarray, rho: np.ndarray, mu_f: np.ndarray | None) -> np.ndarray:
        """Explicit convection (+ viscosity) per unit mass of ``u`` on owned cells."""
        fv, bd = self.fv, self.bd
        n = fv.n_own
        mo.ls_gradient(u, fv.fo, fv.fn, fv.cx, fv.cy, self.ls_minv, n, self._grad)
        fv.halo.update(self._grad)
        H = self._H
        H[:] = 0.0
        bu = np.where(bd.has_u[:, None], bd.u, u[fv.bc]) if len(fv.bc) else bd.u
        mo.convection(u, self._grad, self.phi, fv.fo, fv.fn, fv.fmx, fv.fmy, fv.cx, fv.cy,
                      fv.vol, n, fv.bc, self.bphi, bu, H)
        if mu_f is not None:
            bmu = self._mu()[fv.bc] if len(fv.bc) else np.zeros(0)
            buv = np.where((bd.kind == DIRICHLET)[:, None], bu, 0.0) if len(fv.bc) else bu
            mo.viscosity(u, mu_f, rho, fv.fo, fv.fn, fv.flen, fv.fdelta, fv.vol, n, fv.bc,
                         bmu, fv.blen, fv.bdelta, buv, bd.viscous, H)
        return H.copy()

    def advance(self, dt: float) -> None:
        S, fv, bd = self.S, self.fv, self.bd
        n = fv.n_own
        tm = S.timers
        # 1. alpha
        if len(self.fluids) == 2:
            self._advect_alpha(dt)
        self._mixture()
        # 2-3. predictor
        t0 = time.perf_counter()
        mu_f = None
        if self.viscous:
            mo.face_interp(self._mu(), fv.fo, fv.fn, fv.fw, self._mu_f)
            mu_f = self._mu_f
        u = S.u
        H0 = self._H_of(u, self.rho, mu_f)
        u1 = u.copy()
        u1[:n] = u[:n] + dt * (H0 + self.acc)
        fv.halo.update(u1)
        H1 = self._H_of(u1, self.rho, mu_f)
        ut = u.copy()
        ut[:n] = u[:n] + 0.5 * dt * (H0 + H1)
        fv.halo.update(ut)
        tm["momentum"] += time.perf_counter() - t0
        # 4. pressure equation
        t0 = time.perf_counter()
        mo.face_interp(self.rho, fv.fo, fv.fn, fv.fw, self._rho_f)
        face_coefficients(fv.fo, fv.fn, fv.flen, fv.fdelta, self._rho_f, dt, self._coef)
        mo.face_interp_normal(ut, fv.fo, fv.fn, fv.fw, fv.fnx, fv.fny, fv.flen, self._phis)
        if self.has_gravity:
            self._phis += dt * fv.flen * self.gn
        C = self._compressibility()[:n]
        cdiag = C * fv.vol[:n] / dt
        # boundary faces
        dirp = bd.has_p & (bd.kind == DIRICHLET)
        bphis = np.zeros(len(fv.bc))
        if len(fv.bc):
            ub = np.where(bd.has_u[:, None], bd.u, ut[fv.bc])
            dirich = bd.kind == DIRICHLET
            bphis[dirich] = fv.blen[dirich] * (fv.bnx[dirich] * ub[dirich, 0]
                                               + fv.bny[dirich] * ub[dirich, 1])
            bphis[dirp] += dt * fv.blen[dirp] * self.bgn[dirp]
        bcoef = np.zeros(len(fv.bc))
        bcoef[dirp] = dt * fv.blen[dirp] / (self.rho[fv.bc[dirp]] * fv.bdelta[dirp])
        mo.pressure_convection(self.p, self.phi, fv.fo, fv.fn, n, fv.vol, self._pconv)
        mo.divergence(self._phis, fv.fo, fv.fn, n, fv.bc, bphis, self._div)
        rhs = cdiag * self.p[:n] - C * fv.vol[:n] * self._pconv - self._div
        if np.any(dirp):
            np.add.at(rhs, fv.bc[dirp], bcoef[dirp] * bd.p[dirp])
        self.pressure.assemble(self._coef, cdiag, fv.bc[dirp], bcoef[dirp])
        t1 = time.perf_counter()
        tm["assembly"] += t1 - t0
        pnew = self.pressure.solve(rhs, self.p[:n], S.step_index, S.t)
        S.ksp_iterations = self.pressure.iterations
        tm["solve"] += time.perf_counter() - t1
        self.p[:n] = pnew
        fv.halo.update(self.p)
        # 5. corrections
        t0 = time.perf_counter()
        gn = self.gn
        mo.face_acceleration(self.p, self._rho_f, fv.fo, fv.fn, fv.fdelta, gn, self._af)
        self.phi[:] = self._phis + dt * fv.flen * (self._af - gn)
        bacc = np.zeros(len(fv.bc))
        if len(fv.bc):
            wall = bd.kind != DIRICHLET
            uw = ut[fv.bc[wall]]
            bacc[wall] = -(fv.bnx[wall] * uw[:, 0] + fv.bny[wall] * uw[:, 1]) / dt
            bacc[dirp] = self.bgn[dirp] - (bd.p[dirp] - self.p[fv.bc[dirp]]) / (
                self.rho[fv.bc[dirp]] * fv.bdelta[dirp])
            self.bphi[:] = 0.0
            dn = (bd.kind == DIRICHLET) & ~dirp
            self.bphi[dn] = bphis[dn]
            self.bphi[dirp] = bphis[dirp] + dt * fv.blen[dirp] * (bacc[dirp] - self.bgn[dirp])
        mo.reconstruct(self._af, fv.fo, fv.fn, fv.fnx, fv.fny, fv.flen, fv.bc, fv.bnx, fv.bny,
                       fv.blen, bacc, self.r_minv, n, self.acc)
        unew = ut
        unew[:n] = ut[:n] + dt * self.acc
        fv.halo.update(unew)
        S.u = unew
        # 6. EOS
        self._eos()
        self._mixture()
        tm["momentum"] += time.perf_counter() - t0

    def _advect_alpha(self, dt: float) -> None:
        S, fv, bd = self.S, self.fv, self.bd
        mo.vertex_velocity(S.u, fv.vol, fv.vptr, fv.vcells, fv.fva, self._va)
        mo.vertex_velocity(S.u, fv.vol, fv.vptr, fv.vcells, fv.fvb, self._vb)
        a_back = fv.fa - dt * self._va
        b_back = fv.fb - dt * self._vb
        mo.face_interp_vector(S.u, fv.fo, fv.fn, fv.fw, self._vm)
        m_back = self._fm - dt * self._vm
        vflux = self.phi * dt
        beta = self._beta()
        bflux = bvflux = None
        # open faces: the step's imposed velocity where given (the coupling's data for
        # this step), else the last corrected boundary flux
        bphi = self.bphi.copy()
        if len(fv.bc):
            fix = (bd.kind == DIRICHLET) & bd.has_u
            bphi[fix] = fv.blen[fix] * (fv.bnx[fix] * bd.u[fix, 0] + fv.bny[fix] * bd.u[fix, 1])
        if np.any(bphi != 0.0):
            bvflux = bphi * dt
            ab = np.where(bphi < 0.0, bd.alpha, S.alpha[fv.bc])
            bflux = ab * bvflux
        S.advect(vflux, a_back, b_back, m_back, beta, bflux, bvflux)

    def _beta(self) -> np.ndarray:
        """``(psi_0/rho_0) / sum_k alpha_k psi_k/rho_k``: the ``alpha div(u)`` factor."""
        n = self.fv.n_own
        f0, f1 = self.fluids
        r0, r1 = self.rho_k[0][:n], self.rho_k[1][:n]
        q0 = eos.compressibility(r0, f0.rho0, f0.c, f0.gamma) / r0
        q1 = eos.compressibility(r1, f1.rho0, f1.c, f1.gamma) / r1
        a = self.S.alpha[:n]
        return q0 / (a * q0 + (1.0 - a) * q1)

    # ------------------------------------------------------------ state, checks
    def snapshot(self):
        return (self.S.u.copy(), self.p.copy(), self.phi.copy(), self.bphi.copy(),
                self.rho_k.copy(), self.acc.copy())

    def restore(self, state) -> None:
        u, p, phi, bphi, rho_k, acc = state
        self.S.u = u.copy()
        self.p[:] = p
        self.phi[:] = phi
        self.bphi[:] = bphi
        self.rho_k[:] = rho_k
        self.acc[:] = acc
        self._mixture()

    def check(self):
        """(quantity, cell, value) of the first bad value on this rank, or None."""
        n = self.fv.n_own
        for name, arr in (("p", self.p[:n]), ("u_x", self.S.u[:n, 0]), ("u_y", self.S.u[:n, 1])):
            bad = ~np.isfinite(arr)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                return (name, i, float(arr[i]))
        lo, hi = self.band
        for k, f in enumerate(self.fluids):
            r = self.rho_k[k][:n]
            bad = ~np.isfinite(r)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                return (f"density of {f.name} (negative: p = {self.p[i]:.6g} below the EOS "
                        "limit)", i, float(r[i]))
            rel = r / f.rho0
            if rel.min() < lo or rel.max() > hi:
                i = int(np.argmin(rel)) if rel.min() < lo else int(np.argmax(rel))
                return (f"density ratio rho/rho0 of {f.name} outside physics.density_band "
                        f"{self.band}", i, float(rel[i]))
        return None

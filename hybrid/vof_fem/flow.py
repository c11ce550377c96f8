"""Pressure–velocity coupling of the VoF solver (one step, explicit predictor).

Per step (compressibleInterIsoFoam's pressure–velocity part, no energy equation;
phase masses conservative as in :mod:`hybrid.vof_fem.phase_mass`):

1. mixture density and viscosity from ``alpha`` and the phase densities of the state;
2. momentum predictor without the pressure force (Heun's two stages; the first stage
   carries the old pressure/gravity acceleration): :mod:`hybrid.vof_fem.momentum`;
3. implicit pressure equation (:mod:`hybrid.vof_fem.pressure`);
4. face fluxes and cell velocities corrected with the new face accelerations;
5. transport of the phase masses with the corrected fluxes (the geometric VoF flux of
   fluid 0 from the PLIC interface of ``alpha^n``, :mod:`hybrid.vof_fem.advection`);
6. pressure equilibrium of the masses: ``p``, ``alpha`` and ``rho_k`` of the new state.

The masses are transported with the *corrected* flux, the same flux whose divergence the
pressure equation balanced, so that the equilibrium pressure and the solved one agree to
the linearisation error (advecting with the previous step's flux, as
compressibleInterIsoFoam does for ``alpha``, would count two different divergences).

Only the terms the scene needs are built: no viscous kernel when every ``mu`` is 0 or
``physics.viscosity`` is off, no gravity term without gravity, no interface
reconstruction for one fluid.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from hybrid import eos
from hybrid.eos import EosTable
from hybrid.vof_fem import advection as adv
from hybrid.vof_fem import curvature as cu
from hybrid.vof_fem import flow_kernels as fk
from hybrid.vof_fem import momentum as mo
from hybrid.vof_fem import phase_mass as pm
from hybrid.vof_fem.boundary import DIRICHLET, BoundaryData, OpenBoundaries, boundary_kinds
from hybrid.vof_fem import pressure as pr
from hybrid.vof_fem.pressure import PressureSystem


#: most floor sweeps per step and phase, and the negative mass (relative to the phase's
#: total) below which the rest is clipped instead of swept (see Flow._floor)
FLOOR_SWEEPS = 60
FLOOR_DUST = 1e-17


#: the capillary step's share of Brackbill's limit (hybrid.scene.capillary_dt): on the
#: static droplet at density ratio 1000 (D = 32 cells) 0.38 of it blows up within 43
#: steps and 0.25 runs quietly (Ca ~ 1e-7); at ratio 1 the full limit is stable
CAPILLARY_FACTOR = 0.25


#: the viscous step's share of Heun's limit ``1 / max_c s_c`` (see viscous_stiffness)
VISCOUS_FACTOR = 0.8


def viscous_stiffness(fv: Any, viscous: np.ndarray) -> float:
    r"""``max_c sum_f L_f / (delta_f V_c)`` over this rank's owned cells: the largest
    diagonal of the viscous operator per unit kinematic viscosity.

    By Gershgorin the explicit viscous operator's eigenvalues lie in
    :math:`[-2 \nu s_c, 0]`, ``s_c`` that sum, and Heun's method is stable for
    :math:`\Delta t\, 2\nu s_{max} \le 2`. A square interior cell has ``s = 4/h^2``; a
    cell on a no-slip wall ``5/h^2`` (the wall face's ``delta`` is ``h/2``); a cell
    ``h x h/2`` has ``10/h^2``. Boundary faces count where ``viscous`` (walls and
    Dirichlet velocities).
    """
    n = fv.n_own
    if n == 0:
        return 0.0
    g = np.zeros(fv.n_ext)
    w = fv.flen / fv.fdelta
    np.add.at(g, fv.fo, w)
    np.add.at(g, fv.fn, w)
    if len(fv.bc):
        v = np.asarray(viscous, dtype=bool)
        np.add.at(g, fv.bc[v], fv.blen[v] / fv.bdelta[v])
    return float(np.max(g[:n] / fv.vol[:n]))


def mixture_viscous_rate(fv: Any, mu_f: np.ndarray, bmu: np.ndarray, viscous: np.ndarray,
                         rho: np.ndarray) -> float:
    r"""``max_c sum_f mu_f L_f / (delta_f rho_c V_c)`` over this rank's owned cells: the
    viscous operator's largest diagonal as the momentum predictor builds it (the face's
    interpolated viscosity over the cell's own density).

    Next to an interface of density ratio 1000 this is far above ``max_k nu_k``: with the
    arithmetic face mean a gas cell (``rho = 1``) beside a liquid one (``mu = 10``) saw
    ``mu_f / rho_c = 5`` where both fluids have ``nu <= 0.1`` (the rising bubble of
    Hysing et al., case 2, blew up within 4 steps on the fluids' ``nu``); the harmonic
    face mean of two different viscosities lowers it, but it still binds there. Heun is stable for ``dt`` times this at most
    1 (:data:`VISCOUS_FACTOR` of it is taken).
    """
    n = fv.n_own
    if n == 0:
        return 0.0
    w = mu_f * fv.flen / fv.fdelta
    g = np.bincount(fv.fo, w, minlength=fv.n_ext) + np.bincount(fv.fn, w, minlength=fv.n_ext)
    if len(fv.bc):
        v = np.asarray(viscous, dtype=bool)
        g += np.bincount(fv.bc[v], bmu[v] * fv.blen[v] / fv.bdelta[v], minlength=fv.n_ext)
    return float(np.max(g[:n] / (rho[:n] * fv.vol[:n])))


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
        #: two fluids of different kinematic viscosity: the predictor's mixture
        #: viscosity over the cell density bounds the step (mixture_viscous_rate)
        nus = {f.mu / f.rho0 for f in sc.fluids}
        self._mixture_viscous = self.viscous and (len(nus) > 1 or len(
            {f.rho0 for f in sc.fluids}) > 1)
        #: the transposed viscous stress, built where the viscosity jumps (for one
        #: viscosity it is mu grad(div u), negligible at the Mach numbers run here)
        self._transpose = self.viscous and len({f.mu for f in sc.fluids}) > 1
        #: the face viscosity: harmonic where the fluids' viscosities differ (arithmetic,
        #: the same bits as before, for one viscosity)
        self._face_mu = mo.face_harmonic if self._transpose else mo.face_interp
        self.sigma = float(sc.physics.surface_tension)
        self.capillary = self.sigma > 0.0 and len(sc.fluids) == 2
        self.bd = BoundaryData(fv, boundary_kinds(dict(sc.regions.boundaries)))
        self.open = OpenBoundaries(self.bd, dict(sc.regions.boundaries),
                                   c=max(f.c for f in sc.fluids), length=max(sc.domain.size))
        x = np.column_stack([fv.cx, fv.cy])
        if sc.initial.pressure is not None:
            self.p = np.asarray(sc.initial.pressure(x), dtype=float).copy()
            if self.capillary:  # mixed cells: the cell mean (the jump's discrete balance)
                from hybrid.vof_fem.initial import cell_averages

                a = solver.alpha
                mixed = np.flatnonzero((a > 0.0) & (a < 1.0))
                if len(mixed):
                    self.p[mixed] = cell_averages(sc.initial.pressure, fv.cvx, fv.cvy,
                                                  fv.nvert, mixed)
        else:
            self.p = np.full(n_ext, self.pb)
        fv.halo.update(self.p)
        solver.u = np.ascontiguousarray(solver.u)
        fv.halo.update(solver.u)
        self.rho_k = np.zeros((len(self.fluids), n_ext))
        self._eos_buf = np.zeros(n_ext)
        self._eos()
        self.rho = np.zeros(n_ext)
        self._mixture()
        # phase masses, the conserved state (owned cells; halo for the floor sweeps)
        nk = len(self.fluids)
        fr = (solver.alpha, 1.0 - solver.alpha) if nk == 2 else (np.ones(n_ext),)
        self.mk = np.array([fr[k] * self.rho_k[k] * fv.vol for k in range(nk)])
        self.mass_clipped = np.zeros(nk)
        #: mass per phase that left through this rank's boundary faces since t = 0: by
        #: the solver's own boundary flux (open faces) and as given by the coupling
        self.outflow_open = np.zeros(nk)
        self.outflow_given = np.zeros(nk)
        # EOS constants of the two phases of the equilibrium kernel (one fluid: twice the
        # same; its second mass is zero, so the kernel takes the one-phase closed form)
        pair = list(self.fluids) * (3 - nk)
        self._eq = tuple(np.array([getattr(f, a) for f in pair]) for a in ("rho0", "c", "gamma"))
        #: EOS constants per fluid, for the fused kernels
        self._eos_table = EosTable.of(self.fluids, self.pb)
        self._eos_k = self._eos_table[:3]  # (rho0, c, gamma), the same arrays
        #: densities at which an absent phase adds nothing to the compressibility
        self._zero_term = pr.zero_term_range(*self._eos_k)
        self._g = np.zeros((nk, nf))
        self._mwork = np.zeros(n_own)
        self._negbuf = np.zeros(n_own)
        self._palpha = np.zeros((2, n_own))
        #: pressure below which a phase has no density, ``p_b - rho0 c^2 / gamma``
        self._p_limit = max(self.pb - f.rho0 * f.c**2 / f.gamma for f in self.fluids)
        self._solve_bad = None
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
        self._H1 = np.zeros((n_own, 2))
        self._bu = np.zeros((nb, 2))
        self._buv = np.zeros((nb, 2))
        self._bdir = self.bd.kind == DIRICHLET
        self._cdiag = np.zeros(n_own)
        self._rhs = np.zeros(n_own)
        self._vflux = np.zeros(nf)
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
        self._near = np.zeros(nf, dtype=np.int64)
        self._fm = np.column_stack([fv.fmx, fv.fmy])
        if self.capillary:  # curvature stencil, curvature, capillary face acceleration
            self.kappa = np.zeros(n_ext)
            self.circles = np.zeros((n_own, 3))
            self._st = np.zeros(nf)
            self._body = np.zeros(nf)
            self._bst = np.zeros(nb)
            # coupled faces only: an outlet's alpha is its backflow's, not a state
            self._bcoupled = np.zeros(nb, dtype=np.bool_)
            for name, kind in self.bd.kinds.items():
                if kind == "coupled":
                    self._bcoupled[self.bd.group_faces[name]] = True
            self._plic = None
        #: mass per phase the coupling gives to boundary faces (set_boundary_mass)
        self.bmass = np.zeros((nb, nk))
        self.has_bmass = np.zeros(nb, dtype=bool)
        self._co_work = tuple(np.zeros(n_own) for _ in range(3))
        self._limits = self._fixed_limits()

    # -------------------------------------------------------------- properties
    def _eos(self) -> None:
        """``rho_k = rho0 base^(1/gamma)`` (:func:`hybrid.eos.density`; NaN where the base
        is not positive): the base by :func:`~hybrid.vof_fem.flow_kernels.eos_base`, the
        power by NumPy in place (the same ufunc loop as ``base ** (1/gamma)``)."""
        base = self._eos_buf
        for k, f in enumerate(self.fluids):
            fk.eos_base(self.p, self.pb, f.gamma, f.rho0 * f.c * f.c, base)
            with np.errstate(invalid="ignore"):
                np.power(base, 1.0 / f.gamma, out=base)
            np.multiply(base, f.rho0, out=self.rho_k[k])

    def _mixture(self) -> None:
        a = self.S.alpha
        if len(self.fluids) == 2:
            fk.mixture(a, self.rho_k[0], self.rho_k[1], self.rho)
        else:
            self.rho[:] = self.rho_k[0]

    def _mu(self) -> np.ndarray:
        a = self.S.alpha
        if len(self.fluids) == 2:
            return a * self.fluids[0].mu + (1.0 - a) * self.fluids[1].mu
        return np.full_like(a, self.fluids[0].mu)

    def _compressibility(self) -> np.ndarray:
        """``C = sum_k alpha_k psi_k / rho_k`` per extended cell (one fused pass,
        :func:`~hybrid.vof_fem.pressure.mixture_compressibility`)."""
        a = self.S.alpha
        return pr.mixture_compressibility(self._mixture_eos(), np.empty_like(a))

    def _mixture_eos(self) -> pr.Mixture:
        """The current volume fractions and phase densities with the fluids' constants."""
        return pr.Mixture(self.S.alpha, self.rho_k, *self._eos_k, len(self.fluids) == 2,
                          *self._zero_term)

    # --------------------------------------------------------------- stepping
    def _fixed_limits(self) -> float:
        """The step limits that do not change during a run, over all ranks: capillary
        (:func:`hybrid.scene.capillary_dt` on the smallest cell, times
        ``CAPILLARY_FACTOR``) and viscous, ``0.2 h^2 / nu`` (0.8 of Heun's limit on a
        square interior cell) and ``VISCOUS_FACTOR / (nu G)`` with ``G`` the viscous
        operator's own stiffness (it bounds the step on wall and stretched cells)."""
        from mpi4py import MPI

        fv, comm, n = self.fv, self.fv.comm, self.fv.n_own
        dt = np.inf
        if not (self.capillary or self.viscous):
            return dt
        vmin = comm.allreduce(float(np.min(fv.vol[:n])) if n else np.inf, op=MPI.MIN)
        if self.capillary:
            from hybrid.scene import capillary_dt

            rho_mean = 0.5 * sum(f.rho0 for f in self.fluids)
            dt = min(dt, CAPILLARY_FACTOR * capillary_dt(rho_mean, float(np.sqrt(vmin)),
                                                         self.sigma))
        if self.viscous:
            nu = np.max([f.mu / f.rho0 for f in self.fluids])
            g_visc = comm.allreduce(viscous_stiffness(fv, self.bd.viscous), op=MPI.MAX)
            dt = min(dt, 0.2 * vmin / nu, VISCOUS_FACTOR / (nu * g_visc))
        return dt

    def stable_dt(self) -> float:
        fv = self.fv
        n = fv.n_own
        # |Phi| summed per owned cell, the largest convective Courant number per unit dt
        cmax = fk.courant_max(self.phi, fv.fo, fv.fn, fv.bc, self.bphi, fv.vol, n,
                              *self._co_work) if n else 0.0
        comm = fv.comm
        if comm.size > 1:
            from mpi4py import MPI

            cmax = comm.allreduce(float(cmax), op=MPI.MAX)
        tm = self.S.scene.time
        dt = tm.courant / cmax if cmax > 0 else tm.t_end
        dt = min(dt, self._limits)
        if self._mixture_viscous:  # the step bound of the mixture viscosity, per step
            from mpi4py import MPI

            mu = self._mu()
            mu_f = np.empty(len(fv.fo))
            self._face_mu(mu, fv.fo, fv.fn, fv.fw, mu_f)
            rate = mixture_viscous_rate(fv, mu_f, mu[fv.bc] if len(fv.bc) else mu[:0],
                                        self.bd.viscous, self.rho)
            rate = comm.allreduce(rate, op=MPI.MAX) if comm.size > 1 else rate
            if rate > 0:
                dt = min(dt, VISCOUS_FACTOR / rate)
        return float(min(dt, tm.t_end))

    def _H_of(self, u: np.ndarray, rho: np.ndarray, mu_f: np.ndarray | None,
              bmu: np.ndarray | None = None, out: np.ndarray | None = None) -> np.ndarray:
        """Explicit convection (+ viscosity) per unit mass of ``u`` on owned cells
        (``bmu``: the viscosity of the boundary faces' cells, if already known), into
        ``out`` (n_own, 2) when given (a new array otherwise)."""
        fv, bd = self.fv, self.bd
        n = fv.n_own
        mo.ls_gradient(u, fv.fo, fv.fn, fv.cx, fv.cy, self.ls_minv, n, self._grad)
        fv.halo.update(self._grad)
        H = np.zeros((n, 2)) if out is None else out
        H[:] = 0.0
        bu, buv = self._bu, self._buv
        fk.boundary_velocities(bd.has_u, bd.u, u, fv.bc, self._bdir, bu, buv)
        mo.convection(u, self._grad, self.phi, fv.fo, fv.fn, fv.fmx, fv.fmy, fv.cx, fv.cy,
                      fv.vol, n, fv.bc, self.bphi, bu, H)
        if mu_f is not None:
            if bmu is None:
                bmu = self._mu()[fv.bc] if len(fv.bc) else np.zeros(0)
            mo.viscosity(u, mu_f, rho, fv.fo, fv.fn, fv.flen, fv.fdelta, fv.vol, n,
                         mo.ViscousFaces(fv.bc, bmu, fv.blen, fv.bdelta, buv, bd.viscous), H)
            if self._transpose:
                mo.viscosity_transpose(self._grad, mu_f, rho, fv.fo, fv.fn, fv.fw, fv.fnx,
                                       fv.fny, fv.flen, fv.vol, n, H)
        return H

    def advance(self, dt: float) -> None:
        S, fv, bd = self.S, self.fv, self.bd
        n = fv.n_own
        tm = S.timers
        # 1-2. predictor
        t0 = time.perf_counter()
        mu_f = bmu = None
        if self.viscous:  # alpha is that of t_n through the predictor: mu once
            mu = self._mu()
            self._face_mu(mu, fv.fo, fv.fn, fv.fw, self._mu_f)
            mu_f = self._mu_f
            bmu = mu[fv.bc] if len(fv.bc) else np.zeros(0)
        u = S.u
        # Heun: u1 = u + dt (H(u) + R(a)), ut = u + dt/2 (H(u) + H(u1))
        H0 = self._H_of(u, self.rho, mu_f, bmu, self._H)
        u1 = fk.heun_stage(u, H0, self.acc, dt, n, np.empty_like(u))
        fv.halo.update(u1)
        H1 = self._H_of(u1, self.rho, mu_f, bmu, self._H1)
        ut = fk.heun_stage(u, H0, H1, 0.5 * dt, n, np.empty_like(u))
        fv.halo.update(ut)
        tm["momentum"] += time.perf_counter() - t0
        # 3. pressure equation
        t0 = time.perf_counter()
        mo.face_interp(self.rho, fv.fo, fv.fn, fv.fw, self._rho_f)
        pr.face_coefficients(fv.fo, fv.fn, fv.flen, fv.fdelta, self._rho_f, dt, self._coef)
        mo.face_interp_normal(ut, fv.fo, fv.fn, fv.fw, fv.fnx, fv.fny, fv.flen, self._phis)
        body = self._capillary() if self.capillary else self.gn
        if self.has_gravity or self.capillary:
            self._phis += dt * fv.flen * body
        bbody = self._boundary_capillary() if self.capillary else self.bgn
        # boundary faces
        nb = len(fv.bc)
        bphis, bcoef, dirp = np.empty(nb), np.empty(nb), np.empty(nb, dtype=np.bool_)
        pr.predicted_boundary(bd.kind, DIRICHLET, bd.has_p, bd.has_u, bd.u, ut, fv.boundary(),
                              bbody, self.rho, dt, bphis, bcoef, dirp)
        if self.open.transmissive:
            self.open.transmit(dt, ut, self.rho, bcoef)
        mo.pressure_convection(self.p, self.phi, fv.fo, fv.fn, n, fv.vol, self._pconv)
        mo.divergence(self._phis, fv.fo, fv.fn, n, fv.bc, bphis, self._div)
        cdiag, rhs = self._cdiag, self._rhs
        pr.pressure_rhs(self._mixture_eos(), fv.vol, dt, self.p, self._pconv, self._div, fv.bc,
                        dirp, bcoef, bd.p, n, cdiag, rhs)
        self.pressure.assemble(self._coef, cdiag, fv.bc[dirp], bcoef[dirp])
        t1 = time.perf_counter()
        tm["assembly"] += t1 - t0
        pnew = self.pressure.solve(rhs, self.p[:n], S.step_index, S.t)
        S.ksp_iterations = self.pressure.iterations
        tm["solve"] += time.perf_counter() - t1
        self.p[:n] = pnew
        fv.halo.update(self.p)
        # a solved pressure below the Tait limit has no density (the failure is reported
        # by check(), collectively)
        i = fk.first_not_above(pnew, self._p_limit)
        self._solve_bad = None if i < 0 else (int(i), float(pnew[i]))
        if self.open.transmissive:
            self.open.transmitted(dt, self.p, ut)
        # 4. corrections
        t0 = time.perf_counter()
        pr.corrected_fluxes(self.p, self._rho_f, fv.fo, fv.fn, fv.fdelta, body, self._phis,
                            fv.flen, dt, self._af, self.phi)
        bacc = np.empty(nb)
        pr.corrected_boundary(bd.kind, DIRICHLET, dirp, ut, fv.boundary(), bbody, bd.p,
                              self.p, self.rho, dt, bphis, bacc, self.bphi)
        mo.reconstruct(self._af, fv.fo, fv.fn, fv.fnx, fv.fny, fv.flen, fv.bc, fv.bnx, fv.bny,
                       fv.blen, bacc, self.r_minv, n, self.acc)
        unew = ut
        fk.add_scaled(unew, self.acc, dt, n)
        fv.halo.update(unew)
        S.u = unew
        tm["momentum"] += time.perf_counter() - t0
        # 5-6. phase masses with the corrected fluxes, then pressure equilibrium
        self._transport(dt)
        self._equilibrium()

    def fit_curvature(self) -> np.ndarray:
        """PLIC planes of ``alpha^n`` and the cells' curvature ``kappa`` fitted to its
        fractions (:mod:`hybrid.vof_fem.curvature`, halo rows included); returns the
        planes. Each step's capillary force calls it; before the first step
        :meth:`curvature` does, for the coupling's ghosts."""
        S, fv = self.S, self.fv
        t0 = time.perf_counter()
        plic = self._plic = S.recon(S.alpha)
        t1 = time.perf_counter()
        sptr, scells = S.curvature_stencil
        cu.fit_curvatures(S.alpha, fv.vol, fv.nvert, fv.cvx, fv.cvy, fv.cx, fv.cy, plic, sptr,
                          scells, fv.n_own, self.kappa, self.circles)
        fv.halo.update(self.kappa)
        S.timers["reconstruction"] += t1 - t0
        S.timers["curvature"] += time.perf_counter() - t1
        return plic

    def curvature(self) -> np.ndarray:
        """The cells' curvature ``kappa`` of the latest fit, fitted now
        (:meth:`fit_curvature`) if no step has fitted it yet."""
        if self._plic is None:
            self.fit_curvature()
        return self.kappa

    def _capillary(self) -> np.ndarray:
        r"""Face body accelerations with the capillary force: ``g.e_f`` plus
        ``sigma kappa_f (alpha_N - alpha_P) / (rho_f delta_f)``
        (:func:`~hybrid.vof_fem.curvature.capillary_acceleration`), entering the face
        accelerations as gravity does, so that the pressure jump and the capillary
        force are discretised at the same faces (balanced force). The curvature is
        fitted to the fractions of ``alpha^n`` (:meth:`fit_curvature`) on the PLIC
        planes the transport then uses."""
        S, fv = self.S, self.fv
        plic = self.fit_curvature()
        t1 = time.perf_counter()
        cu.capillary_acceleration(fv.fo, fv.fn, S.alpha, self.kappa, plic, self._rho_f,
                                  fv.fdelta, self.sigma, self._st)
        S.timers["curvature"] += time.perf_counter() - t1
        return np.add(self.gn, self._st, out=self._body)

    def _boundary_capillary(self) -> np.ndarray:
        r"""Boundary body accelerations with the capillary force on the coupled faces:
        ``g.n_b`` plus ``sigma kappa_c (alpha_b - alpha_c) / (rho_c delta_b)``
        (:func:`~hybrid.vof_fem.curvature.boundary_capillary_acceleration`), so that a
        jump between a mixed cell and a boundary's prescribed ``p, alpha`` (a coupled
        boundary's segment states) is balanced as at an interior face."""
        fv, bd = self.fv, self.bd
        cu.boundary_capillary_acceleration(fv.bc, self._bcoupled, bd.alpha, self.S.alpha,
                                           self.kappa, self._plic, self.rho, fv.bdelta,
                                           self.sigma, self.bgn, self._bst)
        return self._bst

    def set_boundary_mass(self, name: str, dm: np.ndarray) -> None:
        """Mass per phase ``dm`` (faces of ``name`` x phases, :meth:`BoundaryData.faces`
        order) that leaves the domain through those faces in the next step, instead of
        the mass the VoF's own boundary flux would carry: the coupling's exchange."""
        idx = self.bd.faces(name)
        dm = np.asarray(dm, dtype=float)
        if dm.shape != (len(idx), len(self.fluids)):
            raise ValueError(f"boundary mass of {name!r}: shape {dm.shape}, expected "
                             f"{(len(idx), len(self.fluids))}")
        self.bmass[idx] = dm
        self.has_bmass[idx] = True

    def _transport(self, dt: float) -> None:
        """Phase masses advanced with the corrected fluxes (see
        :mod:`hybrid.vof_fem.phase_mass`)."""
        S, fv, bd = self.S, self.fv, self.bd
        n = fv.n_own
        vflux = np.multiply(self.phi, dt, out=self._vflux)
        two = len(self.fluids) == 2
        t0 = time.perf_counter()
        if two:
            # the planes of alpha^n: already made for the curvature when there is one
            plic = S.recon(S.alpha) if not self.capillary else self._plic
            t1 = time.perf_counter()
            # faces between pure cells carry Phi dt or nothing; only those near the
            # interface are traced back and clipped (the same bits as all faces)
            k = adv.split_faces(fv.cand_ptr, fv.cand, plic, vflux, S.flux, self._near)
            faces = self._near[:k]
            ab, bb, mb = self._va[:k], self._vb[:k], self._vm[:k]
            mo.traced_face_points(faces, fv.fva, fv.fvb, fv.fa, fv.fb, self._fm, fv.fw, fv.fo,
                                  fv.fn, S.u, fv.vol, (fv.vptr, fv.vcells), dt, (ab, bb, mb))
            adv.face_fluxes_listed(faces, S.swept, ab, bb, mb, vflux, S.alpha, plic, S.flux)
            pm.donor_mass_fluxes(fv.fo, fv.fn, vflux, S.flux, self.rho_k[0], self.rho_k[1],
                                 self._g[0], self._g[1])
            S.timers["reconstruction"] += t1 - t0
        else:
            t1 = t0
            d = np.where(vflux >= 0.0, fv.fo, fv.fn)
            np.multiply(self.rho_k[0][d], vflux, out=self._g[0])
        for k in range(len(self.fluids)):
            pm.apply_face_transfer(self.mk[k], fv.fo, fv.fn, self._g[k], n)
        if len(fv.bc):
            self._boundary_mass(dt)
        self._floor()
        S.timers["advection"] += time.perf_counter() - t1

    def _boundary_mass(self, dt: float) -> None:
        """Mass through open boundary faces (outward positive): donor density and
        volume fraction; faces given :meth:`set_boundary_mass` take that mass
        (:func:`~hybrid.vof_fem.flow_kernels.boundary_masses`)."""
        S, fv, bd = self.S, self.fv, self.bd
        nb = len(fv.bc)
        given = self.has_bmass
        out = fk.boundary_masses(self.bphi, dt, fv.bc, S.alpha, bd.alpha, self.p, bd.p,
                                 bd.has_p, given, self.bmass, len(self.fluids) == 2,
                                 self._eos_table, self.mk,
                                 np.empty((nb, len(self.fluids))))
        if given.all():
            self.outflow_given += out.sum(axis=0)
        else:
            self.outflow_open += out[~given].sum(axis=0)
            self.outflow_given += out[given].sum(axis=0)

    def _floor(self) -> None:
        """Conservative repair of negative phase masses; the rest clipped, counted.

        Sweeps (each moves up to a quarter of a deficit per face from a neighbour with
        mass) run until the negative mass left is below ``FLOOR_DUST`` of the phase's
        total: a deficit next to the interface is repaired to that level, while the
        round-off dust of an absent phase (1e-19 in cells with no neighbour holding it,
        which no sweep can repair) is clipped at once. Measured on the KH box (density
        ratio 2, 160 steps): with 8 sweeps at most, a 5e-11 deficit was left at 4e-13 and
        clipped, 2.5e-13 drift in all; now below 1e-15.
        """
        fv = self.fv
        n = fv.n_own
        comm = fv.comm
        parallel = comm.size > 1
        for k in range(len(self.fluids)):
            m = self.mk[k]
            total = None
            buf = self._negbuf
            q = -1  # how many negative masses buf holds for the current m (-1: stale)
            for _ in range(FLOOR_SWEEPS):
                # the negative masses gathered in cell order: NumPy's sum over them is
                # that of m[:n][m[:n] < 0] (the same array, the same pairwise sum)
                q = fk.gather_negative(m, n, buf) if n else 0
                neg = float(-buf[:q].sum()) if n else 0.0
                neg = comm.allreduce(neg) if parallel else neg
                if neg == 0.0:
                    break
                if total is None:
                    total = float(np.abs(m[:n]).sum())
                    total = comm.allreduce(total) if parallel else total
                if neg <= FLOOR_DUST * total:
                    break
                fv.halo.update(m)
                pm.mass_floor(m, fv.nvert, fv.fo, fv.fn, n, self._mwork)
                m[:n] = self._mwork
                q = -1
            if q < 0:  # swept since the last gather
                q = fk.gather_negative(m, n, buf)
            if q:
                self.mass_clipped[k] += -float(buf[:q].sum())
                fk.clip_negative(m, n)

    def _equilibrium(self) -> None:
        """``p``, ``alpha``, ``rho_k`` of the new state from the phase masses."""
        S, fv = self.S, self.fv
        n = fv.n_own
        r0, c, g = self._eq
        two = len(self.fluids) == 2
        m1 = self.mk[1] if two else np.zeros(fv.n_ext)
        # in place: a cell's guess is read before its pressure is written
        pm.equilibrium(self.mk[0], m1, fv.vol, self.p, r0, c, g, self.pb, n,
                       self.p, S.alpha if two else self._palpha[1])
        fv.halo.update(self.p)
        if two:
            fv.halo.update(S.alpha)
        self._eos()
        self._mixture()

    # ------------------------------------------------------------ state, checks
    def snapshot(self, into: tuple | None = None) -> tuple:
        """Copies of the state :meth:`restore` puts back; written into the arrays of an
        earlier snapshot ``into`` when given (no allocation per step)."""
        cur = (self.S.u, self.p, self.phi, self.bphi, self.rho_k, self.acc, self.mk)
        if into is None:
            return tuple(a.copy() for a in cur)
        for dst, a in zip(into, cur):
            np.copyto(dst, a)
        return into

    def restore(self, state) -> None:
        u, p, phi, bphi, rho_k, acc, mk = state
        self.mk[:] = mk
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
        lo, hi = self.band
        if self._solve_bad is None and fk.flow_state_ok(self.p, self.S.u, self.rho_k,
                                                        self._eos_k[0], lo, hi, n):
            return None
        if self._solve_bad is not None:
            i, v = self._solve_bad
            k = int(np.argmax([self.pb - f.rho0 * f.c**2 / f.gamma for f in self.fluids]))
            return (f"density of {self.fluids[k].name} (negative: the pressure solve gave "
                    f"p = {v:.6g}, below the EOS limit {self._p_limit:.6g})", i, v)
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

r"""Implicit pressure equation (compressibleInterIsoFoam without energy equation).

Per owned cell ``P`` (volume ``V``), with the predicted velocity ``u~`` (no pressure
force) and the face acceleration ``a_f = g . n - (p_N - p_P) / (rho_f delta_f)``:

.. math::

    \Big(\sum_k \frac{\alpha_k \psi_k}{\rho_k}\Big)_P \frac{p_P - p_P^n}{\delta t} V
    + \sum_f \Phi_f = 0, \qquad
    \Phi_f = L_f\, n_f \cdot \overline{u~}_f + \delta t\, L_f\, a_f ,

so that the matrix is the compressibility diagonal plus the face Laplacian with
``1/a_P = dt / rho_f`` on the faces (symmetric, positive definite):

.. math::

    A_{PP} = \frac{C_P V_P}{\delta t} + \sum_f \frac{\delta t L_f}{\rho_f \delta_f},\qquad
    A_{PN} = -\frac{\delta t L_f}{\rho_f \delta_f}.

Dirichlet pressure faces add ``dt L / (rho_P delta_b)`` to the diagonal and its
``p_b`` to the right-hand side. The PETSc MPIAIJ matrix is preallocated once on the
extended cells' global numbering (owned rows, columns through a local-to-global map
over owned, ghost and periodic-image cells), refilled with ``setValuesLocalCSR`` every
step and solved with KSP (default CG + hypre BoomerAMG; options prefix ``vof_p_`` so
``-vof_p_ksp_type gmres -vof_p_pc_type gamg`` override from the command line; hypre
runs one OpenMP thread per rank, set by :func:`hybrid.runtime.configure`). The AMG
hierarchy is rebuilt every ``pc_reuse`` (20) solves: the matrix changes slowly and the
set-up dominates the solve (measured on the KH box at 128 x 256: 3.2 s -> 0.73 s for 20
solves, 5 iterations per solve either way).
Rows are assembled by the rank owning the cell, so a face on a rank boundary enters
each of its two rows exactly once (no off-process insertion).

The kernels, in the order a step calls them (:meth:`hybrid.vof_fem.flow.Flow.advance`):
:func:`face_coefficients` (the face Laplacian), :func:`predicted_boundary` (boundary
faces of the equation), :func:`pressure_rhs` (the diagonal ``C_P V_P / dt`` with ``C`` of
:func:`mixture_compressibility`, and the right-hand side), :func:`fill_values` (the CSR
values), then after the solve :func:`corrected_fluxes` and :func:`corrected_boundary`
(face accelerations and corrected fluxes). Each fused kernel does in one loop what a few
NumPy expressions did, with the same arithmetic per element in the same order, so the
results are equal bit for bit (each has its NumPy twin in
``tests/vof_fem/test_pressure.py``).

The design decisions and their measured reasons: ``docs/method/vof.md``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from hybrid.eos import compressibility
from hybrid.errors import SolverFailure
from hybrid.kernel_tuple import kernel_tuple


@njit(cache=True)
def face_coefficients(fo, fn, flen, fdelta, rho_f, dt, out):
    """``out[f] = dt L_f / (rho_f delta_f)``."""
    for f in range(fo.shape[0]):
        out[f] = dt * flen[f] / (rho_f[f] * fdelta[f])


@njit(cache=True)
def predicted_boundary(kind, dirichlet, has_p, has_u, b_u, ut, faces, bgn, rho, dt, bphis,
                       bcoef, dirp):
    r"""Boundary faces of the pressure equation. Dirichlet faces: the predicted flux
    ``L n . u_b`` (the face's ``u`` where given, else the cell's); with a pressure,
    plus ``dt L g.e`` and the coefficient ``dt L / (rho_P delta_b)`` (``dirp``);
    walls: nothing. ``faces`` is the mesh's
    :class:`~hybrid.vof_fem.faces.BoundaryFaces`."""
    bc, blen, bnx, bny, bdelta = faces
    for j in range(bc.shape[0]):
        c = bc[j]
        dirich = kind[j] == dirichlet
        dp = has_p[j] and dirich
        dirp[j] = dp
        bphis[j] = 0.0
        bcoef[j] = 0.0
        if dirich:
            if has_u[j]:
                ux, uy = b_u[j, 0], b_u[j, 1]
            else:
                ux, uy = ut[c, 0], ut[c, 1]
            bphis[j] = blen[j] * (bnx[j] * ux + bny[j] * uy)
        if dp:
            bphis[j] += dt * blen[j] * bgn[j]
            bcoef[j] = dt * blen[j] / (rho[c] * bdelta[j])


def zero_term_range(rho0: np.ndarray, c: np.ndarray, gamma: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    r"""Per fluid, a density interval ``[rho0/2, 2 rho0]`` on which
    ``psi(rho) / rho = 1 / (c^2 (rho/rho0)^(gamma-1) rho)`` is finite and far from
    overflow (checked at both ends; it is monotone in between), so that ``0 psi / rho``
    is a signed zero there; an empty interval when it is not (odd constants).
    :func:`mixture_compressibility` skips absent phases inside it."""
    k = len(rho0)
    lo, hi = np.full(k, np.inf), np.full(k, -np.inf)
    for j in range(k):
        ends = (0.5 * rho0[j], 2.0 * rho0[j])
        try:
            vals = [compressibility(r, rho0[j], c[j], gamma[j]) / r for r in ends]
        except ZeroDivisionError:  # the power underflowed to 0
            continue
        if all(np.isfinite(v) and 1e-250 < abs(v) < 1e250 for v in vals):
            lo[j], hi[j] = ends
    return lo, hi


@njit(cache=True)
def _phase_term(fr, r, rho0, c, gamma, zlo, zhi):
    r"""``fr psi(r) / r``, one phase's share of the mixture compressibility. With
    ``fr = 0`` and ``r`` in ``[zlo, zhi]`` (:func:`zero_term_range`) ``psi / r`` is
    finite, so the term is a signed zero: 0 is returned without the power, and adding
    either zero to the non-negative sum gives the same bits."""
    if fr == 0.0 and r >= zlo and r <= zhi:
        return 0.0
    return fr * compressibility(r, rho0, c, gamma) / r


@kernel_tuple
class Mixture(NamedTuple):
    """What the mixture compressibility of a cell reads: fluid 0's fraction ``alpha``,
    the phase densities ``rho_k`` (fluids x cells), the fluids' ``rho0, c, gamma``, whether
    there are ``two`` fluids, and :func:`zero_term_range`'s ``zlo, zhi``."""

    alpha: np.ndarray
    rho_k: np.ndarray
    rho0: np.ndarray
    c: np.ndarray
    gamma: np.ndarray
    two: bool
    zlo: np.ndarray
    zhi: np.ndarray


@njit(cache=True)
def _compressibility_at(mix, i):
    """``sum_k alpha_k psi_k(rho_k) / rho_k`` of cell ``i`` (see
    :func:`mixture_compressibility`)."""
    a = mix.alpha[i]
    rho_k, rho0, c, gamma, zlo, zhi = mix.rho_k, mix.rho0, mix.c, mix.gamma, mix.zlo, mix.zhi
    if mix.two:
        return (0.0 + _phase_term(a, rho_k[0, i], rho0[0], c[0], gamma[0], zlo[0], zhi[0])
                + _phase_term(1.0 - a, rho_k[1, i], rho0[1], c[1], gamma[1], zlo[1], zhi[1]))
    return 0.0 + _phase_term(1.0, rho_k[0, i], rho0[0], c[0], gamma[0], zlo[0], zhi[0])


@njit(cache=True)
def mixture_compressibility(mix, out):
    r"""``out = sum_k alpha_k psi_k(rho_k) / rho_k`` per cell (``alpha_1 = 1 - alpha``;
    one fluid: ``alpha_0 = 1``), ``psi`` of :func:`hybrid.eos.compressibility`, for the
    :class:`Mixture` ``mix`` (absent phases inside its zero-term range cost no power)."""
    for i in range(out.shape[0]):
        out[i] = _compressibility_at(mix, i)
    return out


@njit(cache=True)
def pressure_rhs(mix, vol, dt, p, pconv, div, bc, dirp, bcoef, b_p, n, cdiag, rhs):
    r"""Diagonal and right-hand side of the pressure equation on owned cells
    ``i < n``, with ``C_i`` of :func:`mixture_compressibility` (``mix`` a
    :class:`Mixture`):

    .. math:: d_i = C_i V_i / \delta t, \qquad
              b_i = d_i p_i - C_i V_i (u\cdot\nabla p)_i - (\nabla\cdot\Phi)_i

    plus, in face order, ``bcoef_j p_b,j`` on the cells of the Dirichlet-pressure
    boundary faces (``dirp``), as ``np.add.at`` added them."""
    for i in range(n):
        C = _compressibility_at(mix, i)
        cdiag[i] = C * vol[i] / dt
        rhs[i] = cdiag[i] * p[i] - C * vol[i] * pconv[i] - div[i]
    for j in range(bc.shape[0]):
        if dirp[j]:
            rhs[bc[j]] += bcoef[j] * b_p[j]


@njit(cache=True)
def fill_values(vals, diag_slot, off_o, off_n, fo, fn, coef, n_own, cdiag, bc_cell, bcoef):
    """CSR values of the pressure matrix (owned rows), from scratch."""
    vals[:] = 0.0
    for c in range(n_own):
        vals[diag_slot[c]] += cdiag[c]
    for f in range(fo.shape[0]):
        o = fo[f]
        q = fn[f]
        if o < n_own:
            vals[diag_slot[o]] += coef[f]
            vals[off_o[f]] -= coef[f]
        if q < n_own:
            vals[diag_slot[q]] += coef[f]
            vals[off_n[f]] -= coef[f]
    for k in range(bc_cell.shape[0]):
        vals[diag_slot[bc_cell[k]]] += bcoef[k]


@njit(cache=True)
def corrected_fluxes(p, rho_f, fo, fn, fdelta, gn, phis, flen, dt, af, phi):
    r"""Face accelerations ``a_f = g.e_f - (p_N - p_P) / (rho_f delta_f)`` and the
    corrected fluxes ``Phi_f = Phi~_f + dt L_f (a_f - g.e_f)``."""
    for f in range(fo.shape[0]):
        af[f] = gn[f] - (p[fn[f]] - p[fo[f]]) / (rho_f[f] * fdelta[f])
        phi[f] = phis[f] + dt * flen[f] * (af[f] - gn[f])


@njit(cache=True)
def corrected_boundary(kind, dirichlet, dirp, ut, faces, bgn, b_p, p, rho, dt, bphis, bacc,
                       bphi):
    r"""Boundary accelerations and corrected fluxes: walls stop the normal flux
    (``a = -n . u~ / dt``, no flux); Dirichlet faces with a pressure take
    ``a = g.e - (p_b - p_P) / (rho_P delta_b)`` and the flux ``Phi~ + dt L (a - g.e)``;
    those without keep the predicted flux. ``faces`` as in :func:`predicted_boundary`."""
    bc, blen, bnx, bny, bdelta = faces
    for j in range(bc.shape[0]):
        c = bc[j]
        bacc[j] = 0.0
        bphi[j] = 0.0
        if kind[j] != dirichlet:
            bacc[j] = -(bnx[j] * ut[c, 0] + bny[j] * ut[c, 1]) / dt
        elif dirp[j]:
            bacc[j] = bgn[j] - (b_p[j] - p[c]) / (rho[c] * bdelta[j])
            bphi[j] = bphis[j] + dt * blen[j] * (bacc[j] - bgn[j])
        else:
            bphi[j] = bphis[j]


class PressureSystem:
    """Matrix, vectors and KSP of the pressure equation, built once.

    Parameters
    ----------
    fv : the finite-volume mesh.
    rtol, atol : KSP tolerances (overridable with ``-vof_p_ksp_rtol`` ...).
    direct : on one rank, let PETSc use our value array (no ``setValuesLocalCSR`` per
        step: 0.18 ms of a 0.21 ms assembly at 2,400 cells); the same matrix bit for bit.
    """

    PREFIX = "vof_p_"

    def __init__(self, fv, rtol: float = 1e-10, atol: float = 1e-14,
                 ksp_type: str = "cg", pc_type: str = "hypre", pc_reuse: int = 20,
                 direct: bool = True) -> None:
        from petsc4py import PETSc

        self.PETSc = PETSc
        self.fv = fv
        n_own = fv.n_own
        comm = fv.comm
        offsets = np.concatenate([[0], np.cumsum(comm.allgather(n_own))])
        r0, r1 = int(offsets[comm.rank]), int(offsets[comm.rank + 1])
        # CSR pattern of owned rows in extended (local) column numbering
        rows: list[list[int]] = [[c] for c in range(n_own)]
        for f in range(len(fv.fo)):
            o, q = int(fv.fo[f]), int(fv.fn[f])
            if o < n_own:
                rows[o].append(q)
            if q < n_own:
                rows[q].append(o)
        indptr = [0]
        cols: list[int] = []
        where: dict[tuple[int, int], int] = {}
        for c, r in enumerate(rows):
            for col in sorted(set(r)):
                where[(c, col)] = len(cols)
                cols.append(col)
            indptr.append(len(cols))
        self.indptr = np.array(indptr, dtype=PETSc.IntType)
        self.cols = np.array(cols, dtype=PETSc.IntType)
        self.vals = np.zeros(len(cols))
        self.diag_slot = np.array([where[(c, c)] for c in range(n_own)], dtype=np.int64)
        self.off_o = np.array([where.get((int(o), int(q)), -1) for o, q in zip(fv.fo, fv.fn)],
                              dtype=np.int64)
        self.off_n = np.array([where.get((int(q), int(o)), -1) for o, q in zip(fv.fo, fv.fn)],
                              dtype=np.int64)
        gcols = fv.gid[self.cols]
        #: one rank, each row's columns distinct cells: the matrix is built on arrays of
        #: ours (MatCreateSeqAIJWithArrays, no copy) and fill_values writes straight into
        #: its values (see assemble)
        self.direct = direct and comm.size == 1 and self._direct_pattern(gcols)
        if self.direct:
            A = PETSc.Mat().createAIJWithArrays((n_own, n_own),
                                                (self._p_indptr, self._p_cols, self._p_vals),
                                                comm=comm)
        else:
            diag = (gcols >= r0) & (gcols < r1)
            d_nnz = np.add.reduceat(diag.astype(np.int64), self.indptr[:-1]) if n_own else []
            o_nnz = np.diff(self.indptr) - d_nnz if n_own else []
            A = PETSc.Mat().createAIJ(((n_own, PETSc.DECIDE), (n_own, PETSc.DECIDE)),
                                      nnz=(np.asarray(d_nnz, dtype=PETSc.IntType),
                                           np.asarray(o_nnz, dtype=PETSc.IntType)),
                                      comm=comm)
            lgmap = PETSc.LGMap().create(fv.gid.astype(PETSc.IntType), comm=comm)
            A.setLGMap(lgmap, lgmap)
        A.setOption(PETSc.Mat.Option.NEW_NONZERO_ALLOCATION_ERR, True)
        A.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        self.A = A
        self.b = A.createVecLeft()
        self.x = A.createVecRight()
        ksp = PETSc.KSP().create(comm)
        ksp.setOptionsPrefix(self.PREFIX)
        ksp.setOperators(A)
        ksp.setType(ksp_type)
        pc = ksp.getPC()
        try:
            pc.setType(pc_type)
            if pc_type == "hypre":
                pc.setHYPREType("boomeramg")
        except PETSc.Error:  # hypre missing: algebraic multigrid of PETSc
            pc.setType("gamg")
        ksp.setTolerances(rtol=rtol, atol=atol, max_it=2000)
        ksp.setInitialGuessNonzero(True)
        ksp.setFromOptions()
        self.ksp = ksp
        self.iterations = 0
        self.last_iterations = 0
        self.pc_reuse = max(1, int(pc_reuse))
        self.solves = 0
        #: solve count at which the preconditioner is next set up (then every pc_reuse)
        self.next_setup = 0

    def _direct_pattern(self, gcols: np.ndarray) -> bool:
        """PETSc's CSR of the owned rows (global columns ascending per row) and the
        diagonal and face slots in it; False when a row holds one global column twice
        (a periodic image next to its own cell: PETSc would add the two entries)."""
        PETSc = self.PETSc
        n = len(self.indptr) - 1
        to_petsc = np.empty(len(gcols), dtype=np.int64)
        for c in range(n):
            a, b = int(self.indptr[c]), int(self.indptr[c + 1])
            g = gcols[a:b]
            if len(np.unique(g)) != len(g):
                return False
            to_petsc[a + np.argsort(g, kind="stable")] = a + np.arange(b - a)
        self._p_indptr = self.indptr.copy()
        self._p_cols = np.empty_like(self.cols)
        self._p_cols[to_petsc] = gcols
        self._p_vals = np.zeros(len(gcols))
        # the same sums into the same slots, renumbered (fill_values starts every slot at
        # +0.0, as PETSc's ADD_VALUES into a zeroed matrix does: the values are equal)
        self.diag_slot = to_petsc[self.diag_slot]
        self.off_o = np.where(self.off_o >= 0, to_petsc[np.maximum(self.off_o, 0)], -1)
        self.off_n = np.where(self.off_n >= 0, to_petsc[np.maximum(self.off_n, 0)], -1)
        self.vals = self._p_vals
        return True

    def rebuild_next(self) -> None:
        """Set the preconditioner up afresh at the next solve. Called when a checkpoint is
        written: a resumed run has no AMG hierarchy to reuse, so the uninterrupted run
        rebuilds at the same solve, and both continue bitwise alike."""
        self.next_setup = self.solves

    def assemble(self, coef, cdiag, bc_cell, bcoef) -> None:
        """Refill the matrix with face coefficients and the diagonal terms."""
        fv = self.fv
        fill_values(self.vals, self.diag_slot, self.off_o, self.off_n, fv.fo, fv.fn, coef,
                    fv.n_own, cdiag, bc_cell, bcoef)
        A = self.A
        if not self.direct:
            A.zeroEntries()
            A.setValuesLocalCSR(self.indptr, self.cols, self.vals,
                                addv=self.PETSc.InsertMode.ADD_VALUES)
        # direct: the values are already in place; assembly marks the operator changed
        # (its state), so the preconditioner set-up sees the new values
        A.assemble()

    def solve(self, rhs: np.ndarray, guess: np.ndarray, step: int, t: float) -> np.ndarray:
        """Solve ``A p = rhs`` (owned rows) from ``guess``; raise on KSP divergence.

        ``step``, ``t``: completed steps and time at the start of the failing step.
        """
        self.b.array[:] = rhs
        self.x.array[:] = guess
        # rebuild the preconditioner every pc_reuse solves (the matrix changes slowly)
        setup = self.solves >= self.next_setup
        if setup:
            self.next_setup = self.solves + self.pc_reuse
        self.ksp.getPC().setReusePreconditioner(not setup)
        self.solves += 1
        self.ksp.solve(self.b, self.x)
        reason = self.ksp.getConvergedReason()
        its = self.ksp.getIterationNumber()
        self.last_iterations = its
        self.iterations += its
        if reason < 0:
            raise SolverFailure(
                f"VoF step {step + 1} (from t = {t:.6g}): pressure KSP diverged with reason "
                f"{reason} ({_reason_name(self.PETSc, reason)}) after {its} iterations, "
                f"residual {self.ksp.getResidualNorm():.3e}", step=step, t=t)
        return self.x.array.copy()


def _reason_name(PETSc, reason: int) -> str:
    for name in dir(PETSc.KSP.ConvergedReason):
        if not name.startswith("_") and getattr(PETSc.KSP.ConvergedReason, name) == reason:
            return name
    return "unknown"

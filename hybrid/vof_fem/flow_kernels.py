"""Fused per-cell and per-face passes of the pressure-coupled step (:mod:`flow`).

Each kernel does in one loop what a few NumPy expressions did, with the same
arithmetic per element in the same order, so the results are equal bit for bit (each
has its NumPy twin in ``tests/vof_fem/test_flow_kernels.py``). The powers stay where
they were computed before: NumPy's ``**`` and numba's ``pow`` differ in the last bit
for about one value in five on this machine, so a pass that used NumPy's power is not
moved here.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hybrid.eos import compressibility, density


@njit(cache=True)
def _phase_term(fr, r, rho0, c, gamma, zlo, zhi):
    r"""``fr psi(r) / r``, one phase's share of the mixture compressibility. With
    ``fr = 0`` and ``r`` in ``[zlo, zhi]`` (:func:`zero_term_range`) ``psi / r`` is
    finite, so the term is a signed zero: 0 is returned without the power, and adding
    either zero to the non-negative sum gives the same bits."""
    if fr == 0.0 and r >= zlo and r <= zhi:
        return 0.0
    return fr * compressibility(r, rho0, c, gamma) / r


@njit(cache=True)
def _compressibility_at(alpha, rho_k, rho0, c, gamma, two, zlo, zhi, i):
    """``sum_k alpha_k psi_k(rho_k) / rho_k`` of cell ``i`` (see
    :func:`mixture_compressibility`)."""
    a = alpha[i]
    if two:
        return (0.0 + _phase_term(a, rho_k[0, i], rho0[0], c[0], gamma[0], zlo[0], zhi[0])
                + _phase_term(1.0 - a, rho_k[1, i], rho0[1], c[1], gamma[1], zlo[1], zhi[1]))
    return 0.0 + _phase_term(1.0, rho_k[0, i], rho0[0], c[0], gamma[0], zlo[0], zhi[0])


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
def mixture_compressibility(alpha, rho_k, rho0, c, gamma, two, zlo, zhi, out):
    r"""``out = sum_k alpha_k psi_k(rho_k) / rho_k`` per cell (``alpha_1 = 1 - alpha``;
    one fluid: ``alpha_0 = 1``), ``psi`` of :func:`hybrid.eos.compressibility`;
    ``zlo, zhi`` of :func:`zero_term_range` (absent phases there cost no power)."""
    for i in range(out.shape[0]):
        out[i] = _compressibility_at(alpha, rho_k, rho0, c, gamma, two, zlo, zhi, i)
    return out


@njit(cache=True)
def pressure_rhs(alpha, rho_k, rho0, c, gamma, two, zlo, zhi, vol, dt, p, pconv, div, bc,
                 dirp, bcoef, b_p, n, cdiag, rhs):
    r"""Diagonal and right-hand side of the pressure equation on owned cells
    ``i < n``, with ``C_i`` of :func:`mixture_compressibility`:

    .. math:: d_i = C_i V_i / \delta t, \qquad
              b_i = d_i p_i - C_i V_i (u\cdot\nabla p)_i - (\nabla\cdot\Phi)_i

    plus, in face order, ``bcoef_j p_b,j`` on the cells of the Dirichlet-pressure
    boundary faces (``dirp``), as ``np.add.at`` added them."""
    for i in range(n):
        C = _compressibility_at(alpha, rho_k, rho0, c, gamma, two, zlo, zhi, i)
        cdiag[i] = C * vol[i] / dt
        rhs[i] = cdiag[i] * p[i] - C * vol[i] * pconv[i] - div[i]
    for j in range(bc.shape[0]):
        if dirp[j]:
            rhs[bc[j]] += bcoef[j] * b_p[j]


@njit(cache=True)
def heun_stage(u, a, b, h, n, out):
    """``out[:n] = u[:n] + h (a + b)`` (rows of ``a, b`` are the owned cells), the halo
    rows of ``u`` copied (the predictor's stage velocities)."""
    for i in range(n):
        for k in range(u.shape[1]):
            out[i, k] = u[i, k] + h * (a[i, k] + b[i, k])
    for i in range(n, u.shape[0]):
        for k in range(u.shape[1]):
            out[i, k] = u[i, k]
    return out


@njit(cache=True)
def add_scaled(x, y, h, n):
    """``x[:n] += h y`` (``x[i] = x[i] + h y[i]``)."""
    for i in range(n):
        for k in range(x.shape[1]):
            x[i, k] = x[i, k] + h * y[i, k]


@njit(cache=True)
def boundary_velocities(has_u, b_u, u, bc, dirichlet, bu, buv):
    """Boundary-face velocities of the momentum terms: ``bu`` the face's ``u`` where
    given, else its cell's; ``buv`` that on Dirichlet faces, 0 on walls."""
    for j in range(bc.shape[0]):
        for k in range(2):
            v = b_u[j, k] if has_u[j] else u[bc[j], k]
            bu[j, k] = v
            buv[j, k] = v if dirichlet[j] else 0.0


@njit(cache=True)
def corrected_fluxes(p, rho_f, fo, fn, fdelta, gn, phis, flen, dt, af, phi):
    r"""Face accelerations ``a_f = g.e_f - (p_N - p_P) / (rho_f delta_f)`` and the
    corrected fluxes ``Phi_f = Phi~_f + dt L_f (a_f - g.e_f)``."""
    for f in range(fo.shape[0]):
        af[f] = gn[f] - (p[fn[f]] - p[fo[f]]) / (rho_f[f] * fdelta[f])
        phi[f] = phis[f] + dt * flen[f] * (af[f] - gn[f])


@njit(cache=True)
def first_not_above(x, limit):
    """Index of the first ``x[i]`` not above ``limit`` (NaN included), or -1."""
    for i in range(x.shape[0]):
        if not x[i] > limit:
            return i
    return -1


@njit(cache=True)
def eos_base(p, pb, gamma, k, out):
    r"""``out = (p - p_b) gamma / k + 1`` (``k = rho0 c^2``), NaN where it is not
    positive: the base of the Tait density ``rho0 out^(1/gamma)``, whose power stays
    NumPy's (see the module docstring)."""
    for i in range(p.shape[0]):
        v = (p[i] - pb) * gamma / k + 1.0
        out[i] = v if v > 0.0 else np.nan
    return out


@njit(cache=True)
def mixture(a, x0, x1, out):
    """``out = a x0 + (1 - a) x1`` per cell."""
    for i in range(out.shape[0]):
        out[i] = a[i] * x0[i] + (1.0 - a[i]) * x1[i]
    return out


@njit(cache=True)
def courant_max(phi, fo, fn, bc, bphi, vol, n, s_o, s_n, s_b):
    r"""``max_c (1/2) sum_f |Phi_f| / V_c`` over owned cells ``c < n``: the sums over the
    faces a cell owns, over those it neighbours and over its boundary faces taken
    separately and then added (as three ``np.bincount`` and two ``+`` did); NaN if any
    cell's value is NaN. ``s_o, s_n, s_b``: (n,) work arrays."""
    for c in range(n):
        s_o[c] = 0.0
        s_n[c] = 0.0
        s_b[c] = 0.0
    for f in range(fo.shape[0]):
        a = abs(phi[f])
        if fo[f] < n:
            s_o[fo[f]] += a
        if fn[f] < n:
            s_n[fn[f]] += a
    nb = bc.shape[0]
    for j in range(nb):
        s_b[bc[j]] += abs(bphi[j])
    m = -np.inf
    for c in range(n):
        s = s_o[c] + s_n[c]
        if nb:
            s = s + s_b[c]
        v = 0.5 * s / vol[c]
        if v != v:
            return v
        if v > m:
            m = v
    return m


@njit(cache=True)
def flow_state_ok(p, u, rho_k, rho0, lo, hi, n):
    """True when the owned cells' ``p``, ``u`` and ``rho_k`` are finite and every
    ``rho_k / rho0_k`` lies in ``[lo, hi]``: what :meth:`Flow.check` tests, without
    locating a failure (it does that when this returns False)."""
    for i in range(n):
        if not (np.isfinite(p[i]) and np.isfinite(u[i, 0]) and np.isfinite(u[i, 1])):
            return False
    for k in range(rho_k.shape[0]):
        for i in range(n):
            r = rho_k[k, i]
            if not np.isfinite(r):
                return False
            rel = r / rho0[k]
            if rel < lo or rel > hi:
                return False
    return True


@njit(cache=True)
def alpha_ok(a, n, tol):
    """True when ``alpha`` of the owned cells is finite and in ``[-tol, 1 + tol]``."""
    for i in range(n):
        v = a[i]
        if not np.isfinite(v) or v < -tol or v > 1.0 + tol:
            return False
    return True


@njit(cache=True)
def boundary_masses(bphi, dt, bc, alpha, b_alpha, p, b_p, b_has_p, given, b_mass, two,
                    rho0, c, gamma, pb, mk, out):
    r"""Mass per phase through the boundary faces in one step (outward positive),
    ``out[j, k]``, subtracted from the cells' phase masses ``mk[k]`` in face order:

    .. math:: \Delta m_{j,k} = \alpha_{k,j}\, \rho_k(p_j)\, \Phi_j\, \delta t

    with inflow (``Phi < 0``) taking the face's ``alpha`` and, where ``b_has_p``, its
    ``p``; outflow the cell's (``rho_k`` by :func:`hybrid.eos.density`). Faces with
    ``given[j]`` take ``b_mass[j]`` instead."""
    K = mk.shape[0]
    for j in range(bc.shape[0]):
        bv = bphi[j] * dt
        cell = bc[j]
        inflow = bv < 0.0
        a = b_alpha[j] if inflow else alpha[cell]
        pj = b_p[j] if (inflow and b_has_p[j]) else p[cell]
        for k in range(K):
            if given[j]:
                out[j, k] = b_mass[j, k]
            else:
                if two:
                    fr = a if k == 0 else 1.0 - a
                else:
                    fr = 1.0
                out[j, k] = fr * density(pj, rho0[k], c[k], gamma[k], pb) * bv
    for k in range(K):
        for j in range(bc.shape[0]):
            mk[k, bc[j]] -= out[j, k]
    return out


@njit(cache=True)
def predicted_boundary(kind, dirichlet, has_p, has_u, b_u, ut, bc, blen, bnx, bny, bgn, rho,
                       bdelta, dt, bphis, bcoef, dirp):
    r"""Boundary faces of the pressure equation. Dirichlet faces: the predicted flux
    ``L n . u_b`` (the face's ``u`` where given, else the cell's); with a pressure,
    plus ``dt L g.e`` and the coefficient ``dt L / (rho_P delta_b)`` (``dirp``);
    walls: nothing."""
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


@njit(cache=True)
def corrected_boundary(kind, dirichlet, dirp, ut, bc, blen, bnx, bny, bgn, b_p, p, rho, bdelta,
                       dt, bphis, bacc, bphi):
    r"""Boundary accelerations and corrected fluxes: walls stop the normal flux
    (``a = -n . u~ / dt``, no flux); Dirichlet faces with a pressure take
    ``a = g.e - (p_b - p_P) / (rho_P delta_b)`` and the flux ``Phi~ + dt L (a - g.e)``;
    those without keep the predicted flux."""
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


@njit(cache=True)
def gather_negative(m, n, out):
    """The negative values of ``m[:n]`` into ``out`` in index order (``m[:n][m[:n] <
    0]``); returns how many."""
    k = 0
    for i in range(n):
        if m[i] < 0.0:
            out[k] = m[i]
            k += 1
    return k


@njit(cache=True)
def clip_negative(m, n):
    """``m[:n][m[:n] < 0] = 0``."""
    for i in range(n):
        if m[i] < 0.0:
            m[i] = 0.0

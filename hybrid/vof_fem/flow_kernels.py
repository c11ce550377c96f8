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
def mixture_compressibility(alpha, rho_k, rho0, c, gamma, two, out):
    r"""``out = sum_k alpha_k psi_k(rho_k) / rho_k`` per cell (``alpha_1 = 1 - alpha``;
    one fluid: ``alpha_0 = 1``), ``psi`` of :func:`hybrid.eos.compressibility`."""
    K = rho_k.shape[0]
    for i in range(out.shape[0]):
        acc = 0.0
        for k in range(K):
            if two:
                fr = alpha[i] if k == 0 else 1.0 - alpha[i]
            else:
                fr = 1.0
            r = rho_k[k, i]
            acc += fr * compressibility(r, rho0[k], c[k], gamma[k]) / r
        out[i] = acc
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

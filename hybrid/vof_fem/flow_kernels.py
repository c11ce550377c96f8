"""Fused per-cell and per-face passes of the pressure-coupled step (:mod:`flow`); those
of the pressure equation are in :mod:`hybrid.vof_fem.pressure`.

Each kernel does in one loop what a few NumPy expressions did, with the same
arithmetic per element in the same order, so the results are equal bit for bit (each
has its NumPy twin in ``tests/vof_fem/test_flow_kernels.py``). The powers stay where
they were computed before: NumPy's ``**`` and numba's ``pow`` differ in the last bit
for about one value in five on this machine, so a pass that used NumPy's power is not
moved here.

The design decisions and their measured reasons: ``docs/method/vof.md``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hybrid.eos import density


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
def boundary_masses(bphi, dt, bc, alpha, b_alpha, p, b_p, b_has_p, given, b_mass, two, eos,
                    mk, out):
    r"""Mass per phase through the boundary faces in one step (outward positive),
    ``out[j, k]``, subtracted from the cells' phase masses ``mk[k]`` in face order:

    .. math:: \Delta m_{j,k} = \alpha_{k,j}\, \rho_k(p_j)\, \Phi_j\, \delta t

    with inflow (``Phi < 0``) taking the face's ``alpha`` and, where ``b_has_p``, its
    ``p``; outflow the cell's (``rho_k`` by :func:`hybrid.eos.density` with the
    :class:`~hybrid.eos.EosTable` ``eos``). Faces with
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
                out[j, k] = fr * density(pj, eos.rho0[k], eos.c[k], eos.gamma[k], eos.p_b) * bv
    for k in range(K):
        for j in range(bc.shape[0]):
            mk[k, bc[j]] -= out[j, k]
    return out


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

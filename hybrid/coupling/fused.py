"""Fused per-step passes of the coupled stepper (:mod:`hybrid.coupling.stepper`).

Each kernel does in one loop what several NumPy calls did, with the same arithmetic per
element in the same order (their NumPy twins are in ``tests/coupling/test_fused.py``,
compared bit for bit): at the coupling's sizes (hundreds of ghosts and segments) the
cost of a step's coupling was the number of NumPy calls, not the arithmetic.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hybrid.eos import density, pressure


@njit(cache=True)
def ghost_fluid_density(p, alpha, rho0_f, c_f, gamma_f, p_b, fl_out, rho_out):
    """Per ghost: its fluid, the first largest ``alpha`` (``np.argmax``; a NaN counts as
    the largest), and its density ``rho_f(p)`` by that fluid's EOS."""
    F = alpha.shape[1]
    for g in range(p.shape[0]):
        best = 0
        for k in range(1, F):
            a = alpha[g, best]
            if a != a:
                break
            b = alpha[g, k]
            if b > a or b != b:
                best = k
        fl_out[g] = best
        rho_out[g] = density(p[g], rho0_f[best], c_f[best], gamma_f[best], p_b)
    return fl_out, rho_out


@njit(cache=True)
def set_ghost_rows(rows, gi, u_g, fl_g, rho_g, area, u, fluid, rho, m):
    """Ghost particle rows ``rows[j]`` take ghost ``gi[j]``'s ``u``, fluid and density,
    and the mass ``rho area`` (``P.u[rows] = u_g[gi]``, ..., ``P.m[rows] = P.rho[rows]
    area``)."""
    for j in range(rows.shape[0]):
        i = rows[j]
        g = gi[j]
        u[i, 0] = u_g[g, 0]
        u[i, 1] = u_g[g, 1]
        fluid[i] = fl_g[g]
        rho[i] = rho_g[g]
        m[i] = rho[i] * area


@njit(cache=True)
def segment_densities(p_s, rho0_f, c_f, gamma_f, p_b, out):
    """``out[s, k] = rho_k(p_s)`` by each fluid's EOS (:func:`hybrid.eos.density`; the
    columns ``np.column_stack`` of its array calls made)."""
    for s in range(p_s.shape[0]):
        for k in range(out.shape[1]):
            out[s, k] = density(p_s[s], rho0_f[k], c_f[k], gamma_f[k], p_b)
    return out


@njit(cache=True)
def refresh_fluid_rows(n, first, sel, rho, m, p, V, fluid, kind, rho0_f, c_f, gamma_f, p_b):
    """After the exchange: ``V_i = m_i / rho_i`` for every particle ``i < n`` of kind
    ``sel``, and ``p_i = p(rho_i)`` for those at ``i >= first`` only (rows appended by
    the exchange; below ``first`` no density changed since the SPH's own final EOS
    pass, so their ``p`` is already that value). ``first = 0`` is the full pass
    (:func:`hybrid.sph.state.eos_pass_kind`)."""
    for i in range(n):
        if kind[i] != sel:
            continue
        f = fluid[i]
        if i >= first:
            p[i] = pressure(rho[i], rho0_f[f], c_f[f], gamma_f[f], p_b)
        V[i] = m[i] / rho[i]


@njit(cache=True)
def facet_data(seg_facet, per_facet, p_s, u_s, a_s, dm_s, pf, uf, af, dm):
    """Per facet: the mean ``p, u, alpha`` of its segments and the sum of their
    ``Delta m`` (sums in segment order from 0, as ``np.bincount`` and ``np.add.at``)."""
    nf = pf.shape[0]
    F = a_s.shape[1]
    for j in range(nf):
        pf[j] = 0.0
        for a in range(2):
            uf[j, a] = 0.0
        for k in range(F):
            af[j, k] = 0.0
            dm[j, k] = 0.0
    for s in range(seg_facet.shape[0]):
        j = seg_facet[s]
        pf[j] += p_s[s]
        for a in range(2):
            uf[j, a] += u_s[s, a]
        for k in range(F):
            af[j, k] += a_s[s, k]
            dm[j, k] += dm_s[s, k]
    for j in range(nf):
        w = per_facet[j]
        pf[j] = pf[j] / w
        for a in range(2):
            uf[j, a] = uf[j, a] / w
        for k in range(F):
            af[j, k] = af[j, k] / w
    return pf, uf, af, dm

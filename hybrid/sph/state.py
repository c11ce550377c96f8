"""Per-particle passes: EOS (seed eq. (4), :mod:`hybrid.eos`), volumes, the two stage
updates and the stability check. All O(N), no neighbours.

The stage updates are fused with the EOS and the reductions the step needs (largest
displacement since the neighbour list was built, largest signal speed and
acceleration, count of bad particles), so a step launches few parallel loops.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from hybrid.eos import pressure
from hybrid.kernel_tuple import kernel_tuple
from hybrid.sph.neighbours import min_image
from hybrid.sph.particles import DEACTIVATED, FLUID


@kernel_tuple
class StepStart(NamedTuple):
    """The state ``y^n`` a step starts from (per particle)."""

    x: np.ndarray
    u: np.ndarray
    rho: np.ndarray


@kernel_tuple
class Rates(NamedTuple):
    """``f(y)`` of one stage: ``drho/dt``, ``du/dt`` and the shifting velocity ``du``."""

    drho: np.ndarray
    du: np.ndarray
    ds: np.ndarray


@njit(cache=True, parallel=True)
def eos_pass(n, rho, m, p, V, fluid, kind, eos):
    """``p_i = p(rho_i)`` by the Tait law of the particle's fluid and ``V_i = m_i/rho_i``."""
    for i in prange(n):
        if kind[i] == DEACTIVATED:
            continue
        f = fluid[i]
        p[i] = pressure(rho[i], eos.rho0[f], eos.c[f], eos.gamma[f], eos.p_b)
        V[i] = m[i] / rho[i]


@njit(cache=True)
def eos_pass_kind(n, sel, rho, m, p, V, fluid, kind, eos):
    """:func:`eos_pass` for the particles of kind ``sel`` only (ghost states set from
    outside between steps)."""
    for i in range(n):
        if kind[i] != sel:
            continue
        f = fluid[i]
        p[i] = pressure(rho[i], eos.rho0[f], eos.c[f], eos.gamma[f], eos.p_b)
        V[i] = m[i] / rho[i]


@njit(cache=True, inline="always")
def _wrap(v, lo, length):
    """Wrap ``v`` into ``[lo, lo + length)`` on a periodic axis (``length > 0``)."""
    if length > 0.0:
        if v < lo:
            return v + length
        if v >= lo + length:
            return v - length
    return v


@njit(cache=True, inline="always")
def _finish(i, x, u, rho, m, p, V, fluid, xref, box, eos, band):
    """EOS and volume of particle ``i``; returns (displacement^2, bad flag)."""
    f = fluid[i]
    r = rho[i]
    p[i] = pressure(r, eos.rho0[f], eos.c[f], eos.gamma[f], eos.p_b)
    V[i] = m[i] / r
    dx = min_image(x[i, 0] - xref[i, 0], box[0], 0.5 * box[0])
    dy = min_image(x[i, 1] - xref[i, 1], box[1], 0.5 * box[1])
    q = r / eos.rho0[f]
    ok = (np.isfinite(x[i, 0]) and np.isfinite(x[i, 1]) and np.isfinite(u[i, 0])
          and np.isfinite(u[i, 1]) and np.isfinite(r) and q >= band[0] and q <= band[1])
    return dx * dx + dy * dy, 0 if ok else 1


@njit(cache=True, parallel=True)
def predict(n, dt, y0, k1, parts, lo, period, xref, box, eos, band):
    """Stage 1 (Euler predictor) ``y* = y0 + dt f(y0)``, positions moving with ``u + du``,
    then EOS and volume of the new state.

    ``y0`` is a :class:`StepStart`, ``k1`` the :class:`Rates` ``f(y0)``, ``parts`` the
    :class:`~hybrid.sph.particles.ParticleArrays` written (``x, u, rho, p, V``), ``eos`` an
    :class:`~hybrid.eos.EosTable`, ``band`` the allowed ``(lo, hi)`` of ``rho/rho0``.
    ``period`` holds the period per axis (0: not periodic), ``box`` the same with
    ``inf`` for non-periodic axes (minimum image). Returns the largest squared
    displacement from ``xref`` and the number of bad particles.
    """
    kind = parts.kind
    fluid = parts.fluid
    x = parts.x
    u = parts.u
    rho = parts.rho
    m = parts.m
    p = parts.p
    V = parts.V
    x0 = y0.x
    u0 = y0.u
    rho0 = y0.rho
    du = k1.du
    drho = k1.drho
    ds = k1.ds
    d2 = 0.0
    bad = 0
    for i in prange(n):
        if kind[i] != FLUID:
            continue
        x[i, 0] = _wrap(x0[i, 0] + dt * (u0[i, 0] + ds[i, 0]), lo[0], period[0])
        x[i, 1] = _wrap(x0[i, 1] + dt * (u0[i, 1] + ds[i, 1]), lo[1], period[1])
        u[i, 0] = u0[i, 0] + dt * du[i, 0]
        u[i, 1] = u0[i, 1] + dt * du[i, 1]
        rho[i] = rho0[i] + dt * drho[i]
        e, b = _finish(i, x, u, rho, m, p, V, fluid, xref, box, eos, band)
        d2 = max(d2, e)
        bad += b
    return d2, bad


@njit(cache=True, parallel=True)
def correct(n, dt, y0, k1, k2, parts, lo, period, xref, box, eos, band):
    """Stage 2 (Heun / SSP-RK2) ``y = y0 + dt/2 (f(y0) + f(y*))``, then EOS and volume;
    ``k1 = f(y0)``, ``k2 = f(y*)`` (:class:`Rates`), the rest as in :func:`predict`.

    On entry ``u`` holds the stage-1 velocity ``u*`` (transport velocity ``u* + du*``);
    it is overwritten. Returns ``(max displacement^2, bad count, max signal speed
    c_i + |u_i + du_i|, max |du_i/dt|)`` for the neighbour list, the check and the
    next step's limits.
    """
    kind = parts.kind
    fluid = parts.fluid
    x = parts.x
    u = parts.u
    rho = parts.rho
    m = parts.m
    p = parts.p
    V = parts.V
    x0 = y0.x
    u0 = y0.u
    rho0 = y0.rho
    du1 = k1.du
    drho1 = k1.drho
    ds1 = k1.ds
    du = k2.du
    drho = k2.drho
    ds = k2.ds
    h = 0.5 * dt
    d2 = 0.0
    bad = 0
    vmax = 0.0
    amax = 0.0
    for i in prange(n):
        if kind[i] != FLUID:
            continue
        vx = u0[i, 0] + ds1[i, 0] + u[i, 0] + ds[i, 0]
        vy = u0[i, 1] + ds1[i, 1] + u[i, 1] + ds[i, 1]
        x[i, 0] = _wrap(x0[i, 0] + h * vx, lo[0], period[0])
        x[i, 1] = _wrap(x0[i, 1] + h * vy, lo[1], period[1])
        u[i, 0] = u0[i, 0] + h * (du1[i, 0] + du[i, 0])
        u[i, 1] = u0[i, 1] + h * (du1[i, 1] + du[i, 1])
        rho[i] = rho0[i] + h * (drho1[i] + drho[i])
        e, b = _finish(i, x, u, rho, m, p, V, fluid, xref, box, eos, band)
        d2 = max(d2, e)
        bad += b
        f = fluid[i]
        c = eos.c[f] * (rho[i] / eos.rho0[f]) ** (0.5 * (eos.gamma[f] - 1.0))
        wx = u[i, 0] + ds[i, 0]
        wy = u[i, 1] + ds[i, 1]
        vmax = max(vmax, c + math.sqrt(wx * wx + wy * wy))
        amax = max(amax, math.sqrt(du[i, 0] * du[i, 0] + du[i, 1] * du[i, 1]))
    return d2, bad, vmax, amax


@njit(cache=True)
def check(n, kind, fluid, x, u, rho, rho0_f, band_lo, band_hi):
    """First bad fluid particle: returns ``(index, code)``, ``(-1, 0)`` when all good.

    Codes: 1 non-finite position, 2 non-finite velocity, 3 non-finite density,
    4 density ratio ``rho/rho0`` outside ``[band_lo, band_hi]``.
    """
    for i in range(n):
        if kind[i] != FLUID:
            continue
        if not (np.isfinite(x[i, 0]) and np.isfinite(x[i, 1])):
            return i, 1
        if not (np.isfinite(u[i, 0]) and np.isfinite(u[i, 1])):
            return i, 2
        r = rho[i]
        if not np.isfinite(r):
            return i, 3
        q = r / rho0_f[fluid[i]]
        if not (q >= band_lo and q <= band_hi):
            return i, 4
    return -1, 0


@njit(cache=True, parallel=True)
def max_speed_terms(n, kind, fluid, u, ds, du, rho, eos):
    """``max(c(rho_i) + |u_i + du_i|)`` and ``max |a_i|`` over fluid particles."""
    vmax = 0.0
    amax = 0.0
    for i in prange(n):
        if kind[i] != FLUID:
            continue
        f = fluid[i]
        c = eos.c[f] * (rho[i] / eos.rho0[f]) ** (0.5 * (eos.gamma[f] - 1.0))
        vx = u[i, 0] + ds[i, 0]
        vy = u[i, 1] + ds[i, 1]
        v = c + math.sqrt(vx * vx + vy * vy)
        vmax = max(vmax, v)
        a = math.sqrt(du[i, 0] * du[i, 0] + du[i, 1] * du[i, 1])
        amax = max(amax, a)
    return vmax, amax

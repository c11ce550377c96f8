"""Per-particle passes of a stage: EOS (seed eq. (4), :mod:`hybrid.eos`), volumes,
the two-stage updates and the stability check. All O(N), no neighbours."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from hybrid.eos import pressure
from hybrid.sph.particles import DEACTIVATED, FLUID


@njit(cache=True, parallel=True)
def eos_pass(n, rho, m, p, V, fluid, kind, rho0_f, c_f, gamma_f, p_b):
    """``p_i = p(rho_i)`` by the Tait law of the particle's fluid and ``V_i = m_i/rho_i``."""
    for i in prange(n):
        if kind[i] == DEACTIVATED:
            continue
        f = fluid[i]
        p[i] = pressure(rho[i], rho0_f[f], c_f[f], gamma_f[f], p_b)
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


@njit(cache=True, parallel=True)
def predict(n, kind, dt, x0, u0, rho0, du, drho, ds, x, u, rho, lo, box):
    """Stage 1 (Euler predictor): ``y* = y0 + dt f(y0)``; positions move with ``u + du``.

    ``box`` holds the period of each axis (0 on non-periodic axes).
    """
    for i in prange(n):
        if kind[i] != FLUID:
            continue
        x[i, 0] = _wrap(x0[i, 0] + dt * (u0[i, 0] + ds[i, 0]), lo[0], box[0])
        x[i, 1] = _wrap(x0[i, 1] + dt * (u0[i, 1] + ds[i, 1]), lo[1], box[1])
        u[i, 0] = u0[i, 0] + dt * du[i, 0]
        u[i, 1] = u0[i, 1] + dt * du[i, 1]
        rho[i] = rho0[i] + dt * drho[i]


@njit(cache=True, parallel=True)
def correct(n, kind, dt, x0, u0, rho0, du1, drho1, ds1, du, drho, ds, x, u, rho, lo, box):
    """Stage 2 (Heun / SSP-RK2): ``y = y0 + dt/2 (f(y0) + f(y*))``.

    On entry ``u`` holds the stage-1 velocity ``u*`` (transport velocity ``u* + du*``);
    it is overwritten with the new velocity. ``box`` holds the period of each axis
    (0 on non-periodic axes).
    """
    h = 0.5 * dt
    for i in prange(n):
        if kind[i] != FLUID:
            continue
        vx = u0[i, 0] + ds1[i, 0] + u[i, 0] + ds[i, 0]
        vy = u0[i, 1] + ds1[i, 1] + u[i, 1] + ds[i, 1]
        x[i, 0] = _wrap(x0[i, 0] + h * vx, lo[0], box[0])
        x[i, 1] = _wrap(x0[i, 1] + h * vy, lo[1], box[1])
        u[i, 0] = u0[i, 0] + h * (du1[i, 0] + du[i, 0])
        u[i, 1] = u0[i, 1] + h * (du1[i, 1] + du[i, 1])
        rho[i] = rho0[i] + h * (drho1[i] + drho[i])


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
        if q < band_lo or q > band_hi:
            return i, 4
    return -1, 0


@njit(cache=True, parallel=True)
def max_speed_terms(n, kind, fluid, u, ds, du, rho, rho0_f, c_f, gamma_f):
    """``max(c(rho_i) + |u_i + du_i|)`` and ``max |a_i|`` over fluid particles."""
    vmax = 0.0
    amax = 0.0
    for i in prange(n):
        if kind[i] != FLUID:
            continue
        f = fluid[i]
        c = c_f[f] * (rho[i] / rho0_f[f]) ** (0.5 * (gamma_f[f] - 1.0))
        vx = u[i, 0] + ds[i, 0]
        vy = u[i, 1] + ds[i, 1]
        v = c + (vx * vx + vy * vy) ** 0.5
        vmax = max(vmax, v)
        a = (du[i, 0] * du[i, 0] + du[i, 1] * du[i, 1]) ** 0.5
        amax = max(amax, a)
    return vmax, amax

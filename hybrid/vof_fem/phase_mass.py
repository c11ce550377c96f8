r"""Conservative phase masses of the pressure-coupled VoF (the five-equation closure).

The state of record per cell ``c`` is the mass of each phase, ``m_{k,c}``; the volume
fraction, the pressure and the phase densities follow from it by pressure equilibrium.
Each step (after the pressure correction, with the step's final face volumes
``Phi_f dt``):

1. *transport*: the geometric VoF flux ``F_f`` (fluid-0 volume through face ``f``,
   :func:`hybrid.vof_fem.advection.face_fluxes`) and ``Phi_f dt - F_f`` (fluid 1) carry
   mass with the donor cell's phase density (donor = upwind cell of ``Phi_f``)

   .. math:: G_{0,f} = \rho_{0,d} F_f,\qquad G_{1,f} = \rho_{1,d}(\Phi_f\delta t - F_f),
             \qquad m_{k,c}^{n+1} = m_{k,c}^n - \sum_{f \ni c} \pm G_{k,f} - B_{k,c},

   ``B`` the boundary faces' mass (open faces: the donor's density and volume fraction;
   coupled faces: the mass the coupling says the SPH received, exactly). Every interior
   ``G`` leaves one cell and enters the other, so ``sum_c m_k`` changes only by ``B``:
   conservation per phase to round-off.
2. *floor*: a donor's density differs from the receiver's, so a cell that the
   geometric flux empties can be left with a small negative mass; face-local transfers
   from neighbours with positive mass repair it conservatively (:func:`mass_floor`),
   sweep after sweep until less than ``1e-17`` of the phase's mass is negative; that
   rest (round-off dust where no neighbour holds the phase) is clipped and counted.
3. *equilibrium*: one pressure per cell with ``sum_k m_k / rho_k(p) = V`` (Newton,
   :func:`equilibrium`), then ``alpha = m_0 / (rho_0(p) V)`` and ``rho_k = rho_k(p)``.

The implicit pressure equation of the next step starts from this equilibrium
pressure; it is the linearisation of the same mass balance, so ``p`` from the solve and
``p`` from the masses differ only by the linearisation and upwinding errors, and those
never accumulate (the masses are the state). Compared with compressibleInterIsoFoam,
whose ``alpha_k rho_k(p) V`` drifts by its continuity error (here 1e-8 per unit time on
the KH box), phase mass is exact; ``alpha`` is no longer the geometric update but the
mass-implied fraction, equal to it up to those same small errors.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def donor_mass_fluxes(fo, fn, vflux, f0, rho0, rho1, g0, g1):
    """Phase mass through each interior face: ``g0 = rho0[d] f0``,
    ``g1 = rho1[d] (vflux - f0)``, ``d`` the upwind cell of ``vflux``."""
    for f in range(fo.shape[0]):
        d = fo[f] if vflux[f] >= 0.0 else fn[f]
        g0[f] = rho0[d] * f0[f]
        g1[f] = rho1[d] * (vflux[f] - f0[f])


@njit(cache=True)
def apply_face_transfer(m, fo, fn, g, n_own):
    """``m[o] -= g_f``, ``m[q] += g_f`` on owned cells (in place)."""
    for f in range(fo.shape[0]):
        o = fo[f]
        q = fn[f]
        if o < n_own:
            m[o] -= g[f]
        if q < n_own:
            m[q] += g[f]


@njit(cache=True)
def mass_floor(m, nvert, fo, fn, n_own, out):
    """One sweep of conservative repair of negative masses (``m`` extended, halo up to
    date; ``out`` owned). Each face moves at most ``1/n_faces`` of the deficit of one
    cell and of the content of the other, so the transfers are antisymmetric.
    Returns the most negative owned value after the sweep (0 if none)."""
    for c in range(n_own):
        out[c] = m[c]
    for f in range(fo.shape[0]):
        o = fo[f]
        q = fn[f]
        mo = m[o]
        mq = m[q]
        t = 0.0
        if mo < 0.0 and mq > 0.0:
            t = -min(-mo / nvert[o], mq / nvert[q])
        elif mq < 0.0 and mo > 0.0:
            t = min(-mq / nvert[q], mo / nvert[o])
        if t != 0.0:
            if o < n_own:
                out[o] -= t
            if q < n_own:
                out[q] += t
    worst = 0.0
    for c in range(n_own):
        if out[c] < worst:
            worst = out[c]
    return worst


@njit(cache=True)
def _rho(p, rho0, c, gamma, pb):
    return rho0 * ((p - pb) * gamma / (rho0 * c * c) + 1.0) ** (1.0 / gamma)


@njit(cache=True)
def _p_of(rho, rho0, c, gamma, pb):
    return rho0 * c * c / gamma * ((rho / rho0) ** gamma - 1.0) + pb


@njit(cache=True)
def equilibrium(m0, m1, vol, p_guess, rho0, c, gamma, pb, n, p_out, alpha_out):
    """Pressure ``p`` with ``m0/rho_0(p) + m1/rho_1(p) = V`` and ``alpha = m0/(rho_0 V)``
    on cells ``0..n-1`` (``rho0, c, gamma`` of length 2, Tait EOS of
    :mod:`hybrid.eos`). A cell holding one phase gets ``p`` in closed form; otherwise
    Newton from ``p_guess``: ``f(p)`` is convex and decreasing, so from the second
    iterate on the iterates approach the root from below. Returns the largest number of
    Newton iterations used."""
    worst = 0
    p_lo = max(pb - rho0[0] * c[0] * c[0] / gamma[0], pb - rho0[1] * c[1] * c[1] / gamma[1])
    for i in range(n):
        a = m0[i]
        b = m1[i]
        V = vol[i]
        if b <= 0.0:
            p_out[i] = _p_of(a / V, rho0[0], c[0], gamma[0], pb)
            alpha_out[i] = 1.0
            continue
        if a <= 0.0:
            p_out[i] = _p_of(b / V, rho0[1], c[1], gamma[1], pb)
            alpha_out[i] = 0.0
            continue
        p = p_guess[i]
        if not p > p_lo:  # no density there (also NaN): start from the background
            p = pb
        for it in range(50):
            r0 = _rho(p, rho0[0], c[0], gamma[0], pb)
            r1 = _rho(p, rho0[1], c[1], gamma[1], pb)
            v0 = a / r0
            v1 = b / r1
            f = v0 + v1 - V
            # d(m/rho)/dp = -(m/rho) / (rho c^2(rho)), c^2 = c0^2 (rho/rho0)^(gamma-1)
            d = -(v0 / (r0 * c[0] * c[0] * (r0 / rho0[0]) ** (gamma[0] - 1.0))
                  + v1 / (r1 * c[1] * c[1] * (r1 / rho0[1]) ** (gamma[1] - 1.0)))
            step = f / d
            pn = p - step
            if pn <= p_lo:
                pn = 0.5 * (p + p_lo)
            done = abs(pn - p) <= 1e-15 * (abs(p) + abs(pn)) + 1e-300
            p = pn
            if done:
                break
        if it > worst:
            worst = it
        p_out[i] = p
        r0 = _rho(p, rho0[0], c[0], gamma[0], pb)
        al = a / (r0 * V)
        alpha_out[i] = min(max(al, 0.0), 1.0)
    return worst

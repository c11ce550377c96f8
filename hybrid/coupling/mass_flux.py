r"""Mass flux across the coupled interface (seed III.A, eqs. (5)–(8); Werdelmann 2021).

Conventions: ``n`` is the unit normal of a segment pointing **out of** the SPH region
(into the VoF), as in eq. (8); ``t`` its unit tangent; positive masses enter the SPH.

Prescribed mass, eqs. (5)–(7), per segment ``s`` and fluid ``chi`` over ``dt``:

.. math::  \Delta m_{s,\chi} = -\alpha_{s,\chi}\,\rho_{s,\chi}\,A_s\,(\vec u_s\cdot\vec n_s)\,\delta t

(minus: ``u . n > 0`` is outflow, a loss of SPH mass).

Boundary particles are cuboids of base :math:`A_i = A_s(\rho_i/\rho_{0,\chi})^{(1-d)/d}`
parallel to the interface and height :math:`l_i = V_i / A_i`. The mass they are predicted
to carry over the boundary, eq. (8), with the transport velocity :math:`\tilde u`:

.. math::

    \delta m_i^* = -\rho_i A_i\left[(\tilde u_i\cdot\vec n)\,\delta t
                   - \left((\vec r_s-\vec r_i)\cdot\vec n - l_i/2\right)^+\right].

The bracket's second term is the gap between the particle's cuboid and the boundary
before the step; it is zero for a particle in contact. So after the step the cuboid
again ends at the boundary: an inflowing boundary particle grows to fill what it leaves
behind, an outflowing one shrinks by what it pushes across.

``delta m*`` is shared among segments by the overlap ``omega = |A_i ∩ A_s|`` of the
particle's base with the segment along the tangent. The imbalance per segment and fluid,
``Delta m - sum(omega/A_i delta m*) - (mass of removed particles)``, is put back as a
corrective increment ``delta m**`` (see :func:`hybrid.coupling.correction`), so that the
SPH mass changes by exactly ``sum Delta m`` — the mass the VoF loses through the same
segments.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hybrid.eos import density


@njit(cache=True)
def prescribed_mass(alpha_s, rho_s, u_s, n_s, area_s, dt, out):
    r"""Eqs. (5)–(6): ``out[s, k] = -alpha_sk rho_sk A_s (u_s . n_s) dt``.

    Parameters
    ----------
    alpha_s : (S, F) volume fractions at the segments (rows sum to 1).
    rho_s : (S, F) phase densities ``rho_k(p_s)`` from the EOS (eq. (7) mixes them).
    u_s : (S, 2) velocity; n_s : (S, 2) unit normals out of the SPH region.
    area_s : (S,) segment areas ``A_s = dx^(d-1)``.
    """
    S, F = alpha_s.shape
    for s in range(S):
        un = u_s[s, 0] * n_s[s, 0] + u_s[s, 1] * n_s[s, 1]
        for k in range(F):
            out[s, k] = -alpha_s[s, k] * rho_s[s, k] * area_s[s] * un * dt
    return out


@njit(cache=True)
def cuboid(rho, rho0, volume, area_s, d):
    r"""Base ``A_i = A_s (rho/rho0)^((1-d)/d)`` and height ``l_i = V_i / A_i`` (seed III.A)."""
    a = area_s * (rho / rho0) ** ((1.0 - d) / d)
    return a, volume / a


@njit(cache=True)
def predicted_mass(x_i, ut_i, rho_i, a_i, l_i, r_s, n_s, dt):
    r"""Eq. (8) for one particle against one segment's plane (``n`` out of the SPH)."""
    un = ut_i[0] * n_s[0] + ut_i[1] * n_s[1]
    gap = (r_s[0] - x_i[0]) * n_s[0] + (r_s[1] - x_i[1]) * n_s[1] - 0.5 * l_i
    if gap < 0.0:
        gap = 0.0
    return -rho_i * a_i * (un * dt - gap)


@njit(cache=True)
def overlap(x_i, a_i, r_s, t_s, area_s):
    r"""``omega = |A_i ∩ A_s|``: overlap of the particle's base (width ``a_i``, centred on
    the particle's projection) with the segment ``[-A_s/2, A_s/2]`` along ``t_s``."""
    xi = (x_i[0] - r_s[0]) * t_s[0] + (x_i[1] - r_s[1]) * t_s[1]
    lo = max(xi - 0.5 * a_i, -0.5 * area_s)
    hi = min(xi + 0.5 * a_i, 0.5 * area_s)
    return hi - lo if hi > lo else 0.0


@njit(cache=True)
def boundary_exchange(cand, x, ut, rho, vol, fluid, rho0, segments, dt, d, reach, seg_ptr,
                      seg_idx, out):
    r"""Predicted advected mass of the first particle row, split over segments.

    A candidate ``i`` belongs to the first row of segment ``s`` when its base overlaps
    the segment and its depth (distance inside, along ``-n``) is at most the nearest
    overlapping particle's depth plus half that particle's height: a particle behind a
    boundary particle's cuboid is not a boundary particle of that segment. For each such
    pair ``dm_star[c] += (omega_is / A_i) delta m*_is`` (eq. (8)) and
    ``share[s, fluid_i]`` gains the same part.

    Parameters
    ----------
    cand : (C,) particle indices near the interface.
    x, ut : (N, 2) positions (before the step) and transport velocities.
    rho, vol : (N,) density and volume ``m / rho``; fluid : (N,) fluid index.
    rho0 : (F,) nominal densities.
    segments : ``(r_s, n_s, t_s, area_s)``: (S, 2) segment midpoints, outward normals,
        tangents; (S,) areas.
    reach : largest depth of a boundary particle.
    seg_ptr, seg_idx : the segments candidate ``c`` may touch,
        ``seg_idx[seg_ptr[c]:seg_ptr[c+1]]`` in ascending order (a superset of those it
        overlaps within ``reach``; :func:`hybrid.coupling.cells.all_lists` for all).
    out : ``(dm_star, share)``, (C,) and (S, F), accumulated.
    """
    r_s, n_s, t_s, area_s = segments
    dm_star, share = out
    S = r_s.shape[0]
    C = cand.shape[0]
    a_c = np.empty(C)
    l_c = np.empty(C)
    for c in range(C):
        i = cand[c]
        a_c[c], l_c[c] = cuboid(rho[i], rho0[fluid[i]], vol[i], area_s[0], d)
    # nearest overlapping particle of each segment: its depth plus half its height
    front = np.full(S, np.inf)
    nearest = np.full(S, np.inf)
    for c in range(C):
        i = cand[c]
        for a in range(seg_ptr[c], seg_ptr[c + 1]):
            s = seg_idx[a]
            depth = (r_s[s, 0] - x[i, 0]) * n_s[s, 0] + (r_s[s, 1] - x[i, 1]) * n_s[s, 1]
            if depth > reach or depth < -reach:
                continue
            if overlap(x[i], a_c[c], r_s[s], t_s[s], area_s[s]) <= 0.0:
                continue
            if depth < nearest[s]:
                nearest[s] = depth
                front[s] = depth + 0.5 * l_c[c]
    for c in range(C):
        i = cand[c]
        k = fluid[i]
        total = 0.0
        for a in range(seg_ptr[c], seg_ptr[c + 1]):
            s = seg_idx[a]
            depth = (r_s[s, 0] - x[i, 0]) * n_s[s, 0] + (r_s[s, 1] - x[i, 1]) * n_s[s, 1]
            if depth > reach or depth < -reach or depth > front[s]:
                continue
            w = overlap(x[i], a_c[c], r_s[s], t_s[s], area_s[s])
            if w <= 0.0:
                continue
            part = w / a_c[c] * predicted_mass(x[i], ut[i], rho[i], a_c[c], l_c[c], r_s[s],
                                               n_s[s], dt)
            total += part
            share[s, k] += part
        dm_star[c] = total
    return dm_star


@njit(cache=True)
def segment_densities(p_s, eos, out):
    """Eq. (7)'s phase densities: ``out[s, k] = rho_k(p_s)`` by each fluid's EOS
    (:func:`hybrid.eos.density`; ``eos`` an :class:`~hybrid.eos.EosTable`)."""
    for s in range(p_s.shape[0]):
        for k in range(out.shape[1]):
            out[s, k] = density(p_s[s], eos.rho0[k], eos.c[k], eos.gamma[k], eos.p_b)
    return out

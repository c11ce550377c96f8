r"""Corrective mass increments ``delta m**`` and the interface rule of seed III.B.

After the predicted exchange (eq. (8), :mod:`hybrid.coupling.mass_flux`) and the removal
of particles that left the SPH region, the imbalance per segment and fluid is

.. math:: I_{s,\chi} = \Delta m_{s,\chi} - \sum_i \frac{\omega_{is}}{A_i}\,\delta m^*_{i}
          + \sum_{r \in \text{removed}(s)} m_r ,

and it is imposed as ``delta m**`` so that the SPH mass changes by exactly the mass the
VoF gives up through the same segments.

Rules (documented reasoning):

1. *Interface handling* (seed III.B): regular particles carry one fluid, segments carry a
   continuous ``alpha``. An increment of fluid ``chi`` on a segment with
   ``alpha_chi < 0.5`` would create a particle of ``chi`` on the wrong side of the
   discrete interface, so it is moved to the closest segment, in the direction of the
   interface normal pointing into ``chi`` (the direction along the boundary in which
   ``alpha_chi`` grows), with ``alpha_chi >= 0.5``. Without any such segment it stays.
2. *Target*: the eligible particles of fluid ``chi`` — active, in the first row of the
   segment (largest overlap). Inflow fills them, lightest first, up to the nominal mass
   ``m_max = m_0 = rho_0 dx^d``; outflow drains them, heaviest first, down to
   ``m_min``. Keeping every particle at most ``m_0`` keeps the resolution uniform: in a
   uniform inflow a boundary particle grows from nothing to ``m_0`` while it travels
   ``dx``, so the created rows are ``dx`` apart, like the lattice.
3. *Creation*: what a full first row cannot take creates a particle of fluid ``chi`` on
   the segment, half its cuboid height inside the SPH region (its cuboid touches the
   boundary, the state eq. (8) assumes), with the segment's velocity and phase density.
   It is created once the remainder reaches ``m_create`` (a small fraction of ``m_0``);
   smaller remainders wait on the segment (``pending``) and are counted as SPH mass in
   the bookkeeping (:func:`pending_mass`), so the balance is exact at every step.
4. *Removal*: an outflowing boundary particle shrinks by what crosses (eq. (8)); it is
   removed once its mass is below ``m_min`` (its rest enters the imbalance), or when it
   is more than ``dx`` outside the region (then the next row takes its mass).
   Negative remainders without an eligible particle wait in ``pending``.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def redistribute(imbalance, alpha_s, r_s, t_s, neighbours_radius):
    r"""Seed III.B rule 1: move fluid ``chi``'s imbalance off segments with ``alpha < 0.5``.

    The interface direction along the boundary is the least-squares tangential gradient
    of ``alpha_chi`` over segments within ``neighbours_radius``; the imbalance moves to the
    closest segment with ``alpha_chi >= 0.5`` that lies on the side the gradient points
    to (falling back to the closest such segment on either side). In place.
    """
    S, F = imbalance.shape
    moved = imbalance.copy()
    for k in range(F):
        for s in range(S):
            if alpha_s[s, k] >= 0.5 or imbalance[s, k] == 0.0:
                continue
            # tangential gradient of alpha_k near s
            num = 0.0
            den = 0.0
            for j in range(S):
                dxj = r_s[j, 0] - r_s[s, 0]
                dyj = r_s[j, 1] - r_s[s, 1]
                if dxj * dxj + dyj * dyj > neighbours_radius * neighbours_radius:
                    continue
                xi = dxj * t_s[s, 0] + dyj * t_s[s, 1]
                num += xi * (alpha_s[j, k] - alpha_s[s, k])
                den += xi * xi
            g = num / den if den > 0.0 else 0.0
            best = -1
            best_d = np.inf
            best_any = -1
            best_any_d = np.inf
            for j in range(S):
                if alpha_s[j, k] < 0.5:
                    continue
                dxj = r_s[j, 0] - r_s[s, 0]
                dyj = r_s[j, 1] - r_s[s, 1]
                dist = dxj * dxj + dyj * dyj
                if dist < best_any_d:
                    best_any_d = dist
                    best_any = j
                if g * (dxj * t_s[s, 0] + dyj * t_s[s, 1]) > 0.0 and dist < best_d:
                    best_d = dist
                    best = j
            target = best if best >= 0 else best_any
            if target >= 0:
                moved[target, k] += imbalance[s, k]
                moved[s, k] -= imbalance[s, k]
    imbalance[:, :] = moved
    return imbalance


@njit(cache=True)
def place_increments(imbalance, pending, cand, seg_of, fluid, active, m, m_min, m_max,
                     m_create, create_seg, create_fluid, create_mass):
    r"""Rules 2–4: put ``imbalance + pending`` on targets; return the number created.

    A positive increment fills the eligible particles of the segment (same fluid,
    active, associated with it), lightest first, up to ``m_max``; what remains creates
    a particle when it reaches ``m_create`` and waits in ``pending`` otherwise. A
    negative increment is taken from the heaviest eligible particles down to ``m_min``;
    what remains waits. ``m`` is updated in place; particles to create are written to
    ``create_seg``, ``create_fluid``, ``create_mass`` (capacity ``S * F``).
    """
    S, F = imbalance.shape
    n_new = 0
    C = cand.shape[0]
    taken = np.zeros(C, dtype=np.bool_)
    for s in range(S):
        for k in range(F):
            dm = imbalance[s, k] + pending[s, k]
            pending[s, k] = 0.0
            for c in range(C):
                taken[c] = False
            while dm != 0.0:
                best = -1
                for c in range(C):
                    if taken[c] or seg_of[c] != s:
                        continue
                    i = cand[c]
                    if fluid[i] != k or not active[i]:
                        continue
                    if dm > 0.0 and m[i] >= m_max[k]:
                        continue
                    if dm < 0.0 and m[i] <= m_min[k]:
                        continue
                    if best < 0:
                        best = c
                    elif dm > 0.0 and m[i] < m[cand[best]]:
                        best = c
                    elif dm < 0.0 and m[i] > m[cand[best]]:
                        best = c
                if best < 0:
                    break
                taken[best] = True
                i = cand[best]
                if dm > 0.0:
                    put = min(dm, m_max[k] - m[i])
                else:
                    put = max(dm, m_min[k] - m[i])
                m[i] += put
                dm -= put
            if dm >= m_create[k]:
                create_seg[n_new] = s
                create_fluid[n_new] = k
                create_mass[n_new] = dm
                n_new += 1
            else:
                pending[s, k] = dm
    return n_new


def pending_mass(pending: np.ndarray) -> np.ndarray:
    """Mass per fluid waiting on segments (counted as SPH mass in the bookkeeping)."""
    return pending.sum(axis=0)

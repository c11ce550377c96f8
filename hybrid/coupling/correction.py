r"""Corrective mass increments ``delta m**`` and the interface rule of seed III.B.

After the predicted exchange (eq. (8), :mod:`hybrid.coupling.mass_flux`) and the removal
of particles that left the SPH region, the imbalance per segment and fluid is

.. math:: I_{s,\chi} = \Delta m_{s,\chi} - \sum_i \frac{\omega_{is}}{A_i}\,\delta m^*_{i}
          + \sum_{r \in \text{removed}(s)} m_r ,

and it is imposed as ``delta m**`` so that the SPH mass changes by exactly the mass the
VoF gives up through the same segments.

The rules (their reasons and measurements: ``docs/method/coupling.md``, "Corrective
increments"):

1. *Interface handling* (seed III.B, :func:`redistribute`): regular particles carry one
   fluid, segments carry a continuous ``alpha``. An increment of fluid ``chi`` on a
   segment with ``alpha_chi < 0.5`` would create a particle of ``chi`` on the wrong side
   of the discrete interface, so it is moved to the closest segment, in the direction
   of the interface normal pointing into ``chi`` (the direction along the boundary in
   which ``alpha_chi`` grows), with ``alpha_chi >= 0.5``, within the neighbourhood
   (``3 A_s``). Without any such segment there it stays.
2. *Target* (:func:`place_increments`): the seed's "nearest eligible particle". Inflow
   fills the particles of the segment's column (:mod:`hybrid.coupling.columns`) up to
   the nominal mass ``m_max = m_0 = rho_0 dx^d`` in depth order (the front first, then
   a particle behind it that is not yet full); outflow drains the front. Keeping every
   particle at most ``m_0`` keeps the resolution uniform: in a uniform inflow a front
   grows from nearly nothing to ``m_0`` while it travels about ``dx``, so the created
   rows are ``dx`` apart, like the lattice; filling past a full front keeps a front
   that slides tangentially out of its column (an oblique flow) from carrying its
   deficit into the interior.
3. *Around the segment*: what the columns cannot take (all columns first, then the
   rests segment by segment, so that at a straight interface no column hands its rest
   to a neighbour that has not yet filled itself) fills the particles of ``chi`` within
   ``radius`` (2 dx) of the segment's midpoint that are not full, nearest first;
   outflow a column cannot give is taken from the nearest particles there. A rest below
   ``m_min`` skips this and goes to the column's front (or waits): too little to matter
   for the spacing, and it keeps a full lattice sliding along the interface as it was.
   What is still left is born or waits (:func:`~hybrid.coupling.particle_count.birth`).

Pending mass is counted as SPH mass in the bookkeeping (:func:`pending_mass`), so the
balance is exact at every step. Removals, births, the excess of heavy particles and the
merges are the particle-count rules of :mod:`hybrid.coupling.particle_count`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hybrid.coupling.cells import nearest_of_fluid
from hybrid.coupling.columns import column_fronts, column_order, fill_around
from hybrid.coupling.particle_count import birth, drain


@njit(cache=True)
def redistribute(imbalance, alpha_s, r_s, t_s, neighbours_radius):
    r"""Seed III.B rule 1: move fluid ``chi``'s imbalance off segments with ``alpha < 0.5``.

    The interface direction along the boundary is the least-squares tangential gradient
    of ``alpha_chi`` over segments within ``neighbours_radius``; the imbalance moves to the
    closest segment within ``neighbours_radius`` with ``alpha_chi >= 0.5`` that lies on
    the side the gradient points to (falling back to the closest such segment on either
    side). With no such segment that near, the interface does not cross the boundary
    there (it lies along it, or ``chi`` arrives as a thin layer) and the increment stays:
    sent farther, it would pile ``chi`` up in columns far from where it crossed
    (``docs/method/coupling.md``). In place.
    """
    r2 = neighbours_radius * neighbours_radius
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
                if dxj * dxj + dyj * dyj > r2:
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
                if dist > r2:
                    continue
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
def fill_columns(imbalance, pending, C, R, ptr, order):
    """Phase 1 of :func:`place_increments`: ``dm = imbalance + pending`` of each
    ``(s, k)`` fills its column's particles up to ``m_max`` in depth order, or (``dm <
    0``) drains its front (:func:`~hybrid.coupling.particle_count.drain`). Returns the
    rests; ``pending`` is emptied, a drained front's rest waits in it.

    ``C`` the :class:`~hybrid.coupling.candidates.Candidates`, ``R`` the
    :class:`~hybrid.coupling.candidates.Rules`; ``order[ptr[s F + k]:ptr[s F + k + 1]]``
    the column of ``(s, k)`` (:func:`~hybrid.coupling.columns.column_order`)."""
    S, F = imbalance.shape
    cand, m = C.cand, C.m
    rest = np.zeros((S, F))
    for s in range(S):
        for k in range(F):
            dm = imbalance[s, k] + pending[s, k]
            pending[s, k] = 0.0
            if dm == 0.0:
                continue
            g0 = ptr[s * F + k]
            g1 = ptr[s * F + k + 1]
            if dm > 0.0:
                for a in range(g0, g1):
                    i = cand[order[a]]
                    put = min(dm, max(R.m_max[k] - m[i], 0.0))
                    m[i] += put
                    dm -= put
                    if dm <= 0.0:
                        break
                if dm > 0.0:
                    rest[s, k] = dm
            else:
                if g1 > g0:
                    dm = drain(dm, order[g0], C, R.m_min[k], pending, s, k)
                rest[s, k] = dm
    return rest


@njit(cache=True)
def place_rests(rest, pending, C, r_s, n_s, R, ptr, order, out):
    """Phase 2 of :func:`place_increments`, segment by segment: outflow left drains the
    nearest particles around the midpoint; inflow below ``m_min`` goes to the front (or
    waits), a larger one fills the particles around
    (:func:`~hybrid.coupling.columns.fill_around`) and what is left is born or waits
    (:func:`~hybrid.coupling.particle_count.birth`, to the
    :class:`~hybrid.coupling.candidates.Births` ``out``). Returns the number of births."""
    S, F = rest.shape
    cand, x, fluid, m, drained = C.cand, C.x, C.fluid, C.m, C.skip
    n_new = 0
    front, front_d = column_fronts(cand, C.col, C.depth, drained, S)
    for s in range(S):
        for k in range(F):
            dm = rest[s, k]
            if dm < 0.0:
                # outflow the column could not give: the nearest particles around give it
                while dm < 0.0:
                    c = nearest_of_fluid(r_s[s], k, cand, x, fluid, drained, R.radius, False,
                                         m, R.m_max, -1, C.grid)
                    if c < 0:
                        break
                    dm = drain(dm, c, C, R.m_min[k], pending, s, k)
                pending[s, k] += dm
                continue
            if dm == 0.0:
                continue
            if dm < R.m_min[k]:
                # too little to matter for the spacing: the front takes it (or it waits)
                g0 = ptr[s * F + k]
                if g0 < ptr[s * F + k + 1] and not drained[order[g0]]:
                    m[cand[order[g0]]] += dm
                else:
                    pending[s, k] += dm
                continue
            dm = fill_around(dm, r_s[s], k, cand, x, fluid, m, R.m_max, R.radius, drained, -1,
                             C.grid)
            if dm <= 0.0:
                continue
            n_new = birth(s, k, dm, front[s], front_d[s], C, r_s, n_s, R, pending, out, n_new)
    return n_new


@njit(cache=True)
def place_increments(imbalance, pending, C, r_s, n_s, R, out):
    r"""Rules 2 and 3 (module docstring) and the births, per segment ``s`` and fluid ``k``;
    return the number of births.

    The column of ``(s, k)`` is its candidates of fluid ``k`` in depth order (ties in
    candidate order); the *front* is the first. ``dm = imbalance + pending``:

    - ``dm > 0``: the column's particles fill up to ``m_max`` in depth order (the
      nearest eligible particles: not yet full); a rest below ``m_min`` goes to the
      column's front (or waits); a larger one fills the particles of fluid ``k``
      within ``radius`` of the midpoint ``r_s`` that are not full, nearest first
      (:func:`~hybrid.coupling.columns.fill_around`). The rest is born on the segment
      (a new particle of at most ``m_max``; beyond, or below ``m_create``, it waits in
      ``pending``) unless the birth would crowd a particle (the column's front, of either
      fluid, less than ``clearance`` deep, or :func:`~hybrid.coupling.particle_count.crowded`:
      a particle of either fluid within ``clearance`` of the midpoint or ``gap`` of the
      new centre); then the front or the nearest
      crowded particle takes it and hands its excess over later
      (:func:`~hybrid.coupling.particle_count.split_excess`),
      or, if it is of the other fluid, the nearest particle of fluid ``k`` within
      ``radius`` (without one it waits);
    - ``dm < 0``: the front is drained, then (what it could not give) the nearest
      particles of fluid ``k`` within ``radius`` of ``r_s``; a particle drained below
      ``m_min`` is flagged in ``C.skip`` (the caller removes it) and its rest waits in
      ``pending``; with nobody to drain the increment waits.

    Two phases: the columns are filled (and their fronts drained) for every segment
    first (:func:`fill_columns`), and the rests placed after, segment by segment
    (:func:`place_rests`): a rest that fills particles around its segment must not reach
    a column before that column has filled itself (at a straight interface every column
    would then hand its rest to its neighbour in the order of the segments).

    Parameters
    ----------
    imbalance, pending : (S, F)
        The increments per segment and fluid, and the mass waiting there (in place).
    C : :class:`~hybrid.coupling.candidates.Candidates`
        The kept candidates (``C.m`` and ``C.skip`` in place; the grid's cells at least
        ``radius``, ``clearance`` and ``gap``).
    r_s, n_s : (S, 2)
        Segment midpoints and normals (out of the SPH).
    R : :class:`~hybrid.coupling.candidates.Rules`
        Mass limits and lengths.
    out : :class:`~hybrid.coupling.candidates.Births`
        Buffers (``S F`` long) the births are written to.
    """
    S, F = imbalance.shape
    ptr, order = column_order(C.cand, C.col, C.depth, C.fluid, C.skip, S, F)
    rest = fill_columns(imbalance, pending, C, R, ptr, order)
    return place_rests(rest, pending, C, r_s, n_s, R, ptr, order, out)


def pending_mass(pending: np.ndarray) -> np.ndarray:
    """Mass per fluid waiting on segments (counted as SPH mass in the bookkeeping)."""
    return pending.sum(axis=0)

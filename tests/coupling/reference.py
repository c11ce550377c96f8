"""Slow references of the coupling's fast kernels: plain loops or NumPy over all pairs,
written for reading, that the tests compare the kernels with."""

from __future__ import annotations

import numpy as np


def merge_close_reference(cand, x, u, fluid, m, gap, skip):
    """Plain reference of :func:`hybrid.coupling.particle_count.merge_close`: every pair
    tested, one pass at a time, positions read as they change (the grid's cells are
    rebuilt only between passes, which changes nothing: a pass compares current
    positions in both)."""
    merged = 0
    while True:
        found = 0
        for a in range(len(cand)):
            if skip[a]:
                continue
            i = cand[a]
            near = [(float(((x[cand[b]] - x[i]) ** 2).sum()), b) for b in range(len(cand))
                    if b != a and not skip[b] and fluid[cand[b]] == fluid[i]]
            near = [(d2, b) for d2, b in near if d2 < gap * gap]
            if not near:
                continue
            _, best = min(near)
            j = cand[best]
            keep, gone = (a, best) if (m[i] > m[j] or (m[i] == m[j] and a < best)) else (best, a)
            ik, ig = cand[keep], cand[gone]
            M = m[ik] + m[ig]
            x[ik] = (m[ik] * x[ik] + m[ig] * x[ig]) / M
            u[ik] = (m[ik] * u[ik] + m[ig] * u[ig]) / M
            m[ik], m[ig] = M, 0.0
            skip[gone] = True
            found += 1
        merged += found
        if found == 0:
            return merged


def transport_velocity_reference(x: np.ndarray, x_old: np.ndarray,
                                 period: tuple[float, float], dt: float) -> np.ndarray:
    """NumPy reference of :func:`hybrid.coupling.stepper.transport_velocity` (rows of
    ``x_old``)."""
    disp = x[: len(x_old)] - x_old
    for a in range(2):
        L = period[a]
        if L > 0:
            disp[:, a] -= L * np.round(disp[:, a] / L)
    return disp / dt

r"""The Shepard average of particle values at other points (the diagnostics' colour
fields on a grid).

.. math::

    \bar\chi(x_g) = \frac{\sum_j W(|x_g - x_j| / r)\, \chi_j}{\sum_j W(|x_g - x_j| / r)} ,
    \qquad W(q) = (1 - q)^4 (1 + 4 q) ,

the Wendland C2 shape over the radius ``r``; NaN where no point lies within ``r``.
"""

from __future__ import annotations

import numpy as np


def shepard_average(x: np.ndarray, chi: np.ndarray, pts: np.ndarray,
                    radius: float) -> np.ndarray:
    """The Shepard average of ``chi`` (values at ``x``, (n, 2)) at ``pts`` (m, 2)."""
    from scipy.spatial import cKDTree

    out = np.full(len(pts), np.nan)
    for i, nb in enumerate(cKDTree(x).query_ball_point(pts, radius)):
        if not nb:
            continue
        q = np.linalg.norm(x[nb] - pts[i], axis=1) / radius
        w = (1.0 - q) ** 4 * (1.0 + 4.0 * q)
        out[i] = np.sum(w * chi[nb]) / np.sum(w)
    return out

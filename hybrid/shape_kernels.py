"""Compiled kernels of the scene's shapes (:mod:`hybrid.scene`).

:func:`polygon_signed_distance` is the signed distance to a closed polygon: the distance
to its nearest edge, negative inside by the even–odd rule (a ray towards ``+x`` crosses
the boundary an odd number of times). Its reference, the same formula in NumPy over all
point–edge pairs, is in the tests.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True, parallel=True)
def polygon_signed_distance(x: np.ndarray, vx: np.ndarray, vy: np.ndarray,
                            out: np.ndarray) -> np.ndarray:
    r"""Signed distance of points ``x`` (N, 2) to the closed polygon ``(vx, vy)``.

    For edge ``e`` from ``a = v_e`` to ``b = v_{e+1}`` (the last back to the first),
    ``d_e = |x - a - s (b - a)|`` with ``s = clip((x - a).(b - a) / |b - a|^2, 0, 1)``;
    ``out = -min_e d_e`` when the number of edges with ``(a_y > y) != (b_y > y)`` whose
    crossing ``a_x + (y - a_y)(b_x - a_x)/(b_y - a_y)`` lies right of ``x`` is odd,
    ``+min_e d_e`` otherwise.
    """
    n = x.shape[0]
    m = vx.shape[0]
    for i in prange(n):
        px, py = x[i, 0], x[i, 1]
        best = np.inf
        inside = False
        for e in range(m):
            ax, ay = vx[e], vy[e]
            f = e + 1 if e + 1 < m else 0
            bx, by = vx[f], vy[f]
            ex, ey = bx - ax, by - ay
            ll = ex * ex + ey * ey
            s = ((px - ax) * ex + (py - ay) * ey) / ll if ll > 0.0 else 0.0
            s = min(max(s, 0.0), 1.0)
            dx, dy = px - ax - s * ex, py - ay - s * ey
            d2 = dx * dx + dy * dy
            if d2 < best:
                best = d2
            if (ay > py) != (by > py):
                if px < ax + (py - ay) * ex / ey:
                    inside = not inside
        d = np.sqrt(best)
        out[i] = -d if inside else d
    return out

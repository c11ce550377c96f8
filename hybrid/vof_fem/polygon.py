r"""Polygon primitives for geometric VoF (2D): half-plane clipping, area, centroid.

A polygon is an ``(m, 2)`` array of vertices in counter-clockwise order (``m <= MAXV``
in the kernels). The half-plane is ``{x : n . (x - o) <= s}``. Clipping is
Sutherland–Hodgman against one line; for a convex clip region it preserves the signed
area (the integral of the winding number) even for self-intersecting input, which is
what the swept flux regions of :mod:`hybrid.vof_fem.advection` need.

Only these kernels change for 3D (a polyhedron clipper); callers pass arrays.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: maximum vertices of a clipped polygon in the kernels (cell <= 4, swept quad + cuts)
MAXV = 16


@njit(cache=True)
def signed_area(px, py, m):
    """Shoelace formula :math:`A = \\tfrac12 \\sum (x_i y_{i+1} - x_{i+1} y_i)`."""
    a = 0.0
    for i in range(m):
        j = i + 1 if i + 1 < m else 0
        a += px[i] * py[j] - px[j] * py[i]
    return 0.5 * a


@njit(cache=True)
def clip(px, py, m, nx, ny, s, qx, qy):
    """Clip polygon ``(px, py)[:m]`` to ``nx x + ny y <= s``; result in ``qx, qy``.

    Returns the vertex count of the clipped polygon (0 when empty).
    """
    k = 0
    if m == 0:
        return 0
    jx = px[m - 1]
    jy = py[m - 1]
    dj = nx * jx + ny * jy - s
    for i in range(m):
        ix = px[i]
        iy = py[i]
        di = nx * ix + ny * iy - s
        if di <= 0.0:
            if dj > 0.0:  # entering: add intersection
                t = dj / (dj - di)
                qx[k] = jx + t * (ix - jx)
                qy[k] = jy + t * (iy - jy)
                k += 1
            qx[k] = ix
            qy[k] = iy
            k += 1
        elif dj <= 0.0:  # leaving: add intersection
            t = dj / (dj - di)
            qx[k] = jx + t * (ix - jx)
            qy[k] = jy + t * (iy - jy)
            k += 1
        jx = ix
        jy = iy
        dj = di
    return k


@njit(cache=True)
def clipped_area(px, py, m, nx, ny, s, qx, qy):
    """Signed area of the part of the polygon with ``nx x + ny y <= s``.

    A polygon wholly inside (outside) the half-plane is not clipped: its own area
    (zero) is what :func:`clip` and :func:`signed_area` give, bit for bit (the clipped
    polygon would be the same vertices in the same order).
    """
    n_in = 0
    for i in range(m):
        if nx * px[i] + ny * py[i] - s <= 0.0:
            n_in += 1
    if n_in == 0:
        return 0.0
    if n_in == m:
        return signed_area(px, py, m) if m >= 3 else 0.0
    k = clip(px, py, m, nx, ny, s, qx, qy)
    if k < 3:
        return 0.0
    return signed_area(qx, qy, k)

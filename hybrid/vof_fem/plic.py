r"""PLIC interface reconstruction in mixed cells (2D, convex cells).

In a mixed cell (``tol < alpha < 1 - tol``) the interface is the line
``n . (x - x_c) = s`` with unit normal ``n`` pointing out of fluid 0 and ``x_c`` the cell
centroid (so the plane is translation invariant: periodic images share it). Fluid 0
occupies ``{n . (x - x_c) <= s}``.

Normals: Youngs (1982) on unstructured cells: ``alpha`` at the vertices is the
volume-weighted mean of the cells around each vertex, the cell gradient is the
Green–Gauss sum over the cell's edges, ``n = -grad alpha / |grad alpha|``. On a uniform
quadrilateral grid this is Youngs' 3x3 stencil.

Plane constant: exact. The clipped area ``A(s)`` is piecewise quadratic between the
projections of the vertices on ``n``; the bracket is found from the clipped areas at
those breakpoints (exact polygon clipping) and the quadratic on the bracket is
recovered from three clipped areas and solved in closed form, then polished by
bisection/Newton on the clipped area (derivative = chord length).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from hybrid.kernel_tuple import kernel_tuple
from hybrid.vof_fem.polygon import MAXV, clipped_area


@kernel_tuple
class Stencil(NamedTuple):
    """What a fit of one cell's interface to its neighbours reads (LVIRA here, the
    circle of :mod:`hybrid.vof_fem.curvature`): the volume fractions, the cells' areas,
    polygons (``nvert`` vertices ``cvx, cvy``) and centroids ``cx, cy``, and each owned
    cell's stencil ``scells[sptr[c]:sptr[c + 1]]``."""

    alpha: np.ndarray
    vol: np.ndarray
    nvert: np.ndarray
    cvx: np.ndarray
    cvy: np.ndarray
    cx: np.ndarray
    cy: np.ndarray
    sptr: np.ndarray
    scells: np.ndarray

EMPTY, MIXED, FULL = 0, 1, 2


@njit(cache=True)
def _area_at(vx, vy, m, nx, ny, s, qx, qy):
    return clipped_area(vx, vy, m, nx, ny, s, qx, qy)


@njit(cache=True)
def plane_constant(vx, vy, m, nx, ny, target):
    """``s`` with ``area{n . x <= s} = target`` in the polygon ``(vx, vy)[:m]``.

    Coordinates relative to the centroid. ``0 < target < area``.
    """
    qx = np.empty(MAXV)
    qy = np.empty(MAXV)
    proj = np.empty(MAXV)
    return plane_constant_buf(vx, vy, m, nx, ny, target, qx, qy, proj)


@njit(cache=True)
def plane_constant_buf(vx, vy, m, nx, ny, target, qx, qy, proj):
    """:func:`plane_constant` with caller-provided work arrays (no allocation)."""
    for j in range(m):
        proj[j] = nx * vx[j] + ny * vy[j]
    # insertion sort of the (<= MAXV) projections
    for j in range(1, m):
        v = proj[j]
        k = j - 1
        while k >= 0 and proj[k] > v:
            proj[k + 1] = proj[k]
            k -= 1
        proj[k + 1] = v
    lo = proj[0]
    a_lo = 0.0
    hi = proj[m - 1]
    a_hi = _area_at(vx, vy, m, nx, ny, hi, qx, qy)
    a_hi_total = a_hi
    # bracket between consecutive breakpoints
    for k in range(1, m - 1):
        sk = proj[k]
        if sk <= lo or sk >= hi:
            continue
        ak = _area_at(vx, vy, m, nx, ny, sk, qx, qy)
        if ak < target:
            lo = sk
            a_lo = ak
        else:
            hi = sk
            a_hi = ak
            break
    # the area is quadratic on [lo, hi]: fit through three clipped areas
    mid = 0.5 * (lo + hi)
    a_mid = _area_at(vx, vy, m, nx, ny, mid, qx, qy)
    h = 0.5 * (hi - lo)
    if h <= 0.0:
        return lo
    # A(lo + h (1 + t)) = a_mid + b t + c t^2, t in [-1, 1]
    b = 0.5 * (a_hi - a_lo)
    c = 0.5 * (a_hi + a_lo) - a_mid
    r = target - a_mid
    if abs(c) < 1e-14 * (abs(b) + 1e-300):
        t = r / b
    else:
        disc = b * b + 4.0 * c * r
        if disc < 0.0:
            disc = 0.0
        # the root in [-1, 1], written without cancellation
        sq = np.sqrt(disc)
        if b >= 0.0:
            t = 2.0 * r / (b + sq)
        else:
            t = 2.0 * r / (b - sq)
    if t < -1.0:
        t = -1.0
    if t > 1.0:
        t = 1.0
    s = mid + h * t
    # polish: Newton on the clipped area (finite-difference chord), kept in the bracket
    b_lo = lo
    b_hi = hi
    tol = 1e-15 * a_hi_total
    for _ in range(4):
        a = _area_at(vx, vy, m, nx, ny, s, qx, qy) - target
        if abs(a) <= tol:
            break
        if a < 0.0:
            b_lo = s
        else:
            b_hi = s
        eps = 1e-7 * (hi - lo)
        d = (_area_at(vx, vy, m, nx, ny, s + eps, qx, qy) - target - a) / eps
        sn = s - a / d if d > 0.0 else 0.5 * (b_lo + b_hi)
        if not (b_lo < sn < b_hi):
            sn = 0.5 * (b_lo + b_hi)
        s = sn
    return s


@njit(cache=True)
def classify(alpha, n, tol, flag):
    """``flag[c]`` = EMPTY / MIXED / FULL for cells ``0..n-1``; returns mixed count."""
    k = 0
    for c in range(n):
        a = alpha[c]
        if a <= tol:
            flag[c] = EMPTY
        elif a >= 1.0 - tol:
            flag[c] = FULL
        else:
            flag[c] = MIXED
            k += 1
    return k


@njit(cache=True)
def youngs_normals(alpha, vol, nvert, cvx, cvy, cx, cy, vptr, vcells, flag, n_own,
                   nrm):
    """Youngs normals ``nrm[c] = -grad alpha / |grad alpha|`` in mixed owned cells.

    ``vptr, vcells``: CSR of the cells (extended numbering) around vertex slot
    ``c * MAXNV + j`` of owned cell ``c``; ``MAXNV = cvx.shape[1]``.
    """
    maxnv = cvx.shape[1]
    va = np.empty(maxnv)
    for c in range(n_own):
        if flag[c] != MIXED:
            continue
        m = nvert[c]
        for j in range(m):
            k = c * maxnv + j
            num = 0.0
            den = 0.0
            for q in range(vptr[k], vptr[k + 1]):
                d = vcells[q]
                num += alpha[d] * vol[d]
                den += vol[d]
            va[j] = num / den
        gx = 0.0
        gy = 0.0
        for j in range(m):
            j1 = j + 1 if j + 1 < m else 0
            ex = cvx[c, j1] - cvx[c, j]
            ey = cvy[c, j1] - cvy[c, j]
            af = 0.5 * (va[j] + va[j1])
            gx += af * ey
            gy -= af * ex
        g = np.sqrt(gx * gx + gy * gy)
        if g > 0.0:
            nrm[c, 0] = -gx / g
            nrm[c, 1] = -gy / g
        else:  # symmetric stencil: any direction is as good; keep it deterministic
            nrm[c, 0] = 0.0
            nrm[c, 1] = 1.0


@njit(cache=True)
def plane_constants(alpha, vol, nvert, cvx, cvy, cx, cy, flag, n_own, nrm, s_out):
    """Plane constant of every mixed owned cell (coordinates relative to the centroid)."""
    vx = np.empty(cvx.shape[1])
    vy = np.empty(cvx.shape[1])
    for c in range(n_own):
        if flag[c] != MIXED:
            continue
        m = nvert[c]
        for j in range(m):
            vx[j] = cvx[c, j] - cx[c]
            vy[j] = cvy[c, j] - cy[c]
        s_out[c] = plane_constant(vx, vy, m, nrm[c, 0], nrm[c, 1], alpha[c] * vol[c])


@njit(cache=True)
def _lvira_cost(theta, c, st, work):
    """Squared misfit of the line of cell ``c`` with angle ``theta`` over its stencil
    (``st`` the :class:`Stencil`; ``work = (vx, vy, qx, qy, px, py)``: the cell's
    vertices about its centroid, then scratch)."""
    alpha, vol, nvert, cvx, cvy, cx, cy, sptr, scells = st
    vx, vy, qx, qy, px, py = work
    nx = np.cos(theta)
    ny = np.sin(theta)
    m = nvert[c]
    s = plane_constant_buf(vx, vy, m, nx, ny, alpha[c] * vol[c], qx, qy, px)
    s_abs = s + nx * cx[c] + ny * cy[c]
    cost = 0.0
    for k in range(sptr[c], sptr[c + 1]):
        d = scells[k]
        md = nvert[d]
        for j in range(md):
            px[j] = cvx[d, j]
            py[j] = cvy[d, j]
        a = clipped_area(px, py, md, nx, ny, s_abs, qx, qy)
        e = a / vol[d] - alpha[d]
        cost += e * e
    return cost


@njit(cache=True)
def _brent_lvira(a, b, x, c, st, work, xtol):
    """Brent's minimisation (golden section + parabolic steps) of the LVIRA misfit of
    cell ``c`` on ``[a, b]`` from ``x``; returns (angle, misfit)."""
    gold = 0.3819660112501051
    w = x
    v = x
    fx = _lvira_cost(x, c, st, work)
    fw = fx
    fv = fx
    d = 0.0
    e = 0.0
    for _ in range(100):
        xm = 0.5 * (a + b)
        tol1 = xtol + 1e-12 * abs(x)
        tol2 = 2.0 * tol1
        if abs(x - xm) <= tol2 - 0.5 * (b - a):
            break
        use_golden = True
        if abs(e) > tol1:
            r = (x - w) * (fx - fv)
            q = (x - v) * (fx - fw)
            p = (x - v) * q - (x - w) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            etemp = e
            e = d
            if abs(p) < abs(0.5 * q * etemp) and p > q * (a - x) and p < q * (b - x):
                d = p / q
                u = x + d
                if u - a < tol2 or b - u < tol2:
                    d = tol1 if xm - x >= 0.0 else -tol1
                use_golden = False
        if use_golden:
            e = (a - x) if x >= xm else (b - x)
            d = gold * e
        if abs(d) >= tol1:
            u = x + d
        else:
            u = x + (tol1 if d >= 0.0 else -tol1)
        fu = _lvira_cost(u, c, st, work)
        if fu <= fx:
            if u >= x:
                a = x
            else:
                b = x
            v = w
            fv = fw
            w = x
            fw = fx
            x = u
            fx = fu
        else:
            if u < x:
                a = u
            else:
                b = u
            if fu <= fw or w == x:
                v = w
                fv = fw
                w = u
                fw = fu
            elif fu <= fv or v == x or v == w:
                v = u
                fv = fu
    return x, fx


@njit(cache=True)
def lvira_normals(alpha, vol, nvert, cvx, cvy, cx, cy, sptr, scells, flag, n_own, nrm,
                  width, xtol):
    """LVIRA (Puckett 1991): the angle minimising the stencil misfit, from Youngs.

    Minimises ``sum_d (A_d(line_c) / V_d - alpha_d)^2`` over the cells ``d`` around
    ``c`` (``sptr, scells``) with Brent's method on ``[theta_0 - width,
    theta_0 + width]``, ``theta_0`` the Youngs angle already in ``nrm``; when the
    minimum sits on the edge of the window the window moves there (at most 4 times).
    A straight line is reproduced to ``xtol`` in angle.
    """
    qx = np.empty(MAXV)
    qy = np.empty(MAXV)
    px = np.empty(MAXV)
    py = np.empty(MAXV)
    vx = np.empty(cvx.shape[1])
    vy = np.empty(cvx.shape[1])
    st = Stencil(alpha, vol, nvert, cvx, cvy, cx, cy, sptr, scells)
    work = (vx, vy, qx, qy, px, py)
    for c in range(n_own):
        if flag[c] != MIXED:
            continue
        m = nvert[c]
        for j in range(m):
            vx[j] = cvx[c, j] - cx[c]
            vy[j] = cvy[c, j] - cy[c]
        t0 = np.arctan2(nrm[c, 1], nrm[c, 0])
        x = t0
        for _ in range(5):
            a = t0 - width
            b = t0 + width
            x, fx = _brent_lvira(a, b, t0, c, st, work, xtol)
            if x - a > 4.0 * xtol and b - x > 4.0 * xtol:
                break
            t0 = x
        nrm[c, 0] = np.cos(x)
        nrm[c, 1] = np.sin(x)


@njit(cache=True)
def pack_planes(flag, nrm, s, n_own, plic):
    """``plic[c] = (flag, nx, ny, s)`` for the owned cells (one pass)."""
    for c in range(n_own):
        plic[c, 0] = flag[c]
        plic[c, 1] = nrm[c, 0]
        plic[c, 2] = nrm[c, 1]
        plic[c, 3] = s[c]


r"""Momentum predictor terms on the finite-volume cells (explicit, face based).

Non-conservative form of the momentum equation per unit mass,

.. math::

    \frac{\partial u}{\partial t} + u\cdot\nabla u
      = -\frac{\nabla p}{\rho} + g + \frac{1}{\rho}\nabla\cdot(\mu\nabla u),

discretised as

- convection: ``-(1/V) sum_f Phi_f (u_f - u_P)`` with the linear-upwind face value
  ``u_f = u_up + grad(u)_up . (x_f - x_up)`` (least-squares cell gradients), i.e.
  ``div(u u) - u div(u)``;
- viscosity (only when a fluid has ``mu > 0``): ``(1 / (rho_P V)) sum_f mu_f L_f
  (u_N - u_P) / delta_f``, no-slip walls with ``u_b = 0``, Dirichlet faces with ``u_b``;
- pressure and gravity act on faces together,
  ``a_f = -[(p_N - p_P) - rho_f g . d_f] / (rho_f d_f . n_f)`` with ``d_f`` the
  centroid-to-centroid vector: a discretely hydrostatic pressure gives ``a_f = 0`` on
  any mesh, non-orthogonal triangles included; ``a_f`` approximates
  ``(-grad p / rho + g) . e_f`` with ``e_f = d_f / (d_f . n_f)``, and reaches the cells
  through ``R(a)_P = (sum_f L n e^T)^{-1} sum_f L n a_f`` (exact for uniform fields).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from hybrid.kernel_tuple import kernel_tuple


@njit(cache=True)
def ls_matrices(fo, fn, cx, cy, n_own, out):
    """Inverse least-squares matrices ``(sum d d^T)^{-1}`` over face neighbours."""
    m = np.zeros((n_own, 3))
    for f in range(fo.shape[0]):
        o = fo[f]
        q = fn[f]
        dx = cx[q] - cx[o]
        dy = cy[q] - cy[o]
        for c in (o, q):
            if c < n_own:
                m[c, 0] += dx * dx
                m[c, 1] += dx * dy
                m[c, 2] += dy * dy
    for c in range(n_own):
        a, b, d = m[c, 0], m[c, 1], m[c, 2]
        eps = 1e-12 * (a + d)
        a += eps
        d += eps
        det = a * d - b * b
        out[c, 0, 0] = d / det
        out[c, 0, 1] = -b / det
        out[c, 1, 0] = -b / det
        out[c, 1, 1] = a / det


@njit(cache=True)
def ls_gradient(q, fo, fn, cx, cy, minv, n_own, out):
    """Least-squares gradient ``out[c, k, :]`` of the columns of ``q`` (n_ext, K)."""
    K = q.shape[1]
    for c in range(n_own):
        for k in range(K):
            out[c, k, 0] = 0.0
            out[c, k, 1] = 0.0
    if K == 2:  # velocities: the column loop unrolled (each sum in the same face order)
        for f in range(fo.shape[0]):
            o = fo[f]
            s = fn[f]
            dx = cx[s] - cx[o]
            dy = cy[s] - cy[o]
            dq0 = q[s, 0] - q[o, 0]
            dq1 = q[s, 1] - q[o, 1]
            if o < n_own:
                out[o, 0, 0] += dx * dq0
                out[o, 0, 1] += dy * dq0
                out[o, 1, 0] += dx * dq1
                out[o, 1, 1] += dy * dq1
            if s < n_own:
                out[s, 0, 0] += dx * dq0
                out[s, 0, 1] += dy * dq0
                out[s, 1, 0] += dx * dq1
                out[s, 1, 1] += dy * dq1
    else:
        for f in range(fo.shape[0]):
            o = fo[f]
            s = fn[f]
            dx = cx[s] - cx[o]
            dy = cy[s] - cy[o]
            for k in range(K):
                dq = q[s, k] - q[o, k]
                if o < n_own:
                    out[o, k, 0] += dx * dq
                    out[o, k, 1] += dy * dq
                if s < n_own:
                    out[s, k, 0] += dx * dq
                    out[s, k, 1] += dy * dq
    for c in range(n_own):
        for k in range(K):
            bx = out[c, k, 0]
            by = out[c, k, 1]
            out[c, k, 0] = minv[c, 0, 0] * bx + minv[c, 0, 1] * by
            out[c, k, 1] = minv[c, 1, 0] * bx + minv[c, 1, 1] * by


@njit(cache=True)
def convection(u, grad, phi, fo, fn, fmx, fmy, cx, cy, vol, n_own, bc, bphi, bu, out):
    """``out[c] -= (1/V) sum_f Phi_f (u_f - u_P)`` (linear upwind; adds to ``out``).

    Boundary faces: inflow (``bphi < 0``) brings ``bu``; outflow adds nothing.
    """
    for f in range(fo.shape[0]):  # both components per face, each sum in face order
        o = fo[f]
        q = fn[f]
        ph = phi[f]
        up = o if ph >= 0.0 else q
        rx = fmx[f] - cx[up]
        ry = fmy[f] - cy[up]
        uf0 = u[up, 0] + grad[up, 0, 0] * rx + grad[up, 0, 1] * ry
        uf1 = u[up, 1] + grad[up, 1, 0] * rx + grad[up, 1, 1] * ry
        if o < n_own:
            v = vol[o]
            out[o, 0] -= ph * (uf0 - u[o, 0]) / v
            out[o, 1] -= ph * (uf1 - u[o, 1]) / v
        if q < n_own:
            v = vol[q]
            out[q, 0] += ph * (uf0 - u[q, 0]) / v
            out[q, 1] += ph * (uf1 - u[q, 1]) / v
    for j in range(bc.shape[0]):
        c = bc[j]
        if bphi[j] < 0.0:
            for k in range(2):
                out[c, k] -= bphi[j] * (bu[j, k] - u[c, k]) / vol[c]


@kernel_tuple
class ViscousFaces(NamedTuple):
    """The boundary faces as :func:`viscosity` reads them: their cells ``bc``,
    viscosities ``bmu``, lengths ``blen``, centre distances ``bdelta``, velocities ``bu``
    (faces x 2) and flags ``bvisc`` (the faces that take the wall/Dirichlet velocity)."""

    bc: np.ndarray
    bmu: np.ndarray
    blen: np.ndarray
    bdelta: np.ndarray
    bu: np.ndarray
    bvisc: np.ndarray


@njit(cache=True)
def viscosity(u, mu_f, rho, fo, fn, flen, fdelta, vol, n_own, bnd, out):
    """``out[c] += (1/(rho V)) sum_f mu_f L (u_N - u_P)/delta`` (adds to ``out``).

    ``bnd`` (:class:`ViscousFaces`): the faces with ``bnd.bvisc[j]`` take the
    wall/Dirichlet velocity ``bnd.bu[j]``.
    """
    bc = bnd.bc
    bmu = bnd.bmu
    blen = bnd.blen
    bdelta = bnd.bdelta
    bu = bnd.bu
    bvisc = bnd.bvisc
    for f in range(fo.shape[0]):  # both components per face, each sum in face order
        o = fo[f]
        q = fn[f]
        w = mu_f[f] * flen[f] / fdelta[f]
        d0 = w * (u[q, 0] - u[o, 0])
        d1 = w * (u[q, 1] - u[o, 1])
        if o < n_own:
            rv = rho[o] * vol[o]
            out[o, 0] += d0 / rv
            out[o, 1] += d1 / rv
        if q < n_own:
            rv = rho[q] * vol[q]
            out[q, 0] -= d0 / rv
            out[q, 1] -= d1 / rv
    for j in range(bc.shape[0]):
        if bvisc[j]:
            c = bc[j]
            w = bmu[j] * blen[j] / bdelta[j]
            for k in range(2):
                out[c, k] += w * (bu[j, k] - u[c, k]) / (rho[c] * vol[c])


@njit(cache=True)
def viscosity_transpose(grad, mu_f, rho, fo, fn, fw, fnx, fny, flen, vol, n_own, out):
    r"""``out[c] += (1/(rho V)) sum_f mu_f L (grad u)_f^T . n_f`` (adds to ``out``): the
    transposed part of the viscous stress, :math:`\nabla\cdot(\mu (\nabla u)^T)`,
    which vanishes for uniform ``mu`` in incompressible flow and is the jump of the
    normal stress at an interface between fluids of different viscosity.

    ``grad[c, k, j] = du_k / dx_j`` (:func:`ls_gradient`, halo updated), the face's
    gradient interpolated with ``fw``. Boundary faces add nothing (at a no-slip wall
    ``(grad u)^T . n = grad u_n = 0``; slip walls and open faces are left first order).
    """
    for f in range(fo.shape[0]):
        o = fo[f]
        q = fn[f]
        a = fw[f]
        b = 1.0 - a
        nx = fnx[f]
        ny = fny[f]
        t0 = (a * grad[o, 0, 0] + b * grad[q, 0, 0]) * nx + (a * grad[o, 1, 0] + b * grad[q, 1, 0]) * ny
        t1 = (a * grad[o, 0, 1] + b * grad[q, 0, 1]) * nx + (a * grad[o, 1, 1] + b * grad[q, 1, 1]) * ny
        w = mu_f[f] * flen[f]
        if o < n_own:
            rv = rho[o] * vol[o]
            out[o, 0] += w * t0 / rv
            out[o, 1] += w * t1 / rv
        if q < n_own:
            rv = rho[q] * vol[q]
            out[q, 0] -= w * t0 / rv
            out[q, 1] -= w * t1 / rv


@njit(cache=True)
def recon_matrices(fo, fn, fnx, fny, fe, flen, bc, bnx, bny, be, blen, n_own, out):
    """Inverses of ``sum_f L n e^T`` over all faces of each owned cell."""
    m = np.zeros((n_own, 4))
    for f in range(fo.shape[0]):
        for c in (fo[f], fn[f]):
            if c < n_own:
                m[c, 0] += flen[f] * fnx[f] * fe[f, 0]
                m[c, 1] += flen[f] * fnx[f] * fe[f, 1]
                m[c, 2] += flen[f] * fny[f] * fe[f, 0]
                m[c, 3] += flen[f] * fny[f] * fe[f, 1]
    for j in range(bc.shape[0]):
        c = bc[j]
        m[c, 0] += blen[j] * bnx[j] * be[j, 0]
        m[c, 1] += blen[j] * bnx[j] * be[j, 1]
        m[c, 2] += blen[j] * bny[j] * be[j, 0]
        m[c, 3] += blen[j] * bny[j] * be[j, 1]
    for c in range(n_own):
        a, b, cc, d = m[c, 0], m[c, 1], m[c, 2], m[c, 3]
        det = a * d - b * cc
        out[c, 0, 0] = d / det
        out[c, 0, 1] = -b / det
        out[c, 1, 0] = -cc / det
        out[c, 1, 1] = a / det


@njit(cache=True)
def reconstruct(acc_f, fo, fn, fnx, fny, flen, bc, bnx, bny, blen, bacc, minv, n_own, out):
    """Cell vectors ``out[c] = minv_c sum_f L n a_f`` from normal face accelerations."""
    s = np.zeros((n_own, 2))
    for f in range(fo.shape[0]):
        ax = flen[f] * fnx[f] * acc_f[f]
        ay = flen[f] * fny[f] * acc_f[f]
        for c in (fo[f], fn[f]):
            if c < n_own:
                s[c, 0] += ax
                s[c, 1] += ay
    for j in range(bc.shape[0]):
        c = bc[j]
        s[c, 0] += blen[j] * bnx[j] * bacc[j]
        s[c, 1] += blen[j] * bny[j] * bacc[j]
    for c in range(n_own):
        out[c, 0] = minv[c, 0, 0] * s[c, 0] + minv[c, 0, 1] * s[c, 1]
        out[c, 1] = minv[c, 1, 0] * s[c, 0] + minv[c, 1, 1] * s[c, 1]


@njit(cache=True)
def face_interp_normal(u, fo, fn, fw, fnx, fny, flen, out):
    """``out[f] = L n . (w u_o + (1 - w) u_n)``: the interpolated volume flux."""
    for f in range(fo.shape[0]):
        o = fo[f]
        q = fn[f]
        w = fw[f]
        ux = w * u[o, 0] + (1.0 - w) * u[q, 0]
        uy = w * u[o, 1] + (1.0 - w) * u[q, 1]
        out[f] = flen[f] * (fnx[f] * ux + fny[f] * uy)


@njit(cache=True)
def face_interp_vector(u, fo, fn, fw, out):
    """Linear interpolation of a cell vector field to the faces."""
    for f in range(fo.shape[0]):
        w = fw[f]
        out[f, 0] = w * u[fo[f], 0] + (1.0 - w) * u[fn[f], 0]
        out[f, 1] = w * u[fo[f], 1] + (1.0 - w) * u[fn[f], 1]


@njit(cache=True)
def face_interp(q, fo, fn, fw, out):
    """Linear interpolation of a cell scalar to the faces."""
    for f in range(fo.shape[0]):
        out[f] = fw[f] * q[fo[f]] + (1.0 - fw[f]) * q[fn[f]]


@njit(cache=True)
def face_harmonic(q, fo, fn, fw, out):
    """Weighted harmonic interpolation of a positive cell scalar to the faces,
    ``1 / (fw / q_P + (1 - fw) / q_N)`` (0 where either is 0): the face viscosity
    between fluids of different viscosity, the series resistance of two layers, so that
    the shear stress is continuous across an interface along a face."""
    for f in range(fo.shape[0]):
        a = q[fo[f]]
        b = q[fn[f]]
        if a <= 0.0 or b <= 0.0:
            out[f] = 0.0
        else:
            out[f] = 1.0 / (fw[f] / a + (1.0 - fw[f]) / b)


@njit(cache=True)
def face_acceleration(p, rho_f, fo, fn, fdelta, gn, out):
    """``a_f = g . e_f - (p_N - p_P) / (rho_f delta_f)`` (``gn`` holds ``g . e_f``)."""
    for f in range(fo.shape[0]):
        out[f] = gn[f] - (p[fn[f]] - p[fo[f]]) / (rho_f[f] * fdelta[f])


@njit(cache=True)
def divergence(phi, fo, fn, n_own, bc, bphi, out):
    """``out[c] = sum_f (+-) Phi_f`` over the faces of owned cells."""
    for c in range(n_own):
        out[c] = 0.0
    for f in range(fo.shape[0]):
        if fo[f] < n_own:
            out[fo[f]] += phi[f]
        if fn[f] < n_own:
            out[fn[f]] -= phi[f]
    for j in range(bc.shape[0]):
        out[bc[j]] += bphi[j]


@njit(cache=True)
def pressure_convection(p, phi, fo, fn, n_own, vol, out):
    """``out[c] = (1/V) sum_f Phi_f (p_up - p_P)``: the explicit ``u . grad p``."""
    for c in range(n_own):
        out[c] = 0.0
    for f in range(fo.shape[0]):
        o = fo[f]
        q = fn[f]
        up = o if phi[f] >= 0.0 else q
        if o < n_own:
            out[o] += phi[f] * (p[up] - p[o]) / vol[o]
        if q < n_own:
            out[q] -= phi[f] * (p[up] - p[q]) / vol[q]


@njit(cache=True, inline="always")
def vertex_mean(u, vol, vptr, vcells, k):
    """Volume-weighted mean of ``u`` over the cells around vertex key ``k``."""
    sx = 0.0
    sy = 0.0
    sv = 0.0
    for j in range(vptr[k], vptr[k + 1]):
        d = vcells[j]
        sx += u[d, 0] * vol[d]
        sy += u[d, 1] * vol[d]
        sv += vol[d]
    return sx / sv, sy / sv


@njit(cache=True)
def vertex_velocity(u, vol, vptr, vcells, keys, out):
    """Volume-weighted mean of ``u`` over the cells around each vertex key."""
    for i in range(keys.shape[0]):
        out[i, 0], out[i, 1] = vertex_mean(u, vol, vptr, vcells, keys[i])


@njit(cache=True)
def traced_face_points(faces, fva, fvb, fa, fb, fm, fw, fo, fn, u, vol, rings, dt, out):
    r"""End points and midpoint of the listed faces traced back over ``dt``:
    ``a - dt u_a``, ``b - dt u_b`` with the vertex velocities (:func:`vertex_mean` over
    ``rings = (vptr, vcells)``) and ``m - dt (w u_o + (1 - w) u_n)``, into rows ``i`` of
    ``out = (ab, bb, mb)`` for ``faces[i]``."""
    vptr, vcells = rings
    ab, bb, mb = out
    for i in range(faces.shape[0]):
        f = faces[i]
        vx, vy = vertex_mean(u, vol, vptr, vcells, fva[f])
        ab[i, 0] = fa[f, 0] - dt * vx
        ab[i, 1] = fa[f, 1] - dt * vy
        vx, vy = vertex_mean(u, vol, vptr, vcells, fvb[f])
        bb[i, 0] = fb[f, 0] - dt * vx
        bb[i, 1] = fb[f, 1] - dt * vy
        w = fw[f]
        o = fo[f]
        q = fn[f]
        for a in range(2):
            mb[i, a] = fm[f, a] - dt * (w * u[o, a] + (1.0 - w) * u[q, a])

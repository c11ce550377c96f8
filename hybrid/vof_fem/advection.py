r"""Geometric advection of the volume fraction (unsplit, flux-polygon, PLIC).

For a face ``f`` with end points ``a, b`` (normal ``n = rot(b - a)`` from owner ``o`` to
neighbour ``q``) the region swept through it in one step is the polygon
``Q = a, b, b', m', a'`` with ``a' = a - dt u(a)`` (end points and midpoint traced
back; ``m'`` moved along the normal of ``b'a'`` until ``A(Q) = Phi dt`` exactly).
Neighbouring faces share their traced vertices, so the swept polygons tile the
Lagrangian pre-image of every cell. ``Q`` is intersected with every cell ``d`` around
the face's end points and, in mixed cells, with the PLIC half-plane
``H_d = {n_d . (x - x_d) <= s_d}`` (full cells: all of it, empty: none); the signed
fluid area is the fluid volume crossing the face (positive from ``o`` to ``q``). What
of ``Q`` lies outside those cells (never at Courant <= 0.5) is carried with the upwind
cell's ``alpha``:

.. math::

    F_f = \sum_d A(Q \cap C_d \cap H_d)
          + \Big(\Phi_f \delta t - \sum_d A(Q \cap C_d)\Big)\,\alpha_{up}.

Update of the owned cells (prescribed flows; the pressure-coupled solver carries phase
masses with these fluxes instead, :mod:`hybrid.vof_fem.phase_mass`):

.. math::

    \alpha_c^{n+1} = \alpha_c^n - \frac{1}{V_c}\sum_f \pm F_f .

Conservative bounding: values outside ``[0, 1]`` are repaired by face-local transfers
of the excess (deficit) to neighbours with room (content), each face moving at most
``1/n_faces`` of either cell's excess and room, so the exchange is antisymmetric and
conserves volume exactly; what is left beyond ``[-1e-12, 1 + 1e-12]`` (up to
``CLIP_MAX``) is clipped and counted; larger violations are left for the solver's check,
which stops the run.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numba import njit

from hybrid.kernel_tuple import kernel_tuple
from hybrid.vof_fem.plic import FULL, MIXED
from hybrid.vof_fem.polygon import MAXV, clip, clipped_area, signed_area


@kernel_tuple
class SweptMesh(NamedTuple):
    """The mesh arrays the swept-region fluxes read (:class:`~hybrid.vof_fem.faces.FVMesh`'s,
    shared): per interior face its owner ``fo``, neighbour ``fn`` and end points ``fa``,
    ``fb``; the cells around its ends, ``cand[cand_ptr[f]:cand_ptr[f + 1]]``; per cell its
    polygon ``cvx, cvy`` (``nvert`` vertices) and centroid ``cx, cy``."""

    fo: np.ndarray
    fn: np.ndarray
    fa: np.ndarray
    fb: np.ndarray
    cand_ptr: np.ndarray
    cand: np.ndarray
    cvx: np.ndarray
    cvy: np.ndarray
    nvert: np.ndarray
    cx: np.ndarray
    cy: np.ndarray


def swept_mesh(fv: Any) -> SweptMesh:
    """The :class:`SweptMesh` of an ``FVMesh``."""
    return SweptMesh(fv.fo, fv.fn, fv.fa, fv.fb, fv.cand_ptr, fv.cand, fv.cvx, fv.cvy,
                     fv.nvert, fv.cx, fv.cy)


#: |alpha - clamp(alpha)| above this after bounding is clipped and counted ...
CLIP_TOL = 1e-12
#: ... up to this; a larger violation is left for the solver's check (a failure)
CLIP_MAX = 1e-6


@njit(cache=True)
def _clip_to_cell(px, py, m, cvx, cvy, nv, d, bx, by, cx_, cy_):
    """Clip polygon ``p[:m]`` to convex cell ``d``; result in ``b``; returns count.

    An edge with every vertex inside its half-plane is skipped (clipping would return
    the same vertices in the same order); one with every vertex outside ends it.
    """
    k = m
    for i in range(m):
        bx[i] = px[i]
        by[i] = py[i]
    for j in range(nv):
        j1 = j + 1 if j + 1 < nv else 0
        ex = cvx[d, j1] - cvx[d, j]
        ey = cvy[d, j1] - cvy[d, j]
        nx = ey
        ny = -ex
        s = nx * cvx[d, j] + ny * cvy[d, j]
        n_in = 0
        for i in range(k):
            if nx * bx[i] + ny * by[i] - s <= 0.0:
                n_in += 1
        if n_in == 0:
            return 0
        if n_in == k:
            continue
        k = clip(bx, by, k, nx, ny, s, cx_, cy_)
        for i in range(k):
            bx[i] = cx_[i]
            by[i] = cy_[i]
        if k < 3:
            return 0
    return k


@njit(cache=True)
def _uniform_flag(plic, cand, k0, k1):
    """The flag shared by candidate cells ``cand[k0:k1]`` when all are EMPTY or all
    FULL, else -1 (the face needs its swept polygon)."""
    fl = plic[cand[k0], 0]
    if fl == MIXED:
        return -1
    for k in range(k0 + 1, k1):
        if plic[cand[k], 0] != fl:
            return -1
    return fl


@njit(cache=True)
def _face_flux(f, mesh, k0, k1, ax, ay, bxb, byb, mx, my, vf, alpha, plic, work):
    """Fluid-0 volume through face ``f`` from its swept polygon (see
    :func:`face_fluxes`); ``(ax, ay)``, ``(bxb, byb)``, ``(mx, my)`` are the traced-back
    end points and midpoint, ``vf`` the face's ``Phi dt``, ``work`` the scratch
    ``(px, py, bx, by, tx, ty)`` (the pentagon, two clip buffers)."""
    fo, fn, fa, fb, cand = mesh.fo, mesh.fn, mesh.fa, mesh.fb, mesh.cand
    cvx, cvy, nvert, cx, cy = mesh.cvx, mesh.cvy, mesh.nvert, mesh.cx, mesh.cy
    px, py, bx, by, tx, ty = work
    px[0] = fa[f, 0]
    py[0] = fa[f, 1]
    px[1] = fb[f, 0]
    py[1] = fb[f, 1]
    px[2] = bxb
    py[2] = byb
    px[4] = ax
    py[4] = ay
    # fifth vertex: the traced-back midpoint, moved so that the area is exactly Phi dt
    ex = px[4] - px[2]
    ey = py[4] - py[2]
    el = np.sqrt(ex * ex + ey * ey)
    px[3] = mx
    py[3] = my
    if el > 0.0:
        area = 0.0
        for i in range(5):
            j = i + 1 if i < 4 else 0
            area += px[i] * py[j] - px[j] * py[i]
        area *= 0.5
        # moving m' by lam * rot(e)/el changes the area by lam * el / 2
        lam = 2.0 * (vf - area) / el
        px[3] += lam * ey / el
        py[3] -= lam * ex / el
    covered = 0.0
    fluid = 0.0
    for k in range(k0, k1):
        d = cand[k]
        m = _clip_to_cell(px, py, 5, cvx, cvy, nvert[d], d, bx, by, tx, ty)
        if m < 3:
            continue
        area = signed_area(bx, by, m)
        covered += area
        flag = plic[d, 0]
        if flag == FULL:
            fluid += area
        elif flag == MIXED:
            nx = plic[d, 1]
            ny = plic[d, 2]
            s = plic[d, 3] + nx * cx[d] + ny * cy[d]
            fluid += clipped_area(bx, by, m, nx, ny, s, tx, ty)
    up = fo[f] if vf >= 0.0 else fn[f]
    return fluid + (vf - covered) * alpha[up]


@njit(cache=True)
def face_fluxes(mesh, a_back, b_back, m_back, vflux, alpha, plic, out):
    """Fluid-0 volume ``out[f]`` crossing each interior face in one step.

    The swept polygon ``a, b, b', m', a'`` (``m'`` the traced-back face midpoint,
    moved along the normal of ``b' a'`` so that the polygon's area is exactly
    ``Phi dt``) is intersected with every cell around the face's
    end points (``cand``) and, in mixed cells, with the PLIC half-plane; ``a_back,
    b_back`` (nf, 2) are the traced-back end points, ``vflux`` the exact ``Phi dt``.
    Faces whose candidate cells are all full (all empty) carry ``Phi dt`` (zero).
    ``mesh`` is the :class:`SweptMesh`.
    """
    work = (np.empty(5), np.empty(5), np.empty(MAXV), np.empty(MAXV), np.empty(MAXV),
            np.empty(MAXV))
    cand_ptr, cand = mesh.cand_ptr, mesh.cand
    for f in range(mesh.fo.shape[0]):
        k0 = cand_ptr[f]
        k1 = cand_ptr[f + 1]
        fl = _uniform_flag(plic, cand, k0, k1)
        if fl >= 0:
            out[f] = vflux[f] if fl == FULL else 0.0
            continue
        out[f] = _face_flux(f, mesh, k0, k1, a_back[f, 0], a_back[f, 1], b_back[f, 0],
                            b_back[f, 1], m_back[f, 0], m_back[f, 1], vflux[f], alpha, plic,
                            work)


@njit(cache=True)
def split_faces(cand_ptr, cand, plic, vflux, out, faces):
    """Fluxes of the faces between pure cells; list the others.

    Faces whose candidate cells are all full get ``out[f] = Phi dt``, all empty
    ``0`` (as in :func:`face_fluxes`); the remaining faces (near the interface) are
    written to ``faces``, ascending. Returns their count.
    """
    # the flags as bytes: the candidates' look-ups stay in cache
    flag = np.empty(plic.shape[0], dtype=np.int8)
    for c in range(plic.shape[0]):
        flag[c] = np.int8(plic[c, 0])
    k = 0
    for f in range(cand_ptr.shape[0] - 1):
        k0 = cand_ptr[f]
        k1 = cand_ptr[f + 1]
        fl = flag[cand[k0]]
        uniform = fl != MIXED
        for j in range(k0 + 1, k1):
            if not uniform:
                break
            uniform = flag[cand[j]] == fl
        if uniform:
            out[f] = vflux[f] if fl == FULL else 0.0
        else:
            faces[k] = f
            k += 1
    return k


@njit(cache=True)
def face_end_points(faces, end_a, end_b, slot, ends, ia, ib):
    """Distinct end points of the listed faces.

    ``end_a[f], end_b[f]`` number the end points of face ``f``; ``ends[:k]`` receives
    the distinct numbers of those of ``faces`` in order of first use, ``ia[i], ib[i]``
    the positions in ``ends`` of face ``faces[i]``'s ends. ``slot`` (one per end point)
    must be all ``-1`` and is left so. Returns ``k``.
    """
    k = 0
    for i in range(faces.shape[0]):
        f = faces[i]
        for j in range(2):
            e = end_a[f] if j == 0 else end_b[f]
            if slot[e] < 0:
                slot[e] = k
                ends[k] = e
                k += 1
            if j == 0:
                ia[i] = slot[e]
            else:
                ib[i] = slot[e]
    for i in range(k):
        slot[ends[i]] = -1
    return k


@njit(cache=True)
def face_fluxes_listed(faces, mesh, a_back, b_back, m_back, vflux, alpha, plic, out):
    """:func:`face_fluxes` of the listed faces only (see :func:`split_faces`).

    ``a_back, b_back, m_back`` (len(faces), 2) are the traced-back end points and
    midpoint of ``faces[i]`` in row ``i``.
    """
    work = (np.empty(5), np.empty(5), np.empty(MAXV), np.empty(MAXV), np.empty(MAXV),
            np.empty(MAXV))
    cand_ptr = mesh.cand_ptr
    for i in range(faces.shape[0]):
        f = faces[i]
        out[f] = _face_flux(f, mesh, cand_ptr[f], cand_ptr[f + 1], a_back[i, 0], a_back[i, 1],
                            b_back[i, 0], b_back[i, 1], m_back[i, 0], m_back[i, 1], vflux[f],
                            alpha, plic, work)


@njit(cache=True)
def apply_fluxes(alpha, vol, fo, fn, flux, n_own, out):
    """``out[c] = alpha[c] - sum_f (+-) flux_f / V_c`` for owned cells."""
    for c in range(n_own):
        out[c] = alpha[c] * vol[c]
    for f in range(fo.shape[0]):
        o = fo[f]
        q = fn[f]
        if o < n_own:
            out[o] -= flux[f]
        if q < n_own:
            out[q] += flux[f]
    for c in range(n_own):
        out[c] /= vol[c]


@njit(cache=True)
def _transfer(ao, aq, vo, vq, wo, wq):
    """Volume moved from ``o`` to ``q`` by one face of a bounding sweep."""
    t = 0.0
    # excess above 1 flows to room below 1
    if ao > 1.0 and aq < 1.0:
        t += min((ao - 1.0) * vo * wo, (1.0 - max(aq, 0.0)) * vq * wq)
    if aq > 1.0 and ao < 1.0:
        t -= min((aq - 1.0) * vq * wq, (1.0 - max(ao, 0.0)) * vo * wo)
    # deficit below 0 is filled from content above 0
    if ao < 0.0 and aq > 0.0:
        t -= min(-ao * vo * wo, min(aq, 1.0) * vq * wq)
    if aq < 0.0 and ao > 0.0:
        t += min(-aq * vq * wq, min(ao, 1.0) * vo * wo)
    return t


@njit(cache=True)
def bound_transfer(alpha, vol, nvert, fo, fn, n_own, out):
    """One sweep of face-local conservative bounding; returns the largest violation.

    ``alpha`` (extended, halo up to date) in, ``out`` (owned) the repaired values.
    """
    for c in range(n_own):
        out[c] = alpha[c] * vol[c]
    worst = 0.0
    for f in range(fo.shape[0]):
        o = fo[f]
        q = fn[f]
        ao = alpha[o]
        aq = alpha[q]
        if 0.0 <= ao <= 1.0 and 0.0 <= aq <= 1.0:
            continue
        t = _transfer(ao, aq, vol[o], vol[q], 1.0 / nvert[o], 1.0 / nvert[q])
        if o < n_own:
            out[o] -= t
        if q < n_own:
            out[q] += t
    for c in range(n_own):
        out[c] /= vol[c]
        v = max(out[c] - 1.0, -out[c])
        if v > worst:
            worst = v
    return worst


@njit(cache=True)
def bound_sweep(alpha, vol, exact, tiny, winv, fo, fn, n_own, cf_ptr, cf, fmark, cmark,
                cells, work):
    """:func:`bound_transfer` in place on ``alpha[:n_own]``, visiting only the faces
    of cells outside ``[0, 1]``.

    ``winv = 1 / nvert`` (the face weights of :func:`bound_transfer`, same bits);
    ``cf_ptr, cf``: CSR of the interior faces of every extended cell. ``fmark`` (one
    per face) and ``cmark`` (one per owned cell) must be all ``False`` and are left
    so; ``cells`` (int, twice the owned cells) and ``work`` (owned cells) are scratch.
    The faces are visited in ascending order, the cells they touch become
    ``(alpha V - sum_f (+-) t_f) / V``, and every other owned cell
    ``(alpha V) / V`` unless that is ``alpha`` exactly: ``exact[c]`` (``V_c`` a power of
    two) and not ``0 < |alpha| < tiny`` (``2^-1022 / min V``: a subnormal product). So
    the result is bit for bit that of :func:`bound_transfer`.

    Returns the largest ``max(alpha - 1, -alpha)`` over the owned cells that changed
    or stayed outside ``[0, 1]`` (``-inf`` if none; NaN if one is NaN): positive
    exactly when :func:`violation` of the result is.
    """
    nt = 0
    worst = -np.inf
    for c in range(alpha.shape[0]):
        a = alpha[c]
        if 0.0 <= a <= 1.0:
            if (a < tiny and a != 0.0 or not exact[c]) and c < n_own:
                cells[nt] = c  # rescaled below (unless a face touches it)
                nt += 1
            continue
        if c < n_own and cf_ptr[c] == cf_ptr[c + 1]:  # nothing can repair it
            v = max(a - 1.0, -a)
            if v != v or v > worst:
                worst = v
        for j in range(cf_ptr[c], cf_ptr[c + 1]):
            fmark[cf[j]] = True
    n_rescale = nt
    for f in range(fo.shape[0]):
        if not fmark[f]:
            continue
        fmark[f] = False
        o = fo[f]
        q = fn[f]
        t = _transfer(alpha[o], alpha[q], vol[o], vol[q], winv[o], winv[q])
        if o < n_own:
            if not cmark[o]:
                cmark[o] = True
                cells[nt] = o
                nt += 1
                work[o] = alpha[o] * vol[o]
            work[o] -= t
        if q < n_own:
            if not cmark[q]:
                cmark[q] = True
                cells[nt] = q
                nt += 1
                work[q] = alpha[q] * vol[q]
            work[q] += t
    for i in range(nt):
        c = cells[i]
        if i < n_rescale and cmark[c]:
            continue  # touched by a face: done below with its transfers
        if i < n_rescale:
            a = alpha[c] * vol[c] / vol[c]
        else:
            a = work[c] / vol[c]
            cmark[c] = False
        alpha[c] = a
        v = max(a - 1.0, -a)
        if v != v or v > worst:
            worst = v
    return worst


def exact_rescale(vol: np.ndarray) -> tuple[np.ndarray, float]:
    """Cells whose ``(alpha V) / V`` is ``alpha`` exactly, for :func:`bound_sweep`.

    Parameters
    ----------
    vol : ndarray
        Volumes of the extended cells (all of them: the kernel reads ``exact`` there).

    Returns
    -------
    exact : ndarray of bool
        ``V`` is a power of two.
    tiny : float
        ``2^-1022 / min V``: below it (and above 0) ``alpha V`` may be subnormal.
    """
    exact = np.frexp(vol)[0] == 0.5
    tiny = float(2.0 ** -1022 / np.min(vol)) if len(vol) else 0.0
    return exact, tiny


@njit(cache=True)
def violation(alpha, n_own):
    """``max_c max(alpha_c - 1, -alpha_c)`` over the owned cells (NaN if one is NaN,
    ``-inf`` without cells)."""
    worst = -np.inf
    for c in range(n_own):
        a = alpha[c]
        if a != a:
            return a
        v = max(a - 1.0, -a)
        if v > worst:
            worst = v
    return worst


def cell_faces(fo: np.ndarray, fn: np.ndarray, n_ext: int) -> tuple[np.ndarray, np.ndarray]:
    """CSR ``(ptr, faces)`` of the interior faces of every extended cell (ascending).

    Parameters
    ----------
    fo, fn : ndarray of int
        Owner and neighbour (extended numbering) of each interior face.
    n_ext : int
        Number of extended cells.

    Returns
    -------
    ptr : ndarray of int64, shape (n_ext + 1,)
    faces : ndarray of int64, shape (2 * len(fo),)
    """
    nf = len(fo)
    cells = np.concatenate([fo, fn]).astype(np.int64)
    faces = np.concatenate([np.arange(nf), np.arange(nf)]).astype(np.int64)
    order = np.lexsort((faces, cells))
    ptr = np.zeros(n_ext + 1, dtype=np.int64)
    np.cumsum(np.bincount(cells, minlength=n_ext), out=ptr[1:])
    return ptr, faces[order]


@njit(cache=True)
def clip_alpha(alpha, vol, n_own, tol, tmax):
    """Clip owned ``alpha`` in ``[-tmax, -tol)`` and ``(1 + tol, 1 + tmax]``; return
    (count, clipped volume). Larger violations are left untouched (a failure)."""
    count = 0
    dv = 0.0
    for c in range(n_own):
        a = alpha[c]
        if a < -tmax or a > 1.0 + tmax:
            continue
        if a < -tol:
            dv += -a * vol[c]
            alpha[c] = 0.0
            count += 1
        elif a > 1.0 + tol:
            dv += (a - 1.0) * vol[c]
            alpha[c] = 1.0
            count += 1
    return count, dv

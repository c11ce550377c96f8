"""Slow references of the coupling's fast kernels: plain loops or NumPy over all pairs,
written for reading, that the tests compare the kernels with."""

from __future__ import annotations

import numpy as np

from hybrid.coupling.shepard import Shape, quintic_w
from hybrid.eos import pressure
from hybrid.vof_fem.momentum import ls_gradient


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


def nearest_d2_reference(x: np.ndarray, r: np.ndarray, radius: float) -> np.ndarray:
    """All-pairs NumPy reference of :func:`hybrid.coupling.cells.nearest_d2`."""
    d = np.asarray(x, float)[:, None, :] - np.asarray(r, float)[None, :, :]
    d2 = (d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]).min(axis=1)
    return np.where(d2 < radius**2, d2, np.inf)


def near_lists_reference(xc: np.ndarray, r: np.ndarray, r2max: float,
                         full: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """All-pairs NumPy reference of :func:`hybrid.coupling.cells.near_lists`."""
    d = np.asarray(xc, float)[:, None, :] - np.asarray(r, float)[None, :, :]
    hit = (d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1] < r2max) | np.asarray(full)[:, None]
    ptr = np.concatenate([[0], np.cumsum(hit.sum(axis=1))]).astype(np.int64)
    return ptr, np.nonzero(hit)[1].astype(np.int64)


def shepard_reference(targets: np.ndarray, x: np.ndarray, values: np.ndarray,
                      volumes: np.ndarray, H: float, w: Shape = quintic_w,
                      period: tuple[float, float] = (0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """All-pairs NumPy Shepard interpolation (the slow reference of
    :func:`hybrid.coupling.shepard.shepard`)."""
    targets = np.asarray(targets, float)
    x = np.asarray(x, float)
    vals = np.asarray(values, float)
    scalar = vals.ndim == 1
    vals = vals.reshape(len(x), -1)
    d = targets[:, None, :] - x[None, :, :]
    for a in range(2):
        if period[a] > 0:
            d[..., a] -= period[a] * np.rint(d[..., a] / period[a])
    q = np.linalg.norm(d, axis=-1) / H
    wq = np.vectorize(w, otypes=[float])(q) * (q < 1.0)
    weights = wq * np.asarray(volumes, float)[None, :]
    s = weights.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(s[:, None] > 0, weights @ vals / s[:, None], np.nan)
    return (out[:, 0] if scalar else out), s


def segment_values_reference(n, x, u, rho, m, fluid, kind, kinds, rho0_f, c_f, gamma_f, p_b,
                             F):
    """The particles of ``kinds`` in ``[0, n)`` as Shepard inputs, by NumPy masks:
    positions, values ``[p, u_x, u_y, one-hot alpha]`` with ``p`` from the EOS of ``rho``,
    and volumes ``m / rho`` (the slow reference of the inputs
    :func:`hybrid.coupling.shepard.shepard_particles` reads)."""
    use = np.isin(kind[:n], kinds)
    fl = fluid[:n][use]
    onehot = np.zeros((len(fl), F))
    onehot[np.arange(len(fl)), fl] = 1.0
    r = rho[:n][use]
    p = pressure(r, rho0_f[fl], c_f[fl], gamma_f[fl], p_b)
    vals = np.column_stack([p, u[:n][use], onehot])
    return x[:n][use], vals, m[:n][use] / r


def prescribed_mass_reference(alpha_s, rho_s, u_s, n_s, area_s, dt):
    """NumPy reference of :func:`hybrid.coupling.mass_flux.prescribed_mass`."""
    un = np.einsum("sd,sd->s", u_s, n_s)
    return -alpha_s * rho_s * (area_s * un * dt)[:, None]


def predicted_mass_reference(x, ut, rho, a, l, r_s, n_s, dt):
    """NumPy reference of eq. (8) for arrays of particles against one segment."""
    gap = np.maximum((r_s - x) @ n_s - 0.5 * l, 0.0)
    return -rho * a * ((ut @ n_s) * dt - gap)


def _nearest_scan(p, k, cand, x, fluid, skip, radius, not_full, m, m_max, exclude=-1):
    """Brute force: the candidate of fluid k nearest to p strictly within radius (lowest
    index on ties), optionally only those not full."""
    best = [(float(((x[cand[c]] - p) ** 2).sum()), c) for c in range(len(cand))
            if cand[c] != exclude and not skip[c] and (k < 0 or fluid[cand[c]] == k)
            and not (not_full and m[cand[c]] >= m_max[k])]
    best = [(d2, c) for d2, c in best if d2 < radius * radius]
    return min(best)[1] if best else -1


def _fill_scan(dm, p, k, cand, x, fluid, m, m_max, radius, skip, exclude=-1):
    while dm > 0.0:
        c = _nearest_scan(p, k, cand, x, fluid, skip, radius, True, m, m_max, exclude)
        if c < 0:
            break
        put = min(dm, m_max[k] - m[cand[c]])
        m[cand[c]] += put
        dm -= put
    return dm


def _crowded_scan(s, k, born, cand, x, fluid, skip, m, m_max, r_s, n_s, dx, clearance, gap):
    b = _nearest_scan(r_s[s], -1, cand, x, fluid, skip, clearance, False, m, m_max)
    if b >= 0:
        return b
    centre = r_s[s] - n_s[s] * (0.5 * born / m_max[k] * dx)
    return _nearest_scan(centre, -1, cand, x, fluid, skip, gap, False, m, m_max)


def _front_scan(s, cand, col, depth, skip):
    """The shallowest undrained candidate of segment s's column, any fluid (-1, inf)."""
    best = sorted((depth[c], c) for c in range(len(cand)) if col[c] == s and not skip[c])
    return (best[0][1], best[0][0]) if best else (-1, np.inf)


def split_excess_reference(cand, x, col, depth, fluid, m, m_min, m_max, r_s, n_s, dx,
                           clearance, gap, radius, skip, born, xs, xf, xm):
    """Reference of :func:`hybrid.coupling.particle_count.split_excess`: the fronts by a
    scan of every column, the searches brute force."""
    fronts = {s: _front_scan(s, cand, col, depth, skip) for s in range(len(r_s))}
    n = 0
    for c in range(len(cand)):
        i, k = cand[c], fluid[cand[c]]
        if skip[c] or m[i] - m_max[k] < m_min[k]:
            continue
        excess = _fill_scan(m[i] - m_max[k], x[i], k, cand, x, fluid, m, m_max, radius, skip,
                            exclude=i)
        m[i] = m_max[k]
        s = col[c]
        out = min(excess, m_max[k])
        if (excess >= m_min[k] and s >= 0 and not born[s, k] and fronts[s][1] >= clearance
                and _crowded_scan(s, k, out, cand, x, fluid, skip, m, m_max, r_s, n_s, dx,
                                  clearance, gap) < 0):
            xs[n], xf[n], xm[n] = s, k, out
            born[s, k] = True
            n += 1
            excess -= out
        m[i] += excess
    return n


def reference_ghost_states(outer, x):
    """The reconstruction with gradients over all cells and a fresh nearest-cell query."""
    vof = outer.vof
    fv = vof.fv
    _, c = outer._tree.query(x)
    r = x - outer.centroids[c]
    g = np.zeros((fv.n_ext, 2, 2))
    ls_gradient(np.ascontiguousarray(vof.u), fv.fo, fv.fn, fv.cx, fv.cy, vof.flow.ls_minv,
                fv.n_own, g)
    gu = g[: fv.n_own].copy()
    pa = np.column_stack([vof.p, vof.alpha])
    ls_gradient(pa, fv.fo, fv.fn, fv.cx, fv.cy, vof.flow.ls_minv, fv.n_own, g)
    gpa = g[: fv.n_own].copy()
    u = vof.u[c] + np.einsum("gij,gj->gi", gu[c], r)
    p = vof.p[c] + np.einsum("gj,gj->g", gpa[c, 0], r)
    a_lin = vof.alpha[c] + np.einsum("gj,gj->g", gpa[c, 1], r)
    a0 = np.clip(a_lin, 0.0, 1.0)
    flow = vof.flow
    if flow is not None and flow.capillary:
        # each ghost's own phase: p_c + sigma kappa (C_g - alpha_c) in a mixed cell,
        # the cell's pressure in a pure cell beside one, else p_lin
        k = flow.kappa[c]
        colour = (a0 >= 0.5).astype(float)
        beside = np.any(gpa[c, 1] != 0.0, axis=1)
        p = np.where(k != 0.0, vof.p[c] + flow.sigma * k * (colour - vof.alpha[c]),
                     np.where(beside, vof.p[c], p))
    return p, u, np.column_stack([a0, 1.0 - a0])

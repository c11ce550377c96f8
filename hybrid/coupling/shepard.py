r"""Shepard interpolation from SPH particles to points (segments, probes).

.. math::  \langle f\rangle(\vec x) = \frac{\sum_j f_j V_j W(|\vec x - \vec x_j|, H)}
                                          {\sum_j V_j W(|\vec x - \vec x_j|, H)}

(Shepard 1968; in SPH e.g. Liu & Liu, *Smoothed Particle Hydrodynamics*, 2003, §4). The
kernel's normalisation cancels, so only its shape ``w(q)``, ``q = r/H`` on ``[0, 1]``,
enters: pass any ``@njit`` shape function. The default is the quintic B-spline of
:mod:`hybrid.sph.kernels`. Constants are reproduced exactly (to round-off) wherever a
point has neighbours; a linear field is reproduced where the weighted neighbour
centroid coincides with the point (e.g. lattice points and cell centres of a full
lattice; along the interface, tangentially only, since particles are on one side).

The fast path bins the particles into cells of size ``H`` (periodic directions wrap)
and visits the 3x3 neighbouring cells of each target in a ``prange`` loop; the NumPy
all-pairs formula in the tests' references is what it is tested against. The
fast kernel takes the shape function as an argument, so numba compiles it per process
(about 2 s) instead of caching it.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from numba import njit, prange

from hybrid.coupling.cells import bin_points

try:  # the SPH kernels are the single source of truth when present
    from hybrid.sph.kernels import quintic_w
except ImportError:  # pragma: no cover - only before hybrid.sph.kernels exists

    @njit(cache=True)
    def quintic_w(q):
        """Quintic B-spline shape on ``q = r/H`` (support ``H = 3h``), unnormalised."""
        a, b, c = 1.0 - q, 2.0 / 3.0 - q, 1.0 / 3.0 - q
        w = 0.0
        if a > 0.0:
            w += a**5
            if b > 0.0:
                w -= 6.0 * b**5
                if c > 0.0:
                    w += 15.0 * c**5
        return w

Shape = Callable[[float], float]


@njit(parallel=True)  # not cached: numba cannot cache a function taking a kernel
def _shepard_binned(targets, x, values, volumes, H, w, lo, ncell, h_cell, period, order, start,
                    out, wsum):
    nx, ny = ncell[0], ncell[1]
    nc = values.shape[1]
    for t in prange(targets.shape[0]):
        tx, ty = targets[t, 0], targets[t, 1]
        cx = int(np.floor((tx - lo[0]) / h_cell[0]))
        cy = int(np.floor((ty - lo[1]) / h_cell[1]))
        acc = np.zeros(nc)
        s = 0.0
        for ox in range(-1, 2):
            ix = cx + ox
            if period[0] > 0.0:
                ix = ix % nx
            elif ix < 0 or ix >= nx:
                continue
            for oy in range(-1, 2):
                iy = cy + oy
                if period[1] > 0.0:
                    iy = iy % ny
                elif iy < 0 or iy >= ny:
                    continue
                c = ix * ny + iy
                for p in range(start[c], start[c + 1]):
                    j = order[p]
                    dx = tx - x[j, 0]
                    dy = ty - x[j, 1]
                    if period[0] > 0.0:
                        dx -= period[0] * np.rint(dx / period[0])
                    if period[1] > 0.0:
                        dy -= period[1] * np.rint(dy / period[1])
                    q = np.sqrt(dx * dx + dy * dy) / H
                    if q < 1.0:
                        wv = volumes[j] * w(q)
                        s += wv
                        for k in range(nc):
                            acc[k] += wv * values[j, k]
        wsum[t] = s
        for k in range(nc):
            out[t, k] = acc[k] / s if s > 0.0 else np.nan


def _grid(lo: np.ndarray, hi: np.ndarray, H: float,
          per: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cells per direction and their size (``>= H``, so 3x3 cells cover the support)."""
    size = hi - lo
    ncell = np.maximum(np.floor(size / H).astype(np.int64), 1)
    h_cell = size / ncell
    # 3x3 cells must not double count when a periodic direction has < 3 cells
    if np.any((per > 0) & (ncell < 3)):
        raise ValueError("shepard: a periodic direction must be at least 3 H long")
    return ncell, h_cell


def shepard(targets: np.ndarray, x: np.ndarray, values: np.ndarray, volumes: np.ndarray,
            H: float, w: Shape = quintic_w, box: tuple | None = None,
            period: tuple[float, float] = (0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """Shepard-interpolate ``values`` at ``x`` (with ``volumes``) to ``targets``.

    Parameters
    ----------
    targets : (T, 2) points.
    x : (N, 2) particle positions.
    values : (N,) or (N, C) particle values.
    volumes : (N,) particle volumes ``m / rho``.
    H : kernel support radius.
    w : ``@njit`` kernel shape ``w(q)``, zero for ``q >= 1``.
    box : ``(lo, hi)`` of the domain; required along periodic directions (the period
        must be ``hi - lo``), else the particles' bounding box.
    period : period per direction, 0 for none.

    Returns
    -------
    values : (T,) or (T, C); NaN where a target has no neighbour.
    weight : (T,) ``sum_j V_j w(q_ij)`` (0: no neighbour).
    """
    targets = np.ascontiguousarray(targets, dtype=float)
    x = np.ascontiguousarray(x, dtype=float)
    vals = np.asarray(values, dtype=float)
    scalar = vals.ndim == 1
    vals = np.ascontiguousarray(vals.reshape(len(x), -1))
    vol = np.ascontiguousarray(volumes, dtype=float)
    per = np.asarray(period, dtype=float)
    if box is None:
        if np.any(per > 0):
            raise ValueError("shepard: a periodic direction needs box=(lo, hi)")
        both = np.vstack([x, targets]) if len(x) else targets
        lo, hi = both.min(axis=0) - H, both.max(axis=0) + H
    else:
        lo, hi = np.asarray(box[0], float), np.asarray(box[1], float)
    size = hi - lo
    ncell, h_cell = _grid(lo, hi, H, per)
    if len(x) and box is not None:
        inside = np.all((x >= lo - 1e-12 * size) & (x <= hi + 1e-12 * size))
        if not inside:
            raise ValueError("shepard: particles outside box")
    order, start = bin_points(x, np.arange(len(x)), lo, h_cell, ncell)
    out = np.empty((len(targets), vals.shape[1]))
    wsum = np.empty(len(targets))
    _shepard_binned(targets, x, vals, vol, float(H), w, lo, ncell, h_cell, per, order, start,
                    out, wsum)
    return (out[:, 0] if scalar else out), wsum


@njit(cache=True)
def _count_outside(x, rows, lo, hi, tol):
    """How many of the particles ``rows`` lie outside ``[lo - tol, hi + tol]``."""
    outside = 0
    for a in range(rows.shape[0]):
        i = rows[a]
        for d in range(2):
            if x[i, d] < lo[d] - tol[d] or x[i, d] > hi[d] + tol[d]:
                outside += 1
                break
    return outside


@njit(cache=True, parallel=True)
def _shepard_states(targets, x, u, p, V, fluid, H, lo, ncell, h_cell, period, order, start,
                    out, wsum):
    """:func:`_shepard_binned` with the quintic shape and the values
    ``[p, u_x, u_y, one-hot fluid]`` read from the particle arrays (same sums, in the
    same order). The shape is bound at compile time, not passed: the kernel is cached,
    and no dispatcher argument is typed at every call (about 25 us each). Parallel over
    the targets: each target's sums run in the same order on one thread."""
    w = quintic_w
    nx, ny = ncell[0], ncell[1]
    nc = out.shape[1]
    # pairs beyond H are skipped before the square root: r^2 > H^2 (1 + 1e-12) means
    # q > 1 surely, so the pairs kept and their q are those of _shepard_binned
    skip2 = H * H * (1.0 + 1e-12)
    hx, hy = 0.5 * period[0], 0.5 * period[1]
    for t in prange(targets.shape[0]):
        tx, ty = targets[t, 0], targets[t, 1]
        cx = int(np.floor((tx - lo[0]) / h_cell[0]))
        cy = int(np.floor((ty - lo[1]) / h_cell[1]))
        for k in range(nc):
            out[t, k] = 0.0
        s = 0.0
        for ox in range(-1, 2):
            ix = cx + ox
            if period[0] > 0.0:
                ix = ix % nx
            elif ix < 0 or ix >= nx:
                continue
            for oy in range(-1, 2):
                iy = cy + oy
                if period[1] > 0.0:
                    iy = iy % ny
                elif iy < 0 or iy >= ny:
                    continue
                c = ix * ny + iy
                for a in range(start[c], start[c + 1]):
                    j = order[a]
                    dx = tx - x[j, 0]
                    dy = ty - x[j, 1]
                    # minimum image by one shift: equal to d - L rint(d/L) wherever
                    # |d| < 3L/2 and the result is below H (the only pairs kept)
                    if period[0] > 0.0:
                        if dx > hx:
                            dx -= period[0]
                        elif dx < -hx:
                            dx += period[0]
                    if period[1] > 0.0:
                        if dy > hy:
                            dy -= period[1]
                        elif dy < -hy:
                            dy += period[1]
                    r2 = dx * dx + dy * dy
                    if r2 > skip2:
                        continue
                    q = np.sqrt(r2) / H
                    if q < 1.0:
                        wv = V[j] * w(q)
                        s += wv
                        out[t, 0] += wv * p[j]
                        out[t, 1] += wv * u[j, 0]
                        out[t, 2] += wv * u[j, 1]
                        out[t, 3 + fluid[j]] += wv
        wsum[t] = s
        for k in range(nc):
            out[t, k] = out[t, k] / s if s > 0.0 else np.nan


def shepard_grid(box: tuple, H: float, period: tuple[float, float] = (0.0, 0.0)) -> tuple:
    """The binning of :func:`shepard_particles` for a fixed ``box``, ``H`` and
    ``period``: ``(lo, hi, tol, ncell, h_cell, per)``, computed once by a caller that
    interpolates every step (the coupled stepper)."""
    per = np.asarray(period, dtype=float)
    lo, hi = np.asarray(box[0], float), np.asarray(box[1], float)
    ncell, h_cell = _grid(lo, hi, H, per)
    return lo, hi, 1e-12 * (hi - lo), ncell, h_cell, per


def shepard_particles(targets: np.ndarray, rows: np.ndarray, x: np.ndarray, u: np.ndarray,
                      p: np.ndarray, V: np.ndarray, fluid: np.ndarray, n_fluids: int,
                      H: float, box: tuple, period: tuple[float, float] = (0.0, 0.0),
                      grid: tuple | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Shepard ``[p, u_x, u_y, alpha_0..alpha_{F-1}]`` at ``targets`` straight from
    particle arrays: the particles ``rows`` (ascending indices), with their pressure
    ``p`` and volume ``V`` and a one-hot ``alpha`` in their fluid; the quintic shape
    (:func:`shepard` takes any).

    The same sums in the same order as :func:`shepard` on those particles' values
    (tested against gathering them first), without gathering them. ``rows`` may
    leave out particles farther than ``H`` from every target (minimum image): they
    add nothing to any sum, so the result does not change
    (:meth:`hybrid.coupling.cells.PointGrid.rows` finds the others).

    ``grid``: :func:`shepard_grid` of ``box, H, period``, if already computed.

    Returns
    -------
    values : (T, 3 + F); NaN where a target has no neighbour.
    weight : (T,) ``sum_j V_j w(q_ij)``.
    """
    targets = np.ascontiguousarray(targets, dtype=float)
    if grid is None:
        grid = shepard_grid(box, H, period)
    lo, hi, tol, ncell, h_cell, per = grid
    rows = np.asarray(rows, dtype=np.int64)
    if _count_outside(x, rows, lo, hi, tol):
        raise ValueError("shepard: particles outside box")
    at, start = bin_points(x, rows, lo, h_cell, ncell)
    order = rows[at]
    out = np.empty((len(targets), 3 + int(n_fluids)))
    wsum = np.empty(len(targets))
    _shepard_states(targets, x, u, p, V, fluid, float(H), lo, ncell, h_cell, per, order,
                    start, out, wsum)
    return out, wsum

r"""Least-squares cell gradients on a few cells (the VoF cells that hold ghosts).

The VoF's operator (:func:`hybrid.vof_fem.momentum.ls_gradient`) gives every owned cell

.. math:: \nabla q_c = M_c^{-1} \sum_{f \ni c} (\vec x_{n(f)} - \vec x_{o(f)})
          (q_{n(f)} - q_{o(f)}),

a loop over all faces. The ghosts' linear reconstruction needs it only in the cells
holding ghosts (one row of cells along each coupled boundary): :class:`CellSubset` keeps
those cells and the faces touching them, and :func:`ls_gradient_cells` sums over those
faces only, in the same (ascending) face order, so its result equals the full operator's
on those cells bit for bit (tested against it).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def ls_gradient_cells(q, fo, fn, cx, cy, minv, cells, faces, slot, out):
    """``out[j, k, :]``: least-squares gradient of column ``k`` of ``q`` in ``cells[j]``.

    ``faces`` are the faces with an owner or neighbour in ``cells`` (ascending), and
    ``slot[c]`` is ``j`` for ``c = cells[j]`` and ``-1`` for every other cell.
    """
    K = q.shape[1]
    for j in range(cells.shape[0]):
        for k in range(K):
            out[j, k, 0] = 0.0
            out[j, k, 1] = 0.0
    for a in range(faces.shape[0]):
        f = faces[a]
        o = fo[f]
        s = fn[f]
        dx = cx[s] - cx[o]
        dy = cy[s] - cy[o]
        jo = slot[o]
        js = slot[s]
        for k in range(K):
            dq = q[s, k] - q[o, k]
            if jo >= 0:
                out[jo, k, 0] += dx * dq
                out[jo, k, 1] += dy * dq
            if js >= 0:
                out[js, k, 0] += dx * dq
                out[js, k, 1] += dy * dq
    for j in range(cells.shape[0]):
        c = cells[j]
        for k in range(K):
            bx = out[j, k, 0]
            by = out[j, k, 1]
            out[j, k, 0] = minv[c, 0, 0] * bx + minv[c, 0, 1] * by
            out[j, k, 1] = minv[c, 1, 0] * bx + minv[c, 1, 1] * by


class CellSubset:
    """Owned cells ``cells`` of a face-based mesh and the faces touching them.

    Parameters
    ----------
    cells : local indices of owned cells (< ``n_own``); duplicates are dropped.
    fo, fn : (nf,) owner and neighbour cell of every face.
    n_ext : number of local cells (owned and ghost), the length of ``slot``.
    """

    def __init__(self, cells: np.ndarray, fo: np.ndarray, fn: np.ndarray, n_ext: int) -> None:
        self.cells = np.unique(np.asarray(cells, dtype=np.int64))
        self.slot = np.full(n_ext, -1, dtype=np.int64)
        self.slot[self.cells] = np.arange(len(self.cells))
        touch = (self.slot[fo] >= 0) | (self.slot[fn] >= 0)
        self.faces = np.flatnonzero(touch).astype(np.int64)

    def where(self, cells: np.ndarray) -> np.ndarray:
        """Row of each of ``cells`` (all in the subset) in the gradient array."""
        return self.slot[np.asarray(cells, dtype=np.int64)]


@njit(cache=True)
def linear_states(u, p, alpha, fo, fn, cx, cy, minv, subset, c, row, r, work, out):
    r"""Linear reconstruction of ``u, p, alpha`` at points ``g`` in cells ``c[g]``:

    .. math:: q_g = q_{c_g} + \nabla q_{c_g} \cdot \vec r_g ,

    into ``out = (out_p, out_u, out_a)``, ``alpha`` clipped to ``[0, 1]``, with the
    least-squares gradients of :func:`ls_gradient_cells` over the subset
    (``subset = (cells, faces, slot)`` of a :class:`CellSubset`; ``row[g]`` the subset row
    of ``c[g]``, ``work`` a (cells, 4, 2) buffer): one gradient pass over
    ``(u, p, alpha)`` side by side instead of two calls and three ``einsum``, the same
    arithmetic per column (tested against the NumPy formula, bit for bit).
    """
    # the four columns side by side, so that one gradient pass serves them all
    q = np.empty((p.shape[0], 4))
    for i in range(p.shape[0]):
        q[i, 0] = u[i, 0]
        q[i, 1] = u[i, 1]
        q[i, 2] = p[i]
        q[i, 3] = alpha[i]
    cells, faces, slot = subset
    out_p, out_u, out_a = out
    ls_gradient_cells(q, fo, fn, cx, cy, minv, cells, faces, slot, work)
    for g in range(c.shape[0]):
        cg = c[g]
        j = row[g]
        r0 = r[g, 0]
        r1 = r[g, 1]
        for k in range(2):
            out_u[g, k] = u[cg, k] + (work[j, k, 0] * r0 + work[j, k, 1] * r1)
        out_p[g] = p[cg] + (work[j, 2, 0] * r0 + work[j, 2, 1] * r1)
        a0 = alpha[cg] + (work[j, 3, 0] * r0 + work[j, 3, 1] * r1)
        out_a[g] = a0 if a0 != a0 else min(max(a0, 0.0), 1.0)  # NaN kept, as np.clip


@njit(cache=True)
def phase_pressures(p, alpha, kappa, sigma, c, row, r, work, lin_p, out):
    r"""The ghosts' pressure of their own phase across a capillary jump.

    The VoF's balanced force makes ``p = p_0 + sigma kappa alpha`` a discrete
    equilibrium (:func:`hybrid.vof_fem.curvature.capillary_acceleration`): a mixed cell's
    pressure lies between the phases' and the least-squares gradients of its
    neighbourhood carry the jump, so the linear reconstruction ``lin_p`` smears the jump
    over a cell on either side. A ghost is one phase (fluid 0 where ``alpha_g >= 1/2``,
    as the stepper picks it, colour ``C_g = 1``, else ``0``), so it takes that phase's
    pressure:

    - in a mixed cell (``kappa_c != 0``): the cell's own phase pressure
      ``p_g = p_c + sigma kappa_c (C_g - alpha_c)``, ``p_0 + sigma kappa C_g`` in the
      equilibrium, with ``C_g`` from the unclipped linear ``alpha_lin = alpha_c +
      grad alpha_c . r_g``. Not ``p_lin + sigma kappa_c (C_g - alpha_lin)``: a mixed
      cell's least-squares gradient carries its neighbours' departures from the
      equilibrium, largest where the interface meets the coupled boundary, and a gas
      ghost's error pushes the gas beside it at ``1 / rho_g`` (measured in
      docs/method/coupling.md). A hydrostatic gradient within the mixed cell is not
      kept;
    - in a pure cell whose fraction gradient is not zero (a mixed neighbour's jump in
      its gradient): the cell's own ``p_c``;
    - elsewhere ``lin_p``.

    ``c, row, r, work`` as in :func:`linear_states` (``work`` holding its gradients);
    ``alpha`` is fluid 0's fraction per cell, ``kappa`` the VoF's cell curvature (0 in
    pure cells). Written into ``out``.
    """
    for g in range(c.shape[0]):
        cg = c[g]
        j = row[g]
        ga0 = work[j, 3, 0]
        ga1 = work[j, 3, 1]
        a_lin = alpha[cg] + (ga0 * r[g, 0] + ga1 * r[g, 1])
        k = kappa[cg]
        if k != 0.0:
            colour = 1.0 if min(max(a_lin, 0.0), 1.0) >= 0.5 else 0.0
            out[g] = p[cg] + sigma * k * (colour - alpha[cg])
        elif ga0 != 0.0 or ga1 != 0.0:
            out[g] = p[cg]
        else:
            out[g] = lin_p[g]

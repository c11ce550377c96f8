r"""Shifting next to the coupled interface where two fluids meet it: tangential only.

The SPH's particle shifting (seed eq. (3)) moves particles with ``u + du``. Within ``H``
of a segment that is within ``2 H`` of one holding both fluids (Shepard ``alpha`` not 0
or 1) its normal part
``(du . n) n`` is removed:

.. math:: \vec{\delta u}_i \leftarrow \vec{\delta u}_i
          - (\vec{\delta u}_i \cdot \vec n_s)\,\vec n_s ,

``n_s`` the normal of the segment nearest to particle ``i``.

Why: the mass exchange (eq. (8)) carries mass with the *transport* velocity. Next to the
interface the kernel support holds ghosts, whose fluid follows the outer domain's
``alpha``; where the two fluids' interface meets the coupled boundary, the repulsive
interface term of the shifting pushes SPH particles away from ghosts of the other fluid,
that is across the boundary or away from it, with no physical flow. The exchange then
drains and re-creates boundary particles every step, and each re-created particle takes
its fluid from the III.B rule: the interface smears along the boundary. Measured on the
two-fluid interface advected along a straight coupled boundary (`tests/coupling/
test_stepper.py`, 300 steps at ``dx = 1/40``): without the constraint 394 particles
created and 360 removed with zero normal flow, interface offset 1.49 dx in the boundary
row; with it none created or removed and offsets within 0.4 dx. Tangential shifting is
kept, so the particle distribution along the boundary stays regular. Next to segments
of one fluid the shifting is left whole: there its normal part is what keeps the rows
created by an inflow evenly spaced (removing it everywhere made the particle count of the
uniform channel flow oscillate by 10 %).
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

from hybrid.coupling.proximity import PointGrid, periodic_images
from hybrid.sph.particles import FLUID

#: a segment whose largest volume fraction is below ``1 - MIXED_TOL`` holds two fluids
MIXED_TOL = 1e-9


@njit(cache=True)
def remove_normal(rows, normals, ds):
    """``ds[i] -= (ds[i] . n) n`` for ``i = rows[k]``, ``n = normals[k]`` (unit)."""
    for k in range(rows.shape[0]):
        i = rows[k]
        dn = ds[i, 0] * normals[k, 0] + ds[i, 1] * normals[k, 1]
        ds[i, 0] -= dn * normals[k, 0]
        ds[i, 1] -= dn * normals[k, 1]


def remove_normal_reference(rows: np.ndarray, normals: np.ndarray, ds: np.ndarray) -> None:
    """NumPy version of :func:`remove_normal`."""
    dn = np.einsum("ij,ij->i", ds[rows], normals)
    ds[rows] -= dn[:, None] * normals


class ShiftConstraint:
    """Tangential-only shifting within ``reach`` of the segments.

    Parameters
    ----------
    seg_x, seg_n : (S, 2) segment midpoints and unit normals.
    reach : distance from a segment within which the normal part is removed (``H``).
    period : periods of the domain (0 where not periodic).
    """

    def __init__(self, seg_x: np.ndarray, seg_n: np.ndarray, reach: float,
                 period: tuple[float, float]) -> None:
        images = periodic_images(seg_x, period)
        self.S = len(seg_x)
        self.seg_n = np.ascontiguousarray(seg_n, dtype=float)
        self.reach = float(reach)
        self._grid = PointGrid(images, self.reach)
        self._tree = cKDTree(images)
        self._kinds = np.array([FLUID])
        # segments within 2 reach of each other (a particle near segment s may see fluid
        # that only a segment up to 2 H away holds): CSR lists, built once
        near = cKDTree(images).query_ball_point(np.asarray(seg_x, float), 2.0 * self.reach)
        self._nptr = np.cumsum([0] + [len(v) for v in near]).astype(np.int64)
        self._nidx = (np.concatenate([np.asarray(v, dtype=np.int64) for v in near])
                      % self.S) if len(near) else np.zeros(0, dtype=np.int64)
        self.rows = np.zeros(0, dtype=np.int64)
        self.normals = np.zeros((0, 2))

    def update(self, P: Any, alpha_s: np.ndarray) -> None:
        """The fluid particles within ``reach`` of a segment that has, within
        ``2 reach``, a segment holding both fluids (``alpha_s`` (S, F), the last segment
        states), and their nearest segment's normal, for the coming step (positions at
        its start)."""
        holds_two = alpha_s.max(axis=1) < 1.0 - MIXED_TOL
        if not holds_two.any():
            self.rows = np.zeros(0, dtype=np.int64)
            self.normals = np.zeros((0, 2))
            return
        mixed = np.add.reduceat(holds_two[self._nidx].astype(np.int64), self._nptr[:-1]) > 0
        cand = self._grid.rows(P.x, P.n, P.kind, self._kinds)
        d, j = self._tree.query(P.x[cand], distance_upper_bound=self.reach)
        ok = np.isfinite(d)
        ok[ok] = mixed[j[ok] % self.S]
        self.rows = np.ascontiguousarray(cand[ok], dtype=np.int64)
        self.normals = self.seg_n[j[ok] % self.S]

    def wrap(self, evaluate: Callable) -> Callable:
        """``evaluate(dt, drho, du, ds, moved2)`` of the SPH integrator, followed by the
        removal of the normal shift of :attr:`rows`."""

        def constrained(dt, drho, du, ds, moved2):
            evaluate(dt, drho, du, ds, moved2)
            remove_normal(self.rows, self.normals, ds)

        return constrained

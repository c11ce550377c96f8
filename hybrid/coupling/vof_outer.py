"""The VoF solver as the outer domain of the coupled stepping.

- Ghost states: ``p, u, alpha`` at a ghost from the VoF cell that holds it, with a
  linear reconstruction ``f_c + grad f_c . (x - x_c)`` (least-squares cell gradients of
  the VoF's own operator), not the bare cell value (``docs/method/coupling.md``, "Ghosts").
- Interface data: each coupled facet gets the mean of its segments' Shepard states as
  Dirichlet ``p, u, alpha`` (``VoFSolver.set_dirichlet``).

Mass bookkeeping: the VoF's phase masses are its conserved state
(:mod:`hybrid.vof_fem.phase_mass`), and each coupled facet gives up exactly the
``sum_s Delta m_s`` of its segments that the SPH gains (``set_boundary_mass``), so SPH +
VoF mass per fluid is conserved to round-off. The Dirichlet ``p, u, alpha`` still drive
the VoF's momentum and pressure; the difference between the mass its own face flux would
carry and the exchange's enters its next pressure through the equilibrium of the masses.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from hybrid.coupling.cell_gradient import (CellSubset, linear_states, ls_gradient_cells,
                                           phase_pressures)
from hybrid.solver import Sample


class VoFOuter:
    """Adapter of a :class:`~hybrid.vof_fem.solver.VoFSolver` to the coupled stepping.

    Parameters
    ----------
    vof : the VoF solver (pressure-coupled).
    group : the coupled boundary's name.
    facet_midpoints : (F, 2) midpoints of the coupled facets in the coupling's facet
        order; matched to the VoF's boundary faces by position.
    """

    def __init__(self, vof: Any, group: str, facet_midpoints: np.ndarray) -> None:
        from mpi4py import MPI

        self.vof = vof
        self.group = group
        fv = vof.fv
        n = fv.n_own
        self.comm = comm = fv.comm
        self.n_fluids = len(vof.fluid_names)
        self.n_facets = len(facet_midpoints)
        faces = vof.boundary_facets(group)  # this rank's faces of the group
        total = comm.allreduce(len(faces))
        if total != self.n_facets:
            raise ValueError(f"coupled boundary {group!r}: {total} VoF faces but "
                             f"{self.n_facets} facets of segments")
        scale = max(1.0, float(np.abs(facet_midpoints).max())) if self.n_facets else 1.0
        if len(faces):
            d, local = cKDTree(facet_midpoints).query(faces)
            if d.max() > 1e-9 * scale:
                j = int(np.argmax(d))
                raise ValueError(f"VoF face of {group!r} at {tuple(faces[j])} matches no "
                                 "coupled facet")
        else:
            local = np.zeros(0, dtype=np.int64)
        #: coupling facet of each of this rank's faces (in its face order)
        self.local_facets = np.asarray(local, dtype=np.int64)
        hits = np.zeros(self.n_facets, dtype=np.int64)
        np.add.at(hits, self.local_facets, 1)
        comm.Allreduce(MPI.IN_PLACE, hits, op=MPI.SUM)
        if np.any(hits != 1):
            j = int(np.flatnonzero(hits != 1)[0])
            raise ValueError(f"coupled facet at {tuple(facet_midpoints[j])} matches "
                             f"{int(hits[j])} VoF faces of {group!r}, not one")
        self.centroids = np.column_stack([fv.cx[:n], fv.cy[:n]])
        self._tree = cKDTree(self.centroids)
        self._pa = np.zeros((fv.n_ext, 2))
        self._minv = vof.flow.ls_minv
        self._ghost_cache: tuple | None = None

    # ------------------------------------------------------------------ states
    def _ghost_cells(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, CellSubset,
                                                   np.ndarray]:
        """Rows of ``x`` whose nearest cell this rank owns, that cell, the subset of those
        cells and each point's row in it. On several ranks the nearest cell is found
        among all ranks' cells (gathered once); every point belongs to exactly one rank.
        Ghosts are static, so this is computed once and reused while ``x`` is the same."""
        cache = self._ghost_cache
        if cache is None or cache[0].shape != x.shape or not np.array_equal(cache[0], x):
            fv = self.vof.fv
            if self.comm.size == 1:
                _, c = self._tree.query(x)
                mine = np.arange(len(x))
            else:
                parts = self.comm.allgather(self.centroids)
                owner = np.concatenate([np.full(len(q), r) for r, q in enumerate(parts)])
                index = np.concatenate([np.arange(len(q)) for q in parts])
                _, g = cKDTree(np.concatenate(parts)).query(x)
                mine = np.flatnonzero(owner[g] == self.comm.rank)
                c = index[g[mine]]
            sub = CellSubset(c, fv.fo, fv.fn, fv.n_ext)
            xc = np.array(x, dtype=float)
            cache = self._ghost_cache = (xc, mine, c, sub, sub.where(c),
                                         np.zeros((len(sub.cells), 2, 2)),
                                         np.ascontiguousarray(xc[mine] - self.centroids[c]),
                                         np.zeros((len(sub.cells), 4, 2)))
        return cache[1], cache[2], cache[3], cache[4]

    def _gradients(self, field: np.ndarray, sub: CellSubset) -> np.ndarray:
        """Least-squares gradients of the columns of ``field`` in the cells of ``sub``."""
        fv = self.vof.fv
        out = self._ghost_cache[5]
        ls_gradient_cells(field, fv.fo, fv.fn, fv.cx, fv.cy, self._minv, sub.cells,
                          sub.faces, sub.slot, out)
        return out.copy()

    def ghost_states(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Linear reconstruction of ``p, u, alpha`` at ``x`` from the nearest cell
        (gradients only in the cells that hold points of ``x``,
        :func:`~hybrid.coupling.cell_gradient.linear_states`); with surface tension each
        point's pressure is that of its own phase across the capillary jump
        (:func:`~hybrid.coupling.cell_gradient.phase_pressures`); on several ranks each
        point is reconstructed by the rank owning its cell and the results are summed
        over ranks (the others contribute zeros), so every rank gets them all."""
        vof = self.vof
        fv = vof.fv
        mine, c, sub, row = self._ghost_cells(x)
        r, work = self._ghost_cache[6], self._ghost_cache[7]
        G = len(mine)
        p, u, a0 = np.empty(G), np.empty((G, 2)), np.empty(G)
        linear_states(np.ascontiguousarray(vof.u), vof.p, vof.alpha, fv.fo, fv.fn, fv.cx, fv.cy,
                      self._minv, (sub.cells, sub.faces, sub.slot), c, row, r, work, (p, u, a0))
        flow = vof.flow
        if flow is not None and flow.capillary:
            p_lin, p = p, np.empty(G)
            phase_pressures(vof.p, vof.alpha, flow.curvature(), flow.sigma, c, row, r, work,
                            p_lin, p)
        if self.comm.size > 1:
            p, u, a0 = self._gather_rows(len(x), mine, (p, u, a0))
        if self.n_fluids == 2:
            alpha = np.empty((len(x), 2))
            alpha[:, 0] = a0
            np.subtract(1.0, a0, out=alpha[:, 1])
        else:
            alpha = np.ones((len(x), 1))
        return p, u, alpha

    def _gather_rows(self, n: int, mine: np.ndarray, parts: tuple) -> list[np.ndarray]:
        """Each of ``parts`` (rows ``mine`` of an ``n``-row array) completed from the
        other ranks: one summed buffer, exact since each row has one contributor."""
        from mpi4py import MPI

        cols = [1 if q.ndim == 1 else q.shape[1] for q in parts]
        buf = np.zeros((n, sum(cols)))
        k = 0
        for q, w in zip(parts, cols):
            buf[mine, k:k + w] = q.reshape(len(mine), w)
            k += w
        self.comm.Allreduce(MPI.IN_PLACE, buf, op=MPI.SUM)
        out, k = [], 0
        for q, w in zip(parts, cols):
            out.append(buf[:, k] if q.ndim == 1 else buf[:, k:k + w].copy())
            k += w
        return out

    def set_interface(self, p: np.ndarray, u: np.ndarray, alpha: np.ndarray,
                      mass_out: np.ndarray) -> None:
        """Facet data (all coupling facets, every rank) to this rank's faces."""
        f = self.local_facets
        self.vof.set_dirichlet(self.group, p=p[f], u=u[f],
                               alpha=alpha[f, 0] if self.n_fluids == 2 else None)
        self.vof.set_boundary_mass(self.group, mass_out[f])

    # ------------------------------------------------------------------ protocol
    def facet_width(self) -> np.ndarray:
        """(facets,) ``2 d_f``: twice the distance of each coupled facet's cell centroid
        from the facet, on every rank (a rectangle's is its side across the facet)."""
        from mpi4py import MPI

        fv = self.vof.fv
        idx = self.vof.flow.bd.faces(self.group)
        width = np.zeros(self.n_facets)
        width[self.local_facets] = 2.0 * fv.bdelta[idx]
        self.comm.Allreduce(MPI.IN_PLACE, width, op=MPI.SUM)
        return width

    def stable_dt(self) -> float:
        return self.vof.stable_dt()

    def advance(self, dt: float) -> None:
        self.vof.advance(dt)

    def mass(self) -> np.ndarray:
        m = self.vof.mass()
        return np.array([m[k] for k in self.vof.fluid_names])

    def facet_alpha(self) -> np.ndarray:
        """(F, fluids) volume fractions of the VoF cell on each coupled facet (coupling
        facet order, all facets on every rank)."""
        vof = self.vof
        a = np.zeros(self.n_facets)
        a[self.local_facets] = vof.alpha[vof.fv.bc[vof.flow.bd.faces(self.group)]]
        if self.comm.size > 1:
            from mpi4py import MPI

            self.comm.Allreduce(MPI.IN_PLACE, a, op=MPI.SUM)
        return np.column_stack([a, 1.0 - a]) if self.n_fluids == 2 else np.ones((len(a), 1))

    def net_inflow(self) -> np.ndarray:
        """Mass per fluid that entered the VoF through its open boundaries (the coupled
        faces are inside the coupled domain and not counted)."""
        m = self.vof.net_inflow(given=False)
        return np.array([m[k] for k in self.vof.fluid_names])

    def sample(self) -> Sample:
        return self.vof.sample()

    def counts(self) -> dict[str, int]:
        return self.vof.counts()

    def write_fields(self, directory: Path, index: int) -> None:
        self.vof.write_fields(directory, index)

    def on_checkpoint(self) -> None:
        self.vof.on_checkpoint()

    def restore_last_good(self) -> None:
        self.vof.restore_last_good()

"""The VoF solver as the outer domain of the coupled stepping.

- Ghost states: ``p, u, alpha`` at a ghost from the VoF cell that holds it, with a
  linear reconstruction ``f_c + grad f_c . (x - x_c)`` (least-squares cell gradients of
  the VoF's own operator), not the bare cell value (DESIGN.md, "Coupling").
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

from hybrid.coupling.cell_gradient import CellSubset, ls_gradient_cells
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
        self.vof = vof
        self.group = group
        fv = vof.fv
        n = fv.n_own
        self.n_fluids = len(vof.fluid_names)
        faces = vof.boundary_facets(group)
        if len(faces) != len(facet_midpoints):
            raise ValueError(f"coupled boundary {group!r}: {len(faces)} VoF faces but "
                             f"{len(facet_midpoints)} facets of segments")
        d, order = cKDTree(faces).query(facet_midpoints)
        if len(d) and d.max() > 1e-9 * max(1.0, np.abs(faces).max()):
            j = int(np.argmax(d))
            raise ValueError(f"coupled facet at {tuple(facet_midpoints[j])} matches no VoF "
                             f"face of {group!r}")
        self.order = order  # coupling facet f -> VoF face order[f]
        self.centroids = np.column_stack([fv.cx[:n], fv.cy[:n]])
        self._tree = cKDTree(self.centroids)
        self._pa = np.zeros((fv.n_ext, 2))
        self._minv = vof.flow.ls_minv
        self._ghost_cache: tuple | None = None

    # ------------------------------------------------------------------ states
    def _ghost_cells(self, x: np.ndarray) -> tuple[np.ndarray, CellSubset, np.ndarray]:
        """Nearest cell of each of ``x``, the subset of those cells and each point's row
        in it. Ghosts are static, so this is computed once and reused while ``x`` is
        the same."""
        cache = self._ghost_cache
        if cache is None or cache[0].shape != x.shape or not np.array_equal(cache[0], x):
            fv = self.vof.fv
            _, c = self._tree.query(x)
            sub = CellSubset(c, fv.fo, fv.fn, fv.n_ext)
            cache = self._ghost_cache = (np.array(x, dtype=float), c, sub, sub.where(c),
                                         np.zeros((len(sub.cells), 2, 2)))
        return cache[1], cache[2], cache[3]

    def _gradients(self, field: np.ndarray, sub: CellSubset) -> np.ndarray:
        """Least-squares gradients of the columns of ``field`` in the cells of ``sub``."""
        fv = self.vof.fv
        out = self._ghost_cache[4]
        ls_gradient_cells(field, fv.fo, fv.fn, fv.cx, fv.cy, self._minv, sub.cells,
                          sub.faces, sub.slot, out)
        return out.copy()

    def ghost_states(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Linear reconstruction of ``p, u, alpha`` at ``x`` from the nearest cell
        (gradients only in the cells that hold points of ``x``)."""
        vof = self.vof
        c, sub, row = self._ghost_cells(x)
        r = x - self.centroids[c]
        gu = self._gradients(np.ascontiguousarray(vof.u), sub)
        self._pa[:, 0] = vof.p
        self._pa[:, 1] = vof.alpha
        gpa = self._gradients(self._pa, sub)
        u = vof.u[c] + np.einsum("gij,gj->gi", gu[row], r)
        p = vof.p[c] + np.einsum("gj,gj->g", gpa[row, 0], r)
        a0 = np.clip(vof.alpha[c] + np.einsum("gj,gj->g", gpa[row, 1], r), 0.0, 1.0)
        alpha = np.column_stack([a0, 1.0 - a0]) if self.n_fluids == 2 else np.ones((len(x), 1))
        return p, u, alpha

    def set_interface(self, p: np.ndarray, u: np.ndarray, alpha: np.ndarray,
                      mass_out: np.ndarray) -> None:
        nf = len(self.order)
        pp, uu, aa = np.empty(nf), np.empty((nf, 2)), np.empty(nf)
        pp[self.order], uu[self.order], aa[self.order] = p, u, alpha[:, 0]
        self.vof.set_dirichlet(self.group, p=pp, u=uu,
                               alpha=aa if self.n_fluids == 2 else None)
        dm = np.empty((nf, self.n_fluids))
        dm[self.order] = mass_out
        self.vof.set_boundary_mass(self.group, dm)

    # ------------------------------------------------------------------ protocol
    def stable_dt(self) -> float:
        return self.vof.stable_dt()

    def advance(self, dt: float) -> None:
        self.vof.advance(dt)

    def mass(self) -> np.ndarray:
        m = self.vof.mass()
        return np.array([m[k] for k in self.vof.fluid_names])

    def facet_alpha(self) -> np.ndarray:
        """(F, fluids) volume fractions of the VoF cell on each coupled facet (coupling
        facet order)."""
        vof = self.vof
        cells = vof.fv.bc[vof.flow.bd.faces(self.group)][self.order]
        a = vof.alpha[cells]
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

r"""One step of mass exchange across the coupled interface (seed III.A–B).

:class:`InterfaceExchange` holds the segments and the per-segment pending masses and
turns, each step, the segment states (``alpha, rho_k, u`` at the segments) and the
SPH particles' motion into mass changes, removals and creations such that

.. math:: M_{\text{SPH}}^{n+1} + P^{n+1} = M_{\text{SPH}}^n + P^n + \sum_s \Delta m_s ,

per fluid, to round-off (``P`` the pending mass of :mod:`hybrid.coupling.correction`).
The VoF gives up the same ``sum_s Delta m_s`` through its Dirichlet faces.

Order within a step: prescribed mass (5)–(7); predicted exchange of the first particle
row (8), applied; particles whose new position left the SPH region, or whose mass fell
below ``m_min``, removed (their mass enters the imbalance); the imbalance moved off
segments of the wrong fluid (III.B) and placed as ``delta m**`` (columns, then around
the segments, then births that crowd nobody); close pairs of one fluid merged; particles
grown past ``m_max`` handing their excess over (:mod:`hybrid.coupling.correction`,
:mod:`hybrid.coupling.particle_count`; ``docs/method/coupling.md``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from hybrid.coupling.candidates import Candidates, Rules, births_buffer
from hybrid.coupling.cells import PointGrid, all_lists, candidate_grid
from hybrid.coupling.columns import columns
from hybrid.coupling.correction import pending_mass, place_increments, redistribute
from hybrid.coupling.mass_flux import boundary_exchange, prescribed_mass
from hybrid.coupling.particle_count import (merge_close, new_particles, remove_leaving,
                                            split_excess)


@dataclass
class ExchangeResult:
    """What one exchange step asks of the particle storage.

    ``m`` is the updated mass of the existing particles, ``remove`` a boolean mask of
    particles to delete, and ``new_*`` the particles to append. ``moved`` are the
    particles that took in a close neighbour (:func:`~hybrid.coupling.particle_count.merge_close`)
    and ``moved_x``, ``moved_u`` their new positions and velocities.
    """

    m: np.ndarray
    remove: np.ndarray
    new_x: np.ndarray
    new_u: np.ndarray
    new_rho: np.ndarray
    new_m: np.ndarray
    new_fluid: np.ndarray
    prescribed: np.ndarray  # (F,) sum of Delta m per fluid this step
    n_removed: int = 0
    n_created: int = 0
    n_split: int = 0
    moved: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    moved_x: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    moved_u: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    n_merged: int = 0


@dataclass
class InterfaceExchange:
    """Mass exchange across segments with midpoints ``r``, normals ``n`` (out of the SPH),
    tangents ``t`` and areas ``area``.

    Parameters
    ----------
    rho0 : (F,) nominal densities; dx : particle spacing (nominal mass
        ``m0 = rho0 dx^d``).
    inside : ``f(x) -> bool array``, True inside the SPH region (particles outside it
        after a step are removed).
    m_min_frac, m_max_frac, m_create_frac : lightest particle kept, heaviest, and the
        smallest birth from inflow, as fractions of ``m0``.
    clearance_frac, gap_frac : a birth crowds a particle within ``clearance`` of the
        segment's midpoint or ``gap`` of its centre; pairs closer than ``gap`` merge
        (fractions of ``dx``; :mod:`hybrid.coupling.particle_count`).
    fill_radius_frac : rests fill (and unmet outflow drains) the particles within this
        radius of a segment's midpoint, excess those within it of the heavy particle.
    merge_close_pairs : merge two candidates of one fluid closer than ``gap``
        (:func:`~hybrid.coupling.particle_count.merge_close`); off, to see what the
        other rules give on their own.

    Attributes
    ----------
    pending : (S, F) mass waiting on the segments.
    dm : (S, F) the prescribed ``Delta m`` of the last step (eqs. (5)–(7)).
    seg_tree : KD-tree of the segment midpoints.
    """

    r: np.ndarray
    n: np.ndarray
    t: np.ndarray
    area: np.ndarray
    rho0: np.ndarray
    dx: float
    inside: object
    d: int = 2
    m_min_frac: float = 0.01
    m_max_frac: float = 1.0
    m_create_frac: float = 0.1
    clearance_frac: float = 0.6
    gap_frac: float = 0.5
    fill_radius_frac: float = 2.0
    merge_close_pairs: bool = True
    pending: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        S, F = len(self.r), len(self.rho0)
        self.pending = np.zeros((S, F))
        self.m0 = np.asarray(self.rho0, float) * self.dx**self.d
        self.m_min = self.m_min_frac * self.m0
        self.m_max = self.m_max_frac * self.m0
        self.m_create = self.m_create_frac * self.m0
        self.seg_tree = cKDTree(self.r)
        self.dm = np.zeros((S, F))
        #: reach of the first particle row (boundary particles are at most this deep)
        self.reach = 1.5 * self.dx
        self._grid = PointGrid(self.r, self.reach + float(np.max(self.area)))
        # the segment lists bound distances by depth and tangential offset, which needs
        # orthonormal (n, t); otherwise every candidate is tested against every segment
        nn = np.einsum("sd,sd->s", self.n, self.n)
        tt = np.einsum("sd,sd->s", self.t, self.t)
        nt = np.einsum("sd,sd->s", self.n, self.t)
        self._near = bool(np.all(np.abs(nn - 1) < 1e-9) and np.all(np.abs(tt - 1) < 1e-9)
                          and np.all(np.abs(nt) < 1e-9))

    def _segment_lists(self, xc: np.ndarray, half_width: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
        """Segments each of ``xc`` may reach: those within ``reach`` along the normal
        whose strip widened by ``half_width`` (per point) along the tangent holds it.

        A superset from the segment grid (ascending), or every segment for a point
        whose bound ``sqrt(reach^2 + (half_width + A_s/2)^2)`` exceeds the grid's radius.
        """
        if not self._near:
            return all_lists(len(xc), len(self.r))
        need2 = self.reach**2 + (half_width + 0.5 * float(np.max(self.area)))**2
        full = need2 * (1.0 + 1e-6) >= self._grid.radius**2
        return self._grid.lists(xc, full)

    def candidates(self, x_old: np.ndarray, active: np.ndarray) -> np.ndarray:
        """Indices (ascending) of the ``active`` points of ``x_old`` within
        ``reach + max A_s`` of a segment midpoint: the particles an exchange step may
        change (the grid's ``d2 < bound^2`` is the KD-tree query with
        ``distance_upper_bound = bound``)."""
        bound = self.reach + self.area.max()
        d2 = self._grid.d2(x_old)
        return np.flatnonzero((d2 < bound * bound) & active).astype(np.int64)

    def pending_mass(self) -> np.ndarray:
        return pending_mass(self.pending)

    def step(self, x_old: np.ndarray, x_new: np.ndarray, ut: np.ndarray, rho: np.ndarray,
             m: np.ndarray, fluid: np.ndarray, active: np.ndarray, alpha_s: np.ndarray,
             rho_s: np.ndarray, u_s: np.ndarray, dt: float,
             alpha_in: np.ndarray | None = None, u: np.ndarray | None = None
             ) -> ExchangeResult:
        """Exchange mass for one step ``dt``, in the order of the module docstring.

        ``alpha_in`` (S, F), if given, is the composition of the mass that *enters* the
        SPH (``u_s . n < 0``): the outer domain's, the donor's, so that the outer domain
        never gives up a fluid it does not hold (its mass is conserved, and a VoF cell
        without fluid ``k`` cannot lose any). Outflow keeps the SPH's ``alpha_s``.
        ``u`` are the particle velocities (merges average them; ``ut`` if not given).
        """
        m = m.copy()
        # eqs. (5)-(7): the prescribed mass per segment and fluid
        imbalance = self._prescribed(alpha_s, alpha_in, rho_s, u_s, dt).copy()
        prescribed = self.dm.sum(axis=0)
        # eq. (8): the first row's predicted mass, applied
        cand = self.candidates(x_old, active)
        dm_star, share = self._predicted(cand, x_old, ut, rho, m, fluid, dt)
        m[cand] += dm_star
        imbalance -= share
        # removals: shrunk below m_min, or more than dx outside the SPH region
        remove = np.zeros(len(m), dtype=bool)
        remove_leaving(cand, x_new, m, fluid, self.inside, self.seg_tree, self.dx, self.m_min,
                       imbalance, remove)
        # III.B: increments off segments of the wrong fluid; then delta m** placed
        if imbalance.shape[1] > 1:
            redistribute(imbalance, alpha_s, self.r, self.t, 3.0 * self.area.max())
        cand_k = cand[~remove[cand]]
        x_k = np.ascontiguousarray(x_new[cand_k])
        births, drained, layout = self._place(imbalance, cand_k, x_k, x_new, fluid, m)
        remove[cand_k[drained]] = True
        # close pairs merged, then the excess of heavy particles handed over
        merge = self._merge(cand_k, x_k, x_new, ut if u is None else u, fluid, m, drained,
                            remove)
        excess = self._split(cand_k, merge, layout, fluid, m, births)
        new_x, new_u, new_rho, new_m, new_fluid = new_particles(
            np.concatenate([births[0], excess[0]]), np.concatenate([births[1], excess[1]]),
            np.concatenate([births[2], excess[2]]), self.r, self.n, self.area, rho_s, u_s)
        moved, x_s, u_k, took, n_merged = merge[0], merge[1], merge[2], merge[3], merge[4]
        return ExchangeResult(m=m, remove=remove, new_x=new_x, new_u=new_u, new_rho=new_rho,
                              new_m=new_m, new_fluid=new_fluid, prescribed=prescribed,
                              n_removed=int(remove.sum()), n_created=len(new_m),
                              n_split=len(excess[0]), moved=moved, moved_x=x_s[moved],
                              moved_u=u_k[took] if n_merged else np.zeros((0, 2)),
                              n_merged=int(n_merged))

    # ----------------------------------------------------------------- phases
    def _prescribed(self, alpha_s: np.ndarray, alpha_in: np.ndarray | None,
                    rho_s: np.ndarray, u_s: np.ndarray, dt: float) -> np.ndarray:
        """Eqs. (5)-(7) into :attr:`dm`: inflowing segments carry ``alpha_in``."""
        alpha_m = alpha_s
        if alpha_in is not None:
            inflow = np.einsum("sa,sa->s", u_s, self.n) < 0.0
            alpha_m = np.where(inflow[:, None], alpha_in, alpha_s)
        return prescribed_mass(np.ascontiguousarray(alpha_m), rho_s, u_s, self.n, self.area,
                               dt, self.dm)

    def _predicted(self, cand: np.ndarray, x_old: np.ndarray, ut: np.ndarray,
                   rho: np.ndarray, m: np.ndarray, fluid: np.ndarray, dt: float
                   ) -> tuple[np.ndarray, np.ndarray]:
        """Eq. (8) for the candidates ``cand``: ``delta m*`` per candidate and its share
        per segment and fluid."""
        S, F = self.pending.shape
        vol = m / rho
        dm_star = np.zeros(len(cand))
        share = np.zeros((S, F))
        # a candidate's base is a_i = A_s (rho_i/rho0)^((1-d)/d) wide (eq. (8)), widest
        # for the smallest rho_i/rho0: one bound for all of them
        q_min = float(np.min(rho[cand] / self.rho0[fluid[cand]])) if len(cand) else 1.0
        a_max = self.area[0] * q_min ** ((1.0 - self.d) / self.d)
        seg_ptr, seg_idx = self._segment_lists(x_old[cand], np.full(len(cand), 0.5 * a_max))
        boundary_exchange(cand, x_old, ut, rho, vol, fluid, self.rho0,
                          (self.r, self.n, self.t, self.area), dt, float(self.d), self.reach,
                          seg_ptr, seg_idx, (dm_star, share))
        return dm_star, share

    def _radii(self) -> tuple[float, float, float, float]:
        """``clearance, gap, radius`` in lengths and the cell size ``h`` of the searches."""
        clearance = self.clearance_frac * self.dx
        gap = self.gap_frac * self.dx
        radius = self.fill_radius_frac * self.dx
        return clearance, gap, radius, max(radius, clearance, gap)

    def _columns(self, x_k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        seg_ptr, seg_idx = self._segment_lists(x_k, np.zeros(len(x_k)))
        return columns(x_k, self.r, self.n, self.t, self.area, self.reach, seg_ptr, seg_idx)

    def _rules(self) -> Rules:
        """The mass limits and lengths of the placement rules."""
        clearance, gap, radius, _ = self._radii()
        return Rules(self.m_min, self.m_max, self.m_create, self.dx, clearance, gap, radius)

    def _place(self, imbalance: np.ndarray, cand_k: np.ndarray, x_k: np.ndarray,
               x_new: np.ndarray, fluid: np.ndarray, m: np.ndarray
               ) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], np.ndarray, tuple]:
        """``delta m**`` on the kept candidates (:func:`place_increments`): the births
        ``(segment, fluid, mass)``, the candidates drained away, and the candidates'
        columns and cell grid ``(col, depth, grid)``."""
        S, F = self.pending.shape
        col, depth = self._columns(x_k)
        h = self._radii()[3]
        grid = (h, *candidate_grid(cand_k, x_new, h))
        drained = np.zeros(len(cand_k), dtype=np.bool_)
        C = Candidates(cand_k, x_new, fluid, m, col, depth, drained, grid)
        out = births_buffer(S * F)
        n_new = place_increments(imbalance, self.pending, C, self.r, self.n, self._rules(), out)
        return (out.seg[:n_new], out.fluid[:n_new], out.mass[:n_new]), drained, (col, depth, grid)

    def _merge(self, cand_k: np.ndarray, x_k: np.ndarray, x_new: np.ndarray, u: np.ndarray,
               fluid: np.ndarray, m: np.ndarray, drained: np.ndarray, remove: np.ndarray
               ) -> tuple:
        """Close pairs of one fluid merged (:func:`merge_close`, on copies of the kept
        candidates' rows; the caller applies the moves). Returns ``(moved, x_s, u_k,
        took, n_merged, gone)``: the particles that took in a neighbour, the positions
        after the merges, the candidates' velocities, the moved ones among them, the
        number of merges and the candidates gone (drained or merged away); ``m`` and
        ``remove`` in place."""
        _, gap, _, h = self._radii()
        local = np.arange(len(cand_k), dtype=np.int64)
        m_k = m[cand_k]
        u_k = np.array(u[cand_k], dtype=float)
        gone = drained.copy()
        n_merged = (merge_close(local, x_k, u_k, fluid[cand_k], m_k, gap, gone, h)
                    if self.merge_close_pairs else 0)
        moved = np.zeros(0, dtype=np.int64)
        took = np.zeros(0, dtype=np.int64)
        x_s = x_new
        if n_merged:
            remove[cand_k[gone & ~drained]] = True
            took = np.flatnonzero((m_k != m[cand_k]) & ~gone)
            moved = cand_k[took]
            m[cand_k] = m_k
            x_s = x_new.copy()
            x_s[cand_k] = x_k
        return moved, x_s, u_k, took, n_merged, gone

    def _split(self, cand_k: np.ndarray, merge: tuple, layout: tuple, fluid: np.ndarray,
               m: np.ndarray, births: tuple[np.ndarray, np.ndarray, np.ndarray]
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The excess of heavy candidates handed over (:func:`split_excess`, after the
        merges, at most one birth per segment and fluid): its births."""
        S, F = self.pending.shape
        x_s, n_merged, gone = merge[1], merge[4], merge[5]
        h = self._radii()[3]
        col, depth, grid = layout
        if n_merged:  # the columns and the grid at the positions after the merges
            col, depth = self._columns(np.ascontiguousarray(x_s[cand_k]))
            grid = (h, *candidate_grid(cand_k, x_s, h))
        born = np.zeros((S, F), dtype=np.bool_)
        born[births[0], births[1]] = True
        out = births_buffer(S * F)
        C = Candidates(cand_k, x_s, fluid, m, col, depth, gone, grid)
        n = split_excess(C, self.r, self.n, self._rules(), born, out)
        return out.seg[:n], out.fluid[:n], out.mass[:n]

r"""Open sides of an SPH-only scene: the seed's permeable boundary against a prescribed
outer state (Werdelmann et al., J. Comput. Phys. 444 (2021) 110562, the seed's [7]).

An SPH-only scene may set ``regions.boundaries[side] = Inlet(...)`` or ``Outlet(...)``
on a non-periodic side (``"left"``, ``"right"``, ``"bottom"``, ``"top"``) that its SPH
box touches. The side is then a coupled interface whose outside is not a VoF but the
boundary's state (:class:`SideOuter`), and the run is a
:class:`~hybrid.coupling.stepper.CoupledStepper` with every part of the coupling as it
is against a VoF: ghosts in a band of width ``H`` outside the side take the outer
state, the segments' Shepard states give the mass flux of eqs. (5)–(7), and the exchange
(eq. (8), III.B) creates and removes particles so that the SPH mass changes by exactly
the prescribed flux.

The outer state, per ghost (the segment of its row across the side):

* **inlet**: velocity and first-fluid fraction from the ``Inlet``'s callables of
  ``(x, t)``; pressure zero-gradient (the segment's Shepard pressure of the last step,
  the scene's initial pressure before the first);
* **outlet**: the ``Outlet``'s pressure; velocity and fraction zero-gradient (the
  segment's states); what flows back in has first-fluid fraction ``backflow``. A
  ``transmissive`` outlet holds the incoming acoustic characteristic instead of the
  pressure (Thompson 1987; Poinsot & Lele 1992), as the VoF's does:
  ``p = p_inf + rho c (u_n - ubar)``, ``u_n`` the segment's outward normal velocity,
  ``ubar`` its running mean over ``tau = 4 l / c`` (``l`` the domain's longer side),
  ``rho c`` the segment's mixture of the fluids' ``rho0 c``.

The mass that crosses is counted: ``net_inflow`` is the mass per fluid the SPH received
through its open sides (positive in), so that ``mass_drift`` in ``summary.json`` is the
balance ``storage - inflow + outflow`` per fluid, to round-off.

Internally the domain is extended by the ghost band (``ceil(H/dx)`` lattice rows) across
each open side, so that ghosts, neighbour search and walls (along the other axis, over
the band too) stay inside it; the SPH region is the scene's box. On several ranks the
band is cut into slabs (:mod:`hybrid.coupling.decomposition`), the outer state replicated.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np

from hybrid.errors import ConfigError
from hybrid.scene import SIDES, Box, Inlet, Outlet, open_value
from hybrid.solver import Sample


def open_sides(scene: Any) -> dict[str, Inlet | Outlet]:
    """The scene's open sides (``Inlet``/``Outlet`` values of ``regions.boundaries``)."""
    return {k: v for k, v in scene.regions.boundaries.items() if isinstance(v, (Inlet, Outlet))}


def side_geometry(box: Box, sides: list[str], dx: float, H: float
                  ) -> tuple[np.ndarray, ...]:
    """Segments along the open sides of ``box`` and the ghosts outside them.

    Returns ``(seg_x, seg_n_in, seg_t, seg_side, ghost_x, ghost_seg)``: one segment of
    length ``dx`` per lattice row (column) across each side, midpoints on the side,
    normals into the box, tangents ``(n_y, -n_x)``; ghosts on the lattice in the
    ``ceil(H/dx)`` rows outside, each with the segment of its row.
    """
    lo, hi = np.asarray(box.lo, float), np.asarray(box.hi, float)
    layers = int(math.ceil(H / dx - 1e-9))
    seg_x, seg_n, seg_side, gx, gseg = [], [], [], [], []
    for k, name in enumerate(sides):
        a, end = SIDES[name]
        b = 1 - a
        count = int(round((hi[b] - lo[b]) / dx))
        along = lo[b] + (np.arange(count) + 0.5) * dx
        at = hi[a] if end else lo[a]
        inward = -1.0 if end else 1.0
        first = sum(len(s) for s in seg_x)
        pts = np.empty((count, 2))
        pts[:, a], pts[:, b] = at, along
        n = np.zeros((count, 2))
        n[:, a] = inward
        seg_x.append(pts)
        seg_n.append(n)
        seg_side.append(np.full(count, k))
        for layer in range(layers):
            g = np.empty((count, 2))
            g[:, a] = at - inward * (layer + 0.5) * dx
            g[:, b] = along
            gx.append(g)
            gseg.append(first + np.arange(count))
    sx, sn = np.concatenate(seg_x), np.concatenate(seg_n)
    return (sx, sn, np.column_stack([sn[:, 1], -sn[:, 0]]), np.concatenate(seg_side),
            np.concatenate(gx), np.concatenate(gseg).astype(np.int64))


class SideState:
    """What a :class:`SideOuter` carries from step to step (a checkpoint's part
    ``outer.state``): the time, the mass per fluid received and pending, the segments'
    last states and the transmissive outlets' running means."""

    def __init__(self, S: int, F: int) -> None:
        self.t = 0.0
        self.given = np.zeros(F)
        self.pending = np.zeros(F)
        self.p_s = np.zeros(S)
        self.u_s = np.zeros((S, 2))
        self.a_s = np.zeros((S, F))
        self.u_bar = np.zeros(S)

    def copy(self) -> "SideState":
        out = SideState(len(self.p_s), len(self.given))
        for k, v in vars(self).items():
            setattr(out, k, v.copy() if isinstance(v, np.ndarray) else v)
        return out


class SideOuter:
    """The outside of an SPH-only scene's open sides, as the coupled stepping sees it
    (the :class:`~hybrid.coupling.outer.Outer` protocol); one facet per segment.

    Parameters
    ----------
    bounds : per side its ``Inlet`` or ``Outlet``, in the order of ``seg_side``.
    seg_x, seg_side : segment midpoints and sides (:func:`side_geometry`).
    ghost_x, ghost_seg : ghost positions and the segment of each.
    n_fluids : number of fluids (the fraction is the first fluid's; two at most).
    p0, u0, alpha0 : (G,), (G, 2), (G, F) the state before the first step at the ghosts
        (the scene's initial state there).
    seg_n_out : (S, 2) the segments' normals out of the SPH; rho_c : (F,) the fluids'
        ``rho0 c``; tau : the transmissive outlets' averaging time.
    """

    def __init__(self, bounds: list[Inlet | Outlet], seg_x: np.ndarray, seg_side: np.ndarray,
                 ghost_x: np.ndarray, ghost_seg: np.ndarray, n_fluids: int, p0: np.ndarray,
                 u0: np.ndarray, alpha0: np.ndarray, seg_n_out: np.ndarray,
                 rho_c: np.ndarray, tau: float) -> None:
        self.bounds = bounds
        self.seg_x = seg_x
        self.seg_side = seg_side
        self.seg_n_out = seg_n_out
        self.rho_c = np.asarray(rho_c, float)
        self.tau = float(tau)
        self.ghost_x = ghost_x
        self.ghost_seg = ghost_seg
        self.ghost_side = seg_side[ghost_seg]
        self.F = n_fluids
        st = self.state = SideState(len(seg_x), n_fluids)
        # the segments' states (zero-gradient data), first from the ghosts' initial state
        st.p_s[ghost_seg] = p0
        st.u_s[ghost_seg] = u0
        st.a_s[ghost_seg] = alpha0
        st.u_bar[:] = self._normal_velocity()
        self._good = st.copy()

    def _normal_velocity(self) -> np.ndarray:
        return np.einsum("ij,ij->i", self.state.u_s, self.seg_n_out)

    def _fractions(self, f: np.ndarray) -> np.ndarray:
        out = np.zeros((len(f), self.F))
        out[:, 0] = f
        if self.F > 1:
            out[:, 1] = 1.0 - f
        return out

    def ghost_states(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The outer state at the ghosts ``x`` (this outer's own ghosts, in order)."""
        if len(x) != len(self.ghost_x):
            raise ValueError("SideOuter.ghost_states: not the ghosts it was built with")
        st = self.state
        p = st.p_s[self.ghost_seg].copy()
        u = st.u_s[self.ghost_seg].copy()
        a = st.a_s[self.ghost_seg].copy()
        for k, b in enumerate(self.bounds):
            on = self.ghost_side == k
            if not on.any():
                continue
            if isinstance(b, Inlet):
                xs = self.ghost_x[on]
                u[on] = open_value(b.velocity, xs, st.t, (len(xs), 2))
                a[on] = self._fractions(open_value(b.fraction, xs, st.t, (len(xs),)))
            elif b.transmissive:
                s = self.ghost_seg[on]
                rc = st.a_s[s] @ self.rho_c
                p[on] = float(b.pressure) + rc * (self._normal_velocity()[s] - st.u_bar[s])
            else:
                p[on] = float(b.pressure)
        return p, u, a

    def facet_alpha(self) -> np.ndarray:
        """What flows into the SPH: the inlet's fraction, an outlet's ``backflow``."""
        out = np.empty((len(self.seg_x), self.F))
        for k, b in enumerate(self.bounds):
            on = self.seg_side == k
            if isinstance(b, Inlet):
                xs = self.seg_x[on]
                out[on] = self._fractions(open_value(b.fraction, xs, self.state.t, (len(xs),)))
            else:
                out[on] = self._fractions(np.full(int(on.sum()), float(b.backflow)))
        return out

    def set_interface(self, p: np.ndarray, u: np.ndarray, alpha: np.ndarray,
                      mass_out: np.ndarray) -> None:
        st = self.state
        st.p_s[:] = p
        st.u_s[:] = u
        st.a_s[:] = alpha
        st.pending[:] = mass_out.sum(axis=0)

    def facet_width(self) -> None:
        return None

    def stable_dt(self) -> float:
        return math.inf

    def advance(self, dt: float) -> None:
        st = self.state
        st.u_bar += (dt / self.tau) * (self._normal_velocity() - st.u_bar)
        st.given += st.pending
        st.pending[:] = 0.0
        st.t += dt

    def mass(self) -> np.ndarray:
        return np.zeros(self.F)

    def net_inflow(self) -> np.ndarray:
        return self.state.given.copy()

    def on_checkpoint(self) -> None:
        self._good = self.state.copy()

    def restore_last_good(self) -> None:
        for k, v in vars(self._good.copy()).items():
            setattr(self.state, k, v)

    def sample(self) -> Sample:
        return Sample.empty(self.F)

    def counts(self) -> dict[str, int]:
        return {"n_cells": 0}

    def write_fields(self, directory: Path, index: int) -> None:
        pass


def check_open_sides(scene: Any) -> None:
    """An SPH-only scene's open sides: named sides of a non-periodic axis that its SPH
    box touches, all on one axis; at most two fluids (the fraction is the first one's)."""
    d = scene.domain
    region = scene.regions.sph
    opened = open_sides(scene)
    for name, b in opened.items():
        field = f"regions.boundaries[{name!r}]"
        if name not in SIDES:
            raise ConfigError(f"{field} = {type(b).__name__}(...) is not allowed: an SPH-only "
                              f"scene's open boundaries are domain sides, one of "
                              f"{tuple(SIDES)}")
        a, end = SIDES[name]
        if d.periodic[a]:
            raise ConfigError(f"{field} = {type(b).__name__}(...) is not allowed: the "
                              f"{'xy'[a]} axis is periodic (an open side needs a "
                              f"non-periodic one)")
        if not isinstance(region, Box):
            raise ConfigError(f"{field} = {type(b).__name__}(...) is not allowed with "
                              f"regions.sph = {region!r}: open sides need a Box region")
        edge = (d.hi if end else d.lo)[a]
        if abs((region.hi if end else region.lo)[a] - edge) > 1e-9 * max(d.size):
            raise ConfigError(f"{field} = {type(b).__name__}(...) is not allowed: the SPH "
                              f"box {region.lo}..{region.hi} does not reach the {name} side "
                              f"of the domain ({'xy'[a]} = {edge:g})")
    axes = {SIDES[name][0] for name in opened}
    if len(axes) > 1:
        raise ConfigError(f"regions.boundaries: open sides {sorted(opened)} on both "
                          f"axes are not allowed (the ghosts of the corner between them are "
                          f"not built): open sides of one axis only")
    if len(scene.fluids) > 2:
        raise ConfigError(f"regions.boundaries: open sides with {len(scene.fluids)} fluids "
                          f"are not allowed (the inlet's fraction is the first of two)")


def build(scene: Any, comm: Any = None) -> Any:
    """The coupled stepper of an SPH-only scene with open sides (module docstring)."""
    from hybrid.coupling.stepper import CoupledStepper, Interface
    from hybrid.sph import build as build_sph

    check_open_sides(scene)
    opened = open_sides(scene)
    sides, bounds = list(opened), list(opened.values())
    res, d = scene.resolution, scene.domain
    dx, H = float(res.dx), float(res.H)
    band = math.ceil(H / dx - 1e-9) * dx
    lo, hi = list(d.lo), list(d.hi)
    for name in sides:
        a, end = SIDES[name]
        if end:
            hi[a] += band
        else:
            lo[a] -= band
    others = {k: v for k, v in scene.regions.boundaries.items() if k not in sides}
    inner = scene.replace(domain=dataclasses.replace(d, lo=tuple(lo), hi=tuple(hi)),
                          regions=dataclasses.replace(scene.regions, boundaries=others))
    if comm is not None and comm.size > 1:
        from hybrid.coupling.decomposition import coupled_slabs

        sph = build_sph(inner, comm, slabs=lambda size, width: coupled_slabs(inner, size, width))
    else:
        sph = build_sph(inner, None)
        comm = None
    seg_x, seg_n, seg_t, seg_side, ghost_x, ghost_seg = side_geometry(
        scene.regions.sph, sides, dx, H)
    p0 = (np.asarray(scene.initial.pressure(ghost_x), float)
          if scene.initial.pressure is not None else np.zeros(len(ghost_x)))
    u0 = np.asarray(scene.initial.velocity(ghost_x), float)
    names = scene.initial.fluid_names(ghost_x)
    a0 = np.zeros((len(ghost_x), len(scene.fluids)))
    a0[np.arange(len(ghost_x)), [scene.fluid_index(str(n)) for n in names]] = 1.0
    from hybrid.vof_fem.boundary import TAU_LENGTHS

    rho_c = np.array([f.rho0 * f.c for f in scene.fluids])
    tau = TAU_LENGTHS * max(d.size) / max(f.c for f in scene.fluids)
    outer = SideOuter(bounds, seg_x, seg_side, ghost_x, ghost_seg, len(scene.fluids), p0,
                      u0, a0, -seg_n, rho_c, tau)
    box = scene.regions.sph
    period = tuple(d.size[a] if d.periodic[a] else 0.0 for a in range(2))
    S = len(seg_x)
    # the searches' box holds the wall layers too (beyond the non-periodic sides)
    reach = (tuple(lo[a] - (0.0 if d.periodic[a] else band) for a in range(2)),
             tuple(hi[a] + (0.0 if d.periodic[a] else band) for a in range(2)))
    interface = Interface(seg_x, seg_n, seg_t, np.full(S, dx), np.arange(S), S, ghost_x,
                          lambda x: box.signed_distance(x) <= 0.0, reach, period)
    return CoupledStepper(sph, outer, interface, tuple(f.name for f in scene.fluids),
                          comm=comm, substeps=1, ghost_time=scene.time.ghost_time)

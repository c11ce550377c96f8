r"""The permeable boundary on its own: an SPH region coupled to an analytic outer flow.

A :class:`~hybrid.coupling.stepper.CoupledStepper` whose outer domain is a
:class:`~hybrid.coupling.outer.FieldOuter` (ghosts take the analytic state, the SPH
exchanges mass through the segments exactly as in a coupled run), with segments given
directly rather than from a gmsh mesh. Used by the coupling's tests and by
``workflows/coupled_disc.py``:

* :func:`disc_segments` — a regular ``nf``-gon whose facets are ``3 dx`` long (three
  segments each), the polygonal circle of radius ``3 dx / (2 sin(pi / nf))``;
* :func:`field_stepper` — the stepper for a scene's SPH region and such segments.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hybrid.coupling.ghosts import band_lattice
from hybrid.coupling.stepper import CoupledStepper, Interface


def disc_segments(nf: int, dx: float, centre: tuple[float, float] = (0.5, 0.5)
                  ) -> tuple[np.ndarray, float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A polygonal circle of ``nf`` facets, each exactly ``3 dx`` long (3 segments).

    Returns ``(centre, radius, r, n_in, t, facet)``: segment midpoints, unit normals
    *into* the disc (the SPH side), tangents ``(n_y, -n_x)`` and the facet of each
    segment; ``radius`` is the circumradius (the vertices lie on the circle).
    """
    radius = 3 * dx / (2 * np.sin(np.pi / nf))
    c = np.asarray(centre, float)
    ang = 2 * np.pi * np.arange(nf + 1) / nf
    verts = c + radius * np.column_stack([np.cos(ang), np.sin(ang)])
    r, n_in, facet = [], [], []
    for f in range(nf):
        a, b = verts[f], verts[f + 1]
        mid = 0.5 * (a + b)
        for k in range(3):
            r.append(a + (k + 0.5) / 3 * (b - a))
            n_in.append((c - mid) / np.linalg.norm(c - mid))
            facet.append(f)
    r_a, n_a, facet_a = np.array(r), np.array(n_in), np.array(facet)
    return c, float(radius), r_a, n_a, np.column_stack([n_a[:, 1], -n_a[:, 0]]), facet_a


def field_stepper(scene: Any, outer: Any, r: np.ndarray, n_in: np.ndarray, t: np.ndarray,
                  facet: np.ndarray | None = None, merge_close_pairs: bool = True,
                  substeps: int | str = 1, ghost_time: str = "extrapolate"
                  ) -> CoupledStepper:
    """A coupled stepper of ``scene``'s SPH region (``regions.sph``) against ``outer``.

    Segments of area ``dx`` at midpoints ``r`` with normals ``n_in`` into the SPH and
    tangents ``t``; ``facet`` groups them (one facet per segment if not given). Ghosts
    fill the band of width ``H`` outside the region on the lattice. ``merge_close_pairs``
    switches the merge of close pairs; ``substeps`` is the SPH steps per outer step and
    ``ghost_time`` the multi-rate ghosts' choice (:class:`CoupledStepper`; single-rate
    by default).
    """
    from hybrid.sph import build

    sph = build(scene)
    d, res = scene.domain, scene.resolution
    idx, _ = band_lattice(scene.regions.sph, d.lo, d.hi, d.periodic, res.dx, res.H)
    gx = np.asarray(d.lo) + (idx + 0.5) * res.dx
    facet = np.arange(len(r)) if facet is None else np.asarray(facet)
    shape = scene.regions.sph
    interface = Interface(r, n_in, t, np.full(len(r), res.dx), facet, int(facet.max()) + 1,
                          gx, lambda p: shape.signed_distance(p) <= 0.0, (d.lo, d.hi), d.size)
    return CoupledStepper(sph, outer, interface, tuple(f.name for f in scene.fluids),
                          merge_close_pairs=merge_close_pairs, substeps=substeps,
                          ghost_time=ghost_time)

"""Rectangle with a circular SPH hole: the curved coupled interface.

The VoF domain is ``[x0, x0 + lx] x [y0, y0 + ly]`` minus the disc of ``radius`` about
``center`` (OCC boolean cut). The circle is divided into ``n = round(2 pi r / Δx)``
facets of equal length (equal angles, nodes on the circle), ``Δx = cell_over_dx dx``;
the chord ``2 r sin(pi / n)`` is the facet length, as close to ``Δx`` as the
circumference allows. For segments of exactly ``dx`` the radius must make the chord an
exact multiple of ``dx``: :func:`matching_radius` gives the nearest such radius.
The mesh is the polygon's complement, so its area is
``lx ly - (n/2) r^2 sin(2 pi / n)``; :func:`polygon_area_error` gives the gap to the
disc. Cells are triangles (unstructured; the outer sides are divided into about
``l / Δx`` facets).

Parameters (``params``)
-----------------------
lx, ly : rectangle size (default 1, 1).
origin : lower-left corner (default (0, 0)).
center : disc centre (default the rectangle's centre).
radius : disc radius (default 0.25).
dx : SPH spacing (default 1/60).
cell_over_dx : integer ``Δx / dx`` (default 3).
cell : ``"tri"`` only (quadrilaterals around a circle would need an O-grid).

Groups: ``coupled`` (the circle), ``left``, ``right``, ``bottom``, ``top``; ``fluid``.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from meshes import _geometry as g
from meshes import _params as p

NAME = "disc_hole"
DEFAULTS: dict[str, Any] = {
    "lx": 1.0, "ly": 1.0, "origin": (0.0, 0.0), "center": None, "radius": 0.25,
    "dx": 1.0 / 60.0, "cell_over_dx": 3, "cell": "tri",
}
MIN_FACETS = 8


def facet_count(radius: float, size: float) -> int:
    """Number of facets on the circle: ``round(2 pi r / Δx)``."""
    return int(round(2.0 * math.pi * radius / size))


def matching_radius(radius: float, dx: float, cell_over_dx: int = 3) -> float:
    """The radius near ``radius`` whose ``n``-gon has chords of exactly ``Δx``.

    ``n = round(2 pi r / Δx)`` and ``r' = Δx / (2 sin(pi / n))``; for ``n >= 4`` the
    builder picks the same ``n`` for ``r'``.
    """
    size = cell_over_dx * dx
    n = facet_count(radius, size)
    return size / (2.0 * math.sin(math.pi / n))


def polygon_area_error(radius: float, n: int) -> float:
    """Disc area minus the inscribed regular ``n``-gon's: ``pi r^2 - n r^2 sin(2pi/n)/2``."""
    return math.pi * radius**2 - 0.5 * n * radius**2 * math.sin(2.0 * math.pi / n)


def draw(model: type, params: Mapping[str, Any]) -> dict[str, int]:
    """Draw rectangle minus disc, set the mesh controls and name the groups."""
    q = p.resolve(NAME, params, DEFAULTS)
    lx = p.positive_float(NAME, "lx", q["lx"])
    ly = p.positive_float(NAME, "ly", q["ly"])
    x0, y0 = p.point(NAME, "origin", q["origin"])
    center = (x0 + lx / 2, y0 + ly / 2) if q["center"] is None else q["center"]
    cx, cy = p.point(NAME, "center", center)
    r = p.positive_float(NAME, "radius", q["radius"])
    dx = p.positive_float(NAME, "dx", q["dx"])
    k = p.positive_int(NAME, "cell_over_dx", q["cell_over_dx"])
    p.choice(NAME, "cell", q["cell"], ("tri",))
    margin = min(cx - r - x0, x0 + lx - cx - r, cy - r - y0, y0 + ly - cy - r)
    p.require(NAME, "radius", r, margin > 0, "the disc must lie strictly inside the rectangle")
    size = k * dx
    n = facet_count(r, size)
    p.require(NAME, "radius", r, n >= MIN_FACETS,
              f"at least {MIN_FACETS} facets of size {size:.6g} on the circle (got {n})")
    occ = model.occ
    rect = occ.addRectangle(x0, y0, 0.0, lx, ly)
    disc = occ.addDisk(cx, cy, 0.0, r, r)
    out, _ = occ.cut([(2, rect)], [(2, disc)])
    occ.synchronize()
    surfaces = [t for d, t in out if d == 2]
    sides = _classify_curves(model, (x0, y0, x0 + lx, y0 + ly), (cx, cy, r))
    mesh = model.mesh
    mesh.setTransfiniteCurve(sides["coupled"][0], n + 1)
    for name, length in (("bottom", lx), ("top", lx), ("left", ly), ("right", ly)):
        mesh.setTransfiniteCurve(sides[name][0], max(1, int(round(length / size))) + 1)
    return g.name_groups(model, sides, surfaces)


def _classify_curves(
    model: type, box: tuple[float, float, float, float], disc: tuple[float, float, float]
) -> dict[str, list[int]]:
    """Name the boundary curves of the cut surface by their centres of mass."""
    x0, y0, x1, y1 = box
    cx, cy, _ = disc
    tol = 1e-6 * max(x1 - x0, y1 - y0)
    centres = {
        "coupled": (cx, cy), "bottom": (0.5 * (x0 + x1), y0), "top": (0.5 * (x0 + x1), y1),
        "left": (x0, 0.5 * (y0 + y1)), "right": (x1, 0.5 * (y0 + y1)),
    }
    found: dict[str, list[int]] = {}
    for _, c in model.getEntities(1):
        m = np.asarray(model.occ.getCenterOfMass(1, c)[:2])
        name = next((k for k, v in centres.items() if np.all(abs(m - v) < tol)), None)
        if name is None:
            raise RuntimeError(f"disc_hole: unexpected curve {c} with centre of mass {m}")
        found.setdefault(name, []).append(c)
    order = ("coupled", "left", "right", "bottom", "top")
    if any(len(found.get(k, [])) != 1 for k in order):
        raise RuntimeError(f"disc_hole: boundary curves not recognised: {found}")
    return {k: found[k] for k in order}


def build(model: type, params: Mapping[str, Any]) -> type:
    """Draw and mesh the rectangle with the circular hole; return ``model``."""
    draw(model, params)
    model.mesh.generate(2)
    return model

"""Rectangle with a rectangular SPH hole: a straight coupled boundary on four sides.

The VoF domain is ``[x0, x1] x [y0, y1]`` minus the hole ``[hx0, hx1] x [hy0, hy1]``,
which must lie strictly inside. Every side, outer and inner, is divided into facets of
the cell size ``size`` (each side's length must be a whole number of cells, so that the
coupled facets are whole multiples of the SPH spacing); the triangles inside are
unstructured. For a droplet or a bubble that straddles a coupled boundary.

Parameters (``params``)
-----------------------
x0, x1, y0, y1 : the outer rectangle (default the unit square).
hole : ``((hx0, hy0), (hx1, hy1))``, the hole's lower-left and upper-right corners
    (default ``((0.25, 0.25), (0.75, 0.75))``).
size : the cell size (default 1/32).
cell : ``"tri"`` only.

Groups: ``coupled`` (the hole's four sides), ``left``, ``right``, ``bottom``, ``top``;
surface ``fluid``.
"""

from __future__ import annotations

from typing import Any, Mapping

from meshes import _geometry as g
from meshes import _params as p

NAME = "box_hole"
DEFAULTS: dict[str, Any] = {"x0": 0.0, "x1": 1.0, "y0": 0.0, "y1": 1.0,
                            "hole": ((0.25, 0.25), (0.75, 0.75)), "size": 1.0 / 32.0,
                            "cell": "tri"}


def draw(model: type, params: Mapping[str, Any]) -> dict[str, int]:
    """Draw the rectangle minus the hole, divide its sides and name the groups."""
    q = p.resolve(NAME, params, DEFAULTS)
    x0, x1, y0, y1 = (float(q[k]) for k in ("x0", "x1", "y0", "y1"))
    p.require(NAME, "x1", x1, x1 > x0, f"greater than x0 = {x0!r}")
    p.require(NAME, "y1", y1, y1 > y0, f"greater than y0 = {y0!r}")
    try:
        lo, hi = q["hole"]
    except (TypeError, ValueError):
        p.require(NAME, "hole", q["hole"], False, "two corners ((hx0, hy0), (hx1, hy1))")
    (a, c), (b, d) = p.point(NAME, "hole", lo), p.point(NAME, "hole", hi)
    p.require(NAME, "hole", q["hole"], x0 < a < b < x1 and y0 < c < d < y1,
              f"a rectangle strictly inside ({x0}, {y0})..({x1}, {y1})")
    size = p.positive_float(NAME, "size", q["size"])
    p.choice(NAME, "cell", q["cell"], ("tri",))
    counts = {"x": p.cell_count(NAME, "size", size, x1 - x0, size),
              "y": p.cell_count(NAME, "size", size, y1 - y0, size),
              "hx": p.cell_count(NAME, "size", size, b - a, size),
              "hy": p.cell_count(NAME, "size", size, d - c, size)}
    geo = model.geo
    outer = g.rectangle(model, (x0, y0), (x1, y1))
    pts = [geo.addPoint(a, c, 0), geo.addPoint(b, c, 0), geo.addPoint(b, d, 0),
           geo.addPoint(a, d, 0)]
    inner = [geo.addLine(pts[i], pts[(i + 1) % 4]) for i in range(4)]
    hole = geo.addCurveLoop(inner)
    # the outer rectangle's own surface is replaced by one with the hole
    geo.remove([(2, outer.surface)])
    loop = geo.addCurveLoop([outer.bottom, outer.right, -outer.top, -outer.left])
    surface = geo.addPlaneSurface([loop, hole])
    geo.synchronize()
    mesh = model.mesh
    for cv in (outer.bottom, outer.top):
        mesh.setTransfiniteCurve(cv, counts["x"] + 1)
    for cv in (outer.left, outer.right):
        mesh.setTransfiniteCurve(cv, counts["y"] + 1)
    for i, cv in enumerate(inner):
        mesh.setTransfiniteCurve(cv, counts["hx" if i % 2 == 0 else "hy"] + 1)
    return g.name_groups(model, {"coupled": inner, "left": [outer.left],
                                 "right": [outer.right], "bottom": [outer.bottom],
                                 "top": [outer.top]}, [surface])


def build(model: type, params: Mapping[str, Any]) -> type:
    """Draw and mesh the rectangle with the rectangular hole; return ``model``."""
    draw(model, params)
    model.mesh.generate(2)
    return model

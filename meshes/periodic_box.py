"""Periodic box ``[0, L] x [y0, y1]`` whose opposite sides are gmsh-periodic.

Parameters (``params``)
-----------------------
L : length in x (default 1).
y0, y1 : extent in y (default -1, 1).
nx, ny : cells along x and y (default 16, 32).
cell : ``"quad"`` or ``"tri"`` (default ``"quad"``).
structured : as in :mod:`meshes.unit_square`.

Groups: ``left``/``right`` (x = 0 / L) and ``bottom``/``top`` (y = y0 / y1) with
``right`` and ``top`` meshed as exact translates of ``left`` and ``bottom``
(``setPeriodic``), so periodic face pairs match node by node; surface ``fluid``.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

from meshes import _geometry as g
from meshes import _params as p

NAME = "periodic_box"
DEFAULTS: dict[str, Any] = {
    "L": 1.0, "y0": -1.0, "y1": 1.0, "nx": 16, "ny": 32, "cell": "quad", "structured": True,
}


def draw(model: type, params: Mapping[str, Any]) -> dict[str, int]:
    """Draw the geometry, set its mesh controls and name its groups (no meshing)."""
    return _draw(model, params)[0]


def _draw(model: type, params: Mapping[str, Any]) -> tuple[dict[str, int], Callable[[], None]]:
    """:func:`draw`, plus the step that snaps the meshed nodes onto the grid."""
    q = p.resolve(NAME, params, DEFAULTS)
    length = p.positive_float(NAME, "L", q["L"])
    y0, y1 = float(q["y0"]), float(q["y1"])
    p.require(NAME, "y1", y1, y1 > y0, f"greater than y0 = {y0!r}")
    nx = p.positive_int(NAME, "nx", q["nx"])
    ny = p.positive_int(NAME, "ny", q["ny"])
    cell = p.choice(NAME, "cell", q["cell"], g.CELLS)
    structured = p.choice(NAME, "structured", q["structured"], (True, False))
    p.require(NAME, "structured", structured, structured or cell == "tri",
              "True for quadrilaterals (only triangles may be unstructured)")
    r = g.rectangle(model, (0.0, y0), (length, y1))
    model.geo.synchronize()
    g.structure(model, r, nx, ny, cell, structured)
    g.periodic(model, r.right, r.left, length, 0.0)
    g.periodic(model, r.top, r.bottom, 0.0, y1 - y0)
    groups = g.name_groups(
        model,
        {"left": [r.left], "right": [r.right], "bottom": [r.bottom], "top": [r.top]},
        [r.surface],
    )
    return groups, lambda: g.snap_to_grid(model, r, (0.0, y0), (length, y1), nx, ny, structured)


def build(model: type, params: Mapping[str, Any]) -> type:
    """Draw and mesh the periodic box; return ``model``."""
    _, snap = _draw(model, params)
    model.mesh.generate(2)
    snap()
    return model

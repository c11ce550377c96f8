"""VoF part of the seed's coupled Kelvin-Helmholtz case (seed section IV).

The periodic domain ``[0, L] x [-L, L]`` minus the SPH band ``y in [b0 L, b1 L]``
(default ``band = (0.25, 0.75)``): a lower surface ``[0, L] x [-L, b0 L]`` and an upper
surface ``[0, L] x [b1 L, L]``, which are neighbours through the periodic sides
``y = -L`` / ``y = L``. The Cartesian cells have size ``Δx = cell_over_dx * dx``
(the seed: ``Δx = H = 3 dx``); the coupled curves ``y = b0 L`` and ``y = b1 L`` are
divided from ``x = 0`` into facets exactly ``Δx`` long, so every facet holds
``cell_over_dx`` segments of length ``dx`` on the SPH lattice.

Parameters (``params``)
-----------------------
L : domain length (default 1).
dx : SPH particle spacing (default L/600, the seed's).
cell_over_dx : integer ``Δx / dx`` (default 3).
band : the SPH band in units of L (default (0.25, 0.75)).
cell : ``"quad"`` or ``"tri"`` (default ``"quad"``).
structured : triangles on the Cartesian grid or unstructured (sides still divided).

Groups: ``coupled`` (both band edges), ``left``/``right`` (x = 0 / L, periodic),
``bottom``/``top`` (y = -L / L, periodic partners); surface ``fluid`` (both pieces).
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

from meshes import _geometry as g
from meshes import _params as p

NAME = "kh_coupled_strip"
DEFAULTS: dict[str, Any] = {
    "L": 1.0, "dx": 1.0 / 600.0, "cell_over_dx": 3, "band": (0.25, 0.75),
    "cell": "quad", "structured": True,
}


def draw(model: type, params: Mapping[str, Any]) -> dict[str, int]:
    """Draw the geometry, set its mesh controls and name its groups (no meshing)."""
    return _draw(model, params)[0]


def _draw(model: type, params: Mapping[str, Any]) -> tuple[dict[str, int], Callable[[], None]]:
    """:func:`draw`, plus the step that snaps the meshed nodes onto the grid."""
    q = p.resolve(NAME, params, DEFAULTS)
    length = p.positive_float(NAME, "L", q["L"])
    dx = p.positive_float(NAME, "dx", q["dx"])
    k = p.positive_int(NAME, "cell_over_dx", q["cell_over_dx"])
    b0, b1 = p.point(NAME, "band", q["band"])
    p.require(NAME, "band", q["band"], -1.0 < b0 < b1 < 1.0, "-1 < b0 < b1 < 1 (units of L)")
    cell = p.choice(NAME, "cell", q["cell"], g.CELLS)
    structured = p.choice(NAME, "structured", q["structured"], (True, False))
    p.require(NAME, "structured", structured, structured or cell == "tri",
              "True for quadrilaterals (only triangles may be unstructured)")
    size = k * dx
    nx = p.cell_count(NAME, "dx", dx, length, size)
    y_lo, y_hi = b0 * length, b1 * length
    n_low = p.cell_count(NAME, "dx", dx, y_lo + length, size)
    n_up = p.cell_count(NAME, "dx", dx, length - y_hi, size)
    low = g.rectangle(model, (0.0, -length), (length, y_lo))
    up = g.rectangle(model, (0.0, y_hi), (length, length))
    model.geo.synchronize()
    g.structure(model, low, nx, n_low, cell, structured)
    g.structure(model, up, nx, n_up, cell, structured)
    g.periodic(model, low.right, low.left, length, 0.0)
    g.periodic(model, up.right, up.left, length, 0.0)
    g.periodic(model, up.top, low.bottom, 0.0, 2.0 * length)
    groups = g.name_groups(
        model,
        {
            "coupled": [low.top, up.bottom],
            "left": [low.left, up.left],
            "right": [low.right, up.right],
            "bottom": [low.bottom],
            "top": [up.top],
        },
        [low.surface, up.surface],
    )

    def snap() -> None:
        g.snap_to_grid(model, low, (0.0, -length), (length, y_lo), nx, n_low, structured)
        g.snap_to_grid(model, up, (0.0, y_hi), (length, length), nx, n_up, structured)

    return groups, snap


def build(model: type, params: Mapping[str, Any]) -> type:
    """Draw and mesh the coupled KH strip; return ``model``."""
    _, snap = _draw(model, params)
    model.mesh.generate(2)
    snap()
    return model

"""A channel ``[0, L] x [0, W]`` periodic in ``y``, open at ``x = 0`` and ``x = L``, with
an optional SPH band ``x in [b0, b1]`` across it.

With a band the VoF covers an inflow piece ``[0, b0] x [0, W]`` and an outflow piece
``[b1, L] x [0, W]``; the band's edges ``x = b0`` and ``x = b1`` are the coupled curves.
Without one (``band = None``) the VoF covers the whole channel at the same cells: the
VoF-only run of the same case. The Cartesian cells have size ``Δx = cell_over_dx * dx``
and every length must be whole cells, so each coupled facet holds ``cell_over_dx``
segments of length ``dx`` on the SPH lattice (as in :mod:`meshes.kh_coupled_strip`).

Parameters (``params``)
-----------------------
L, W : length and width (default 2 and 1).
dx : SPH particle spacing (default 1/120).
cell_over_dx : integer ``Δx / dx`` (default 3).
band : ``(b0, b1)`` with ``0 < b0 < b1 < L``, or None (default (0.25, 1.25)).
cell : ``"quad"`` or ``"tri"`` (default ``"quad"``).

Groups: ``left`` (x = 0, the inflow), ``right`` (x = L), ``bottom``/``top`` (y = 0 / W, periodic
partners), ``coupled`` (both band edges, only with a band); surface ``fluid``.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

from meshes import _geometry as g
from meshes import _params as p

NAME = "channel_band"
DEFAULTS: dict[str, Any] = {"L": 2.0, "W": 1.0, "dx": 1.0 / 120.0, "cell_over_dx": 3,
                            "band": (0.25, 1.25), "cell": "quad"}


def draw(model: type, params: Mapping[str, Any]) -> dict[str, int]:
    """Draw the geometry, set its mesh controls and name its groups (no meshing)."""
    return _draw(model, params)[0]


def _draw(model: type, params: Mapping[str, Any]) -> tuple[dict[str, int], Callable[[], None]]:
    q = p.resolve(NAME, params, DEFAULTS)
    length = p.positive_float(NAME, "L", q["L"])
    width = p.positive_float(NAME, "W", q["W"])
    dx = p.positive_float(NAME, "dx", q["dx"])
    k = p.positive_int(NAME, "cell_over_dx", q["cell_over_dx"])
    cell = p.choice(NAME, "cell", q["cell"], g.CELLS)
    size = k * dx
    ny = p.cell_count(NAME, "dx", dx, width, size)
    if q["band"] is None:
        pieces = [(0.0, length)]
    else:
        b0, b1 = p.point(NAME, "band", q["band"])
        p.require(NAME, "band", q["band"], 0.0 < b0 < b1 < length, f"0 < b0 < b1 < L = {length!r}")
        pieces = [(0.0, b0), (b1, length)]
    rects = [(g.rectangle(model, (x0, 0.0), (x1, width)), x0, x1,
              p.cell_count(NAME, "dx", dx, x1 - x0, size)) for x0, x1 in pieces]
    model.geo.synchronize()
    for r, _, _, nx in rects:
        g.structure(model, r, nx, ny, cell, True)
        g.periodic(model, r.top, r.bottom, 0.0, width)
    first, last = rects[0][0], rects[-1][0]
    curves = {"left": [first.left], "right": [last.right],
              "bottom": [r.bottom for r, *_ in rects], "top": [r.top for r, *_ in rects]}
    if len(rects) == 2:
        curves["coupled"] = [first.right, last.left]
    groups = g.name_groups(model, curves, [r.surface for r, *_ in rects])

    def snap() -> None:
        for r, x0, x1, nx in rects:
            g.snap_to_grid(model, r, (x0, 0.0), (x1, width), nx, ny, True)

    return groups, snap


def build(model: type, params: Mapping[str, Any]) -> type:
    """Draw and mesh the channel; return ``model``."""
    _, snap = _draw(model, params)
    model.mesh.generate(2)
    snap()
    return model

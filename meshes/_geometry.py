"""Shared drawing steps: structured rectangles, periodic pairs and physical groups."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

CELLS = ("quad", "tri")
FLUID = "fluid"


@dataclass(frozen=True)
class Rect:
    """Tags of a rectangle drawn with the built-in kernel.

    ``bottom`` and ``top`` run in +x, ``left`` and ``right`` in +y, so opposite sides
    are translates of each other (what ``setPeriodic`` needs).
    """

    bottom: int
    right: int
    top: int
    left: int
    surface: int
    corners: tuple[int, int, int, int]


def rectangle(model: type, lo: tuple[float, float], hi: tuple[float, float]) -> Rect:
    """Draw ``[lo, hi]`` with ``model.geo`` (not synchronised)."""
    geo = model.geo
    (x0, y0), (x1, y1) = lo, hi
    p = [geo.addPoint(x0, y0, 0), geo.addPoint(x1, y0, 0),
         geo.addPoint(x1, y1, 0), geo.addPoint(x0, y1, 0)]
    bottom = geo.addLine(p[0], p[1])
    right = geo.addLine(p[1], p[2])
    top = geo.addLine(p[3], p[2])
    left = geo.addLine(p[0], p[3])
    loop = geo.addCurveLoop([bottom, right, -top, -left])
    surface = geo.addPlaneSurface([loop])
    return Rect(bottom, right, top, left, surface, tuple(p))  # type: ignore[arg-type]


def structure(model: type, r: Rect, nx: int, ny: int, cell: str, structured: bool) -> None:
    """Mesh controls: ``nx`` x ``ny`` divisions, quads (recombined) or triangles.

    With ``structured`` the surface is transfinite (``2 nx ny`` triangles or ``nx ny``
    quadrilaterals); otherwise only the sides are divided and the triangles inside are
    unstructured. Call after ``synchronize``.
    """
    mesh = model.mesh
    for c in (r.bottom, r.top):
        mesh.setTransfiniteCurve(c, nx + 1)
    for c in (r.left, r.right):
        mesh.setTransfiniteCurve(c, ny + 1)
    if structured:
        mesh.setTransfiniteSurface(r.surface, "Left", list(r.corners))
    if cell == "quad":
        mesh.setRecombine(2, r.surface)


def translate(dx: float, dy: float) -> list[float]:
    """Row-major 4x4 affine translation for ``setPeriodic``."""
    return [1, 0, 0, dx, 0, 1, 0, dy, 0, 0, 1, 0, 0, 0, 0, 1]


def periodic(model: type, slave: int, master: int, dx: float, dy: float) -> None:
    """Make curve ``slave`` the image of ``master`` under translation by (dx, dy)."""
    model.mesh.setPeriodic(1, [slave], [master], translate(dx, dy))


def name_groups(
    model: type, curves: Mapping[str, Sequence[int]], surfaces: Sequence[int]
) -> dict[str, int]:
    """Physical groups: curves by name (tags 1, 2, ...), all ``surfaces`` as ``fluid``.

    Returns
    -------
    dict
        Group name -> physical tag; the tags are distinct across dimensions.
    """
    tags: dict[str, int] = {}
    for i, (name, ids) in enumerate(curves.items(), start=1):
        model.addPhysicalGroup(1, list(ids), i)
        model.setPhysicalName(1, i, name)
        tags[name] = i
    fluid = len(tags) + 1
    model.addPhysicalGroup(2, list(surfaces), fluid)
    model.setPhysicalName(2, fluid, FLUID)
    tags[FLUID] = fluid
    return tags


def snap_to_grid(model: type, r: Rect, lo: tuple[float, float], hi: tuple[float, float],
                 nx: int, ny: int, interior: bool) -> None:
    """Move the nodes of a meshed rectangle exactly onto its Cartesian grid.

    gmsh places transfinite nodes by accumulated parametric steps (errors of ~1e-13);
    here node ``(i, j)`` is set to ``lo + (i hx, j hy)`` (``hi`` itself for the last
    index), so facets are ``hx`` long to round-off of the coordinates. With
    ``interior`` False only the sides and corners move (unstructured triangles inside).
    Periodic partners stay exact translates since both land on the same grid lines.
    """
    hx, hy = (hi[0] - lo[0]) / nx, (hi[1] - lo[1]) / ny
    ents = [(0, p) for p in r.corners] + [(1, c) for c in (r.bottom, r.right, r.top, r.left)]
    if interior:
        ents.append((2, r.surface))
    for dim, tag in ents:
        tags, coords, params = model.mesh.getNodes(dim, tag, False, True)
        if len(tags) == 0:
            continue
        xyz = np.asarray(coords).reshape(-1, 3)
        pdim = len(params) // len(tags)
        i = np.rint((xyz[:, 0] - lo[0]) / hx)
        j = np.rint((xyz[:, 1] - lo[1]) / hy)
        x = np.where(i == nx, hi[0], lo[0] + i * hx)
        y = np.where(j == ny, hi[1], lo[1] + j * hy)
        if interior or dim < 2:
            for n, t in enumerate(tags):
                model.mesh.setNode(int(t), [x[n], y[n], 0.0], list(params[n * pdim:(n + 1) * pdim]))

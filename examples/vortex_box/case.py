"""A user's own case: a drop carried by a vortex through an SPH patch in a closed tank.

The VoF mesh is this folder's gmsh script ``box_hole.geo`` (a square tank with a square
hole); the SPH fills the hole, taken from the mesh (``Polygon.from_mesh``: the loop of the
script's physical curve ``coupled``), so its shape is written once, in the script. The flow is the tank's first Taylor–Green mode,
``u = U (sin(pi x) cos(pi y), -cos(pi x) sin(pi y))``, which slips along the walls and
decays by viscosity; a drop of a second fluid of the same density starts at
``(0.5, 0.125)`` and is carried into the SPH patch and out of it.

Run it::

    hybrid run examples/vortex_box/case.py --set t_end=0.5 --out results/vortex_box
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hybrid.scene import (Domain, Fluid, Initial, MeshSpec, Output, Polygon, Regions,
                          Resolution, Scene, Time)
from hybrid.scenes import scene

HERE = Path(__file__).resolve().parent
DX = 1.0 / 48          # the SPH spacing the script's cells (3 dx) are made for
U = 1.0
DROP = ((0.5, 0.125), 0.1)


def velocity(x: np.ndarray) -> np.ndarray:
    """The tank's first Taylor–Green mode (zero normal velocity on every wall)."""
    px, py = np.pi * x[:, 0], np.pi * x[:, 1]
    return U * np.column_stack([np.sin(px) * np.cos(py), -np.cos(px) * np.sin(py)])


def fluid(x: np.ndarray) -> np.ndarray:
    (cx, cy), r = DROP
    return np.where(np.hypot(x[:, 0] - cx, x[:, 1] - cy) < r, "drop", "liquid")


@scene("vortex_box")
def vortex_box(t_end: float = 1.0, re: float = 100.0, ma: float = 0.1) -> Scene:
    """A drop carried by a vortex through an SPH patch (a user's .geo mesh)."""
    c = U / ma
    mu = U * 1.0 / re
    walls = {side: "slip" for side in ("left", "right", "bottom", "top")}
    mesh = MeshSpec.file(HERE / "box_hole.geo")
    return Scene(
        name="vortex_box",
        domain=Domain((0.0, 0.0), (1.0, 1.0), (False, False)),
        fluids=(Fluid("liquid", 1.0, c, 7.0, mu), Fluid("drop", 1.0, c, 7.0, mu)),
        initial=Initial(fluid=fluid, velocity=velocity),
        # the SPH region is the mesh's hole, taken from the coupled curve
        regions=Regions(sph=Polygon.from_mesh(mesh, ("coupled",)), mesh=mesh,
                        coupled="coupled", boundaries={**walls, "coupled": "coupled"}),
        resolution=Resolution(dx=DX),
        time=Time(t_end=t_end),
        output=Output(every=0.25, series_every=0.05),
    )

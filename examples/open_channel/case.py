"""A user's own case with open boundaries: slugs of two fluids through an SPH band.

A channel ``[0, 1.5] x [0, 1]``, periodic in ``y`` (this folder's ``channel.geo``): a
VoF inlet piece ``[0, 0.25]`` with a uniform stream ``U`` that carries slugs of the two
fluids (0.2 in time each), the SPH band ``[0.25, 1]`` (taken from the typed box, as the
band's edges are two open curves, not a hole), and a VoF outlet piece ``[1, 1.5]`` at
fixed pressure. Each fluid's mass is counted through the inlet and the outlet
(``summary.json``: ``mass.inflow``).

Run it::

    hybrid run examples/open_channel/case.py --set t_end=1.5 --out results/open_channel
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hybrid.scene import (Box, Domain, Fluid, Inlet, Initial, MeshSpec, Outlet, Output,
                          Regions, Resolution, Scene, Time)
from hybrid.scenes import scene

HERE = Path(__file__).resolve().parent
DX = 1.0 / 24          # the script's cells (1/8) are 3 dx
U = 1.0


def slugs(x: np.ndarray, t: float) -> np.ndarray:
    """Volume fraction of the first fluid at the inlet: alternating slugs, 0.2 long."""
    return np.full(len(x), 1.0 if (t % 0.4) < 0.2 else 0.0)


@scene("open_channel")
def open_channel(t_end: float = 1.5, ma: float = 0.1) -> Scene:
    """Slugs of two fluids from a VoF inlet through an SPH band to a VoF outlet."""
    c = U / ma
    return Scene(
        name="open_channel",
        domain=Domain((0.0, 0.0), (1.5, 1.0), (False, True)),
        fluids=(Fluid("a", 1.0, c, 7.0, 0.01), Fluid("b", 1.0, c, 7.0, 0.01)),
        initial=Initial("a", lambda x: np.tile([U, 0.0], (len(x), 1))),
        regions=Regions(sph=Box((0.25, 0.0), (1.0, 1.0)),
                        mesh=MeshSpec.file(HERE / "channel.geo"), coupled="coupled",
                        boundaries={"inlet": Inlet((U, 0.0), slugs), "outlet": Outlet(0.0),
                                    "bottom": "periodic", "top": "periodic",
                                    "coupled": "coupled"}),
        resolution=Resolution(dx=DX),
        time=Time(t_end=t_end),
        output=Output(every=0.25, series_every=0.05),
    )

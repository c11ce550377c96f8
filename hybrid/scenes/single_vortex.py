"""Rider–Kothe single vortex: a disc stretched and brought back (pure VoF advection).

Disc of radius 0.15 at (0.5, 0.75) in the unit square, stream function
``psi = sin^2(pi x) sin^2(pi y) / pi * cos(pi t / T)``, ``T = 8`` (reversed at T/2);
the shape error ``E1 = sum |alpha(T) - alpha(0)| V`` measures the scheme.
"""

from __future__ import annotations

import numpy as np

from hybrid.scene import (Disc, Domain, Fluid, Initial, MeshSpec, Output, PrescribedFlow,
                          Regions, Resolution, Scene, Time)
from hybrid.scenes.registry import scene

PERIOD = 8.0
DISC = Disc((0.5, 0.75), 0.15)


def _stream(x: np.ndarray) -> np.ndarray:
    return np.sin(np.pi * x[..., 0]) ** 2 * np.sin(np.pi * x[..., 1]) ** 2 / np.pi


def _velocity(x: np.ndarray) -> np.ndarray:
    ux = -np.sin(np.pi * x[..., 0]) ** 2 * np.sin(2 * np.pi * x[..., 1])
    uy = np.sin(np.pi * x[..., 1]) ** 2 * np.sin(2 * np.pi * x[..., 0])
    return np.stack([ux, uy], axis=-1)


FLOW = PrescribedFlow(
    stream=_stream, velocity=_velocity,
    g=lambda t: float(np.cos(np.pi * t / PERIOD)),
    G=lambda t: float(PERIOD / np.pi * np.sin(np.pi * t / PERIOD)),
    g_max=1.0)


def disc_fluid(x: np.ndarray) -> np.ndarray:
    """``disc`` inside the circle, ``ambient`` outside."""
    return np.where(DISC.signed_distance(x) < 0.0, "disc", "ambient")


def initial_velocity(x: np.ndarray) -> np.ndarray:
    return _velocity(np.asarray(x, dtype=float))


def advection_scene(name: str, flow: PrescribedFlow, fluid, velocity, n: int, cell: str,
                    courant: float, t_end: float, builder_params: dict | None = None) -> Scene:
    """Shared set-up of the prescribed-velocity advection scenes on the unit square
    (``flow`` the scene's :attr:`~hybrid.scene.Scene.prescribed_flow`)."""
    from hybrid.errors import ConfigError

    if cell not in ("quad", "tri"):
        raise ConfigError(f"cell = {cell!r} is not allowed: one of ('quad', 'tri')")
    if n < 4:
        raise ConfigError(f"n = {n!r} is not allowed: at least 4 cells per side")
    walls = {"left": "wall", "right": "wall", "bottom": "wall", "top": "wall"}
    return Scene(
        name=name,
        domain=Domain((0.0, 0.0), (1.0, 1.0)),
        fluids=(Fluid("disc", 1.0, 10.0, 1.0), Fluid("ambient", 1.0, 10.0, 1.0)),
        initial=Initial(fluid=fluid, velocity=velocity),
        regions=Regions(mesh=MeshSpec("unit_square", {"n": n, "cell": cell,
                                                      **(builder_params or {})}),
                        boundaries=walls),
        resolution=Resolution(dx=1.0 / n, h_over_dx=1.0),
        time=Time(t_end=t_end, courant=courant),
        output=Output(every=0.0, series_every=t_end / 8.0, figures=False),
        analysis=("shape_error",),
        prescribed_flow=flow,
    )


@scene("single_vortex")
def single_vortex(n: int = 64, cell: str = "quad", courant: float = 0.5,
                  structured: bool = True) -> Scene:
    """Rider–Kothe single vortex (T=8, reversed at T/2), shape error E1."""
    return advection_scene("single_vortex", FLOW, disc_fluid, initial_velocity, n, cell,
                           courant, PERIOD, {"structured": structured} if cell == "tri" else None)

r"""Hydrostatic water column in a closed tank with Adami walls and gravity (SPH-only).

A tank ``[0, W] x [0, H]`` filled with water, walls on all four sides, gravity
``-g e_y``. The initial density follows the hydrostatic pressure
``p = rho0 g (H - y)`` through the EOS; the column must stay at rest with
``p(y) = rho0 g (H - y)`` and no particle may leave the tank.
"""

from __future__ import annotations

import numpy as np

from hybrid.scene import Box, Domain, Fluid, Initial, Output, Physics, Regions, Resolution, Scene, Time
from hybrid.scenes.registry import scene

RHO0 = 1000.0


@scene("hydrostatic")
def hydrostatic(nx: int = 20, height: float = 1.0, width: float = 0.5, g: float = 9.81,
                mu: float = 1.0, t_end: float = 2.0, kernel: str = "quintic") -> Scene:
    """Water column in a closed tank with walls and gravity (p vs rho g (H - y))."""
    from hybrid.errors import ConfigError

    if not isinstance(nx, int) or nx < 6:
        raise ConfigError(f"nx = {nx!r} is not allowed: an integer >= 6 (particles across)")
    if not (height > 0 and width > 0 and g > 0):
        raise ConfigError(f"height, width, g = {(height, width, g)!r} are not allowed: > 0")
    dx = width / nx
    c = 10.0 * np.sqrt(g * height)

    def pressure(x: np.ndarray) -> np.ndarray:
        return RHO0 * g * (height - x[:, 1])

    def velocity(x: np.ndarray) -> np.ndarray:
        return np.zeros_like(x)

    return Scene(
        name="hydrostatic",
        domain=Domain((0.0, 0.0), (width, height), (False, False)),
        fluids=(Fluid("water", RHO0, float(c), 7.0, mu),),
        initial=Initial(fluid="water", velocity=velocity, pressure=pressure),
        regions=Regions(sph=Box((0.0, 0.0), (width, height))),
        resolution=Resolution(dx=dx, kernel=kernel),
        time=Time(t_end=t_end),
        physics=Physics(gravity=(0.0, -g)),
        output=Output(every=0.0, series_every=t_end / 20.0),
        analysis=("hydrostatic_pressure",),
    )

r"""Taylor–Green vortex in the periodic unit box (SPH-only).

.. math::

    u = U \sin(2\pi x)\cos(2\pi y),\quad v = -U\cos(2\pi x)\sin(2\pi y),\quad
    p = p_b + \frac{\rho_0 U^2}{4}\left[\cos(4\pi x) + \cos(4\pi y)\right],

decaying as ``exp(-8 pi^2 t / Re)`` with ``Re = U L / nu``, ``U = L = 1``; ``Ma = U/c =
0.1``. Analysis ``tg_decay`` fits the decay rate of ``max |u|``.
"""

from __future__ import annotations

import numpy as np

from hybrid.scene import Box, Domain, Fluid, Initial, Output, Physics, Regions, Resolution, Scene, Time
from hybrid.scenes.registry import scene

U = 1.0
RHO0 = 1.0


def tg_velocity(x: np.ndarray) -> np.ndarray:
    """Initial Taylor–Green velocity (U = 1)."""
    k = 2.0 * np.pi
    return U * np.column_stack([np.sin(k * x[:, 0]) * np.cos(k * x[:, 1]),
                                -np.cos(k * x[:, 0]) * np.sin(k * x[:, 1])])


def tg_pressure(x: np.ndarray) -> np.ndarray:
    """Initial Taylor–Green pressure (background 0)."""
    k = 4.0 * np.pi
    return 0.25 * RHO0 * U * U * (np.cos(k * x[:, 0]) + np.cos(k * x[:, 1]))


@scene("taylor_green")
def taylor_green(nx: int = 50, re: float = 100.0, t_end: float = 1.0, ma: float = 0.1,
                 kernel: str = "quintic") -> Scene:
    """Taylor–Green vortex, periodic unit box, SPH (decay of max|u| vs exp(-8 pi^2 t/Re))."""
    from hybrid.errors import ConfigError

    if not isinstance(nx, int) or nx < 10:
        raise ConfigError(f"nx = {nx!r} is not allowed: an integer >= 10")
    if not re > 0:
        raise ConfigError(f"re = {re!r} is not allowed: a number > 0")
    if not ma > 0:
        raise ConfigError(f"ma = {ma!r} is not allowed: a number > 0")
    return Scene(
        name="taylor_green",
        domain=Domain((0.0, 0.0), (1.0, 1.0), (True, True)),
        fluids=(Fluid("water", RHO0, U / ma, 7.0, RHO0 * U * 1.0 / re),),
        initial=Initial(fluid="water", velocity=tg_velocity, pressure=tg_pressure),
        regions=Regions(sph=Box((0.0, 0.0), (1.0, 1.0))),
        resolution=Resolution(dx=1.0 / nx, kernel=kernel),
        time=Time(t_end=t_end),
        physics=Physics(),
        output=Output(every=0.0, series_every=t_end / 50.0, fields=True),
        analysis=("tg_decay",),
    )

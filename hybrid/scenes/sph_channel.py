"""SPH-only channels with open sides (:mod:`hybrid.coupling.open_boundary`).

* ``sph_poiseuille``: plane Poiseuille flow between no-slip walls ``y = 0, h``, entering
  through an inlet at ``x = 0`` with the exact profile ``u = 6 U y (h - y) / h^2`` and
  leaving through an outlet at ``x = L`` at pressure 0; it starts from the exact
  solution (``p = G (L - x)``, ``G = 12 mu U / h^2``), which must stay.
* ``sph_slugs``: a channel periodic in ``y`` whose inlet carries alternating slugs of
  two fluids (0.2 in time each) at a uniform ``U``: each fluid's mass counted through
  both open sides.
* ``sph_pulse_out``: a plane pressure pulse running into a transmissive outlet (or a
  fixed-pressure one, ``transmissive=False``): what it leaves behind is the reflection.
"""

from __future__ import annotations

import numpy as np

from hybrid.scene import (Box, Domain, Fluid, Initial, Inlet, Outlet, Output, Regions,
                          Resolution, Scene, Time)
from hybrid.scenes.registry import scene

U = 1.0


def _check_resolution(resolution: int, least: int, what: str) -> None:
    from hybrid.errors import ConfigError

    if not isinstance(resolution, (int, np.integer)) or resolution < least:
        raise ConfigError(f"resolution = {resolution!r} is not allowed: an integer >= {least} "
                          f"({what})")


@scene("sph_poiseuille")
def sph_poiseuille(resolution: int = 20, length: float = 1.0, height: float = 0.5,
                   mu: float = 0.05, c: float = 15.0, t_end: float = 1.0) -> Scene:
    """Poiseuille flow between an inlet and an outlet (SPH only); resolution: particles
    across the channel."""
    _check_resolution(resolution, 6, "particles across the channel")
    G = 12.0 * mu * U / height**2

    def profile(x: np.ndarray, t: float = 0.0) -> np.ndarray:
        y = x[:, 1]
        return np.column_stack([6.0 * U * y * (height - y) / height**2, np.zeros(len(x))])

    return Scene(
        name="sph_poiseuille",
        domain=Domain((0.0, 0.0), (length, height), (False, False)),
        fluids=(Fluid("liquid", 1.0, c, 7.0, mu),),
        initial=Initial("liquid", profile, pressure=lambda x: G * (length - x[:, 0])),
        regions=Regions(sph=Box((0.0, 0.0), (length, height)),
                        boundaries={"left": Inlet(profile, 1.0), "right": Outlet(0.0)}),
        resolution=Resolution(dx=height / resolution),
        time=Time(t_end=t_end),
        output=Output(every=0.0, series_every=0.1),
    )


def slugs(x: np.ndarray, t: float) -> np.ndarray:
    """First-fluid fraction at the inlet: alternating slugs, 0.2 in time each."""
    return np.full(len(x), 1.0 if (t % 0.4) < 0.2 else 0.0)


@scene("sph_slugs")
def sph_slugs(resolution: int = 24, t_end: float = 1.5, ma: float = 0.1) -> Scene:
    """Slugs of two fluids through an SPH channel periodic in y (inlet, outlet)."""
    _check_resolution(resolution, 8, "particles per unit length")
    c = U / ma
    return Scene(
        name="sph_slugs",
        domain=Domain((0.0, 0.0), (1.0, 0.5), (False, True)),
        fluids=(Fluid("a", 1.0, c, 7.0, 0.01), Fluid("b", 1.0, c, 7.0, 0.01)),
        initial=Initial("a", lambda x: np.tile([U, 0.0], (len(x), 1))),
        regions=Regions(sph=Box((0.0, 0.0), (1.0, 0.5)),
                        boundaries={"left": Inlet((U, 0.0), slugs), "right": Outlet(0.0)}),
        resolution=Resolution(dx=1.0 / resolution),
        time=Time(t_end=t_end),
        output=Output(every=0.0, series_every=0.05),
    )


@scene("sph_pulse_out")
def sph_pulse_out(resolution: int = 60, transmissive: bool = True, amplitude: float = 0.5,
                  width: float = 0.05, x0: float = 0.4, c: float = 10.0,
                  t_end: float = 0.12) -> Scene:
    """A plane pressure pulse leaving an SPH channel through an outlet (wall at x = 0,
    periodic in y); resolution: particles per unit length."""
    _check_resolution(resolution, 20, "particles per unit length")

    def pressure(x: np.ndarray) -> np.ndarray:
        return amplitude * np.exp(-(((x[:, 0] - x0) / width) ** 2))

    def velocity(x: np.ndarray) -> np.ndarray:  # a simple wave running to +x
        return np.column_stack([pressure(x) / c, np.zeros(len(x))])

    return Scene(
        name="sph_pulse_out",
        domain=Domain((0.0, 0.0), (1.0, 0.2), (False, True)),
        fluids=(Fluid("liquid", 1.0, c, 7.0, 1e-4),),
        initial=Initial("liquid", velocity, pressure=pressure),
        regions=Regions(sph=Box((0.0, 0.0), (1.0, 0.2)),
                        boundaries={"right": Outlet(0.0, transmissive=bool(transmissive))}),
        resolution=Resolution(dx=1.0 / resolution),
        time=Time(t_end=t_end),
        output=Output(every=0.0, series_every=0.005),
    )

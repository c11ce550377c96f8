r"""The rising bubble of Hysing et al. (Int. J. Numer. Meth. Fluids 60 (2009) 1259).

A bubble of radius 0.25 at (0.5, 0.5) in the liquid column ``[0, 1] x [0, 2]``, no-slip
top and bottom, slip sides, gravity 0.98 downwards, to t = 3:

======  =====  =====  ====  ====  =====
case    rho_l  rho_g  mu_l  mu_g  sigma
======  =====  =====  ====  ====  =====
1       1000   100    10    1     24.5
2       1000   1      10    0.1   1.96
======  =====  =====  ====  ====  =====

Their TP2D reference (finest grid, Table 2 and 4): case 1, circularity 0.9013 at
t = 1.9041, rise velocity 0.2417 at 0.9213, centroid 1.0813 at t = 3; case 2, velocity
peaks 0.2524 at 0.7332 and 0.2434 at 2.0705, centroid 1.1380 (the
:data:`REFERENCE` the analysis ``bubble`` is compared with).

The speeds of sound follow :func:`hybrid.eos.sound_speeds` with the velocity scale
0.25, the height 2 under gravity and the Laplace pressure ``sigma / r``, at a density
variation of 0.1 % (``variation``; Mach number about 0.006): at the rule's default 1 %
(Mach 0.02) the bubble's breathing rides on the rise velocity with an amplitude of about
2 % of it (docs/validation/rising_bubble.md), more than the benchmark's tolerance. The liquid starts hydrostatic, the bubble at the
liquid's pressure at its centre plus ``sigma / r``.
"""

from __future__ import annotations

import numpy as np

from hybrid.eos import sound_speeds
from hybrid.scene import (Box, Disc, Domain, Fluid, Initial, Inside, MeshSpec, Output,
                          Physics, Regions, Resolution, Scene, Time)
from hybrid.scenes.registry import scene

CASES = {1: dict(rho_g=100.0, mu_g=1.0, sigma=24.5), 2: dict(rho_g=1.0, mu_g=0.1, sigma=1.96)}
RHO_L, MU_L, G, R, CENTRE, HEIGHT = 1000.0, 10.0, 0.98, 0.25, (0.5, 0.5), 2.0
#: TP2D values of Hysing et al. (2009), Tables 2 and 4
REFERENCE = {
    1: {"circularity_min": 0.9013, "t_circularity_min": 1.9041, "rise_velocity_max": 0.2417,
        "t_rise_velocity_max": 0.9213, "centroid_y_final": 1.0813},
    2: {"rise_velocity_max": 0.2524, "t_rise_velocity_max": 0.7332,
        "rise_velocity_second": 0.2434, "t_rise_velocity_second": 2.0705,
        "centroid_y_final": 1.1380},
}
MODES = ("vof", "sph")


@scene("rising_bubble")
def rising_bubble(case: int = 1, mode: str = "vof", resolution: int = 40, t_end: float = 3.0,
                  gamma: float = 7.0, series_dt: float = 0.02, output_dt: float = 0.5,
                  variation: float = 0.001) -> Scene:
    """Hysing et al. (2009) rising bubble, case 1|2, mode vof|sph; resolution: cells or
    particle spacings per unit length (their h = 1/resolution); variation: the density
    variation of the speed-of-sound rule (the Mach number is about 0.2 sqrt(variation))."""
    from hybrid.errors import ConfigError

    if case not in CASES:
        raise ConfigError(f"case = {case!r} is not allowed: one of {tuple(CASES)}")
    if mode not in MODES:
        raise ConfigError(f"mode = {mode!r} is not allowed: one of {MODES}")
    if not isinstance(resolution, (int, np.integer)) or resolution < 8 or resolution % 4:
        raise ConfigError(f"resolution = {resolution!r} is not allowed: a multiple of 4, "
                          ">= 8 (cells per unit length)")
    q = CASES[case]
    sigma, rho_g = q["sigma"], q["rho_g"]
    if not (0 < variation <= 0.1):
        raise ConfigError(f"variation = {variation!r} is not allowed: in (0, 0.1]")
    c_l, c_g = sound_speeds([RHO_L, rho_g], 0.25, HEIGHT, gravity=G, sigma=sigma,
                            curvature_length=R, variation=variation)
    fluids = (Fluid("liquid", RHO_L, c_l, gamma, MU_L), Fluid("gas", rho_g, c_g, gamma, q["mu_g"]))
    drop = Disc(CENTRE, R)
    p_centre = RHO_L * G * (HEIGHT - CENTRE[1])

    def velocity(x: np.ndarray) -> np.ndarray:
        return np.zeros_like(x)

    def pressure(x: np.ndarray) -> np.ndarray:
        return np.where(drop.signed_distance(x) < 0.0, p_centre + sigma / R,
                        RHO_L * G * (HEIGHT - x[:, 1]))

    dx = 1.0 / resolution
    if mode == "vof":
        regions = Regions(mesh=MeshSpec("rectangle", {"x1": 1.0, "y1": HEIGHT, "nx": resolution,
                                                      "ny": int(HEIGHT * resolution)}),
                          boundaries={"left": "slip", "right": "slip", "bottom": "wall",
                                      "top": "wall"})
    else:  # the same sides: slip walls left and right, no-slip bottom and top
        regions = Regions(sph=Box((0.0, 0.0), (1.0, HEIGHT)),
                          boundaries={"left": "slip", "right": "slip", "bottom": "wall",
                                      "top": "wall"})
    return Scene(
        name="rising_bubble",
        domain=Domain((0.0, 0.0), (1.0, HEIGHT), (False, False)),
        fluids=fluids,
        initial=Initial(fluid=Inside(drop, "gas", "liquid"), velocity=velocity,
                        pressure=pressure),
        regions=regions,
        resolution=Resolution(dx=dx, cell_over_h=1.0 / Resolution.h_over_dx),
        time=Time(t_end=t_end),
        physics=Physics(gravity=(0.0, -G), surface_tension=sigma),
        output=Output(every=output_dt, series_every=series_dt),
        analysis=("bubble",),
    )

r"""A static droplet (Laplace's law): a liquid disc at rest in a gas, in a walled box.

The box is ``[0, 1]^2`` with no-slip walls; the droplet of diameter ``D = 0.4`` sits at
the centre. Surface tension ``sigma = 1``, liquid density 1, gas density
``1 / density_ratio``; the liquid viscosity follows the Laplace number
``La = sigma rho_l D / mu_l^2`` (Popinet, J. Comput. Phys. 228 (2009) 5838, sec. 5.1)
and the gas has the liquid's kinematic viscosity. At equilibrium the pressure jumps by
``sigma / R`` across the interface and the fluid is at rest; what a method leaves is
the spurious current, measured as the capillary number ``max|u| mu_l / sigma``.

The speeds of sound follow :func:`hybrid.eos.sound_speeds` with the capillary
velocity ``sqrt(sigma / (rho_l D))`` and the Laplace pressure ``sigma / R``. The
liquid starts at the Laplace pressure (its density from the EOS there), so that the
droplet starts at its equilibrium size.

``square_droplet``: the same fluids with a square of liquid (side 0.4, turned by 30°
to the grid) at rest and
uniform pressure; surface tension pulls it into a circle, whose circularity (the
``bubble`` analysis) tends to 1.
"""

from __future__ import annotations

import math

import numpy as np

from hybrid.eos import sound_speeds
from hybrid.scene import (Box, Disc, Domain, Fluid, Initial, Inside, MeshSpec, Polygon, Output, Physics, Regions,
                          Resolution, Scene, Time)
from hybrid.scenes.registry import scene

#: the box side, the droplet's diameter and centre
L = 1.0
D = 0.4
CENTRE = (0.5, 0.5)
MODES = ("vof", "sph", "coupled")
#: coupled: the SPH hole's half-height and width, about the droplet's centre line x = 0.5
#: (rounded to whole cells); the droplet straddles the hole's left side
HOLE = 0.375
#: the square droplet's side (the area of the static droplet's disc would be pi D^2 / 4)
SIDE = 0.4
#: the square's angle to the grid (degrees)
ANGLE = 30.0


@scene("static_droplet")
def static_droplet(mode: str = "vof", resolution: int = 32, density_ratio: float = 1.0,
                   la: float = 12000.0, sigma: float = 1.0, t_end: float = 1.0,
                   gamma: float = 7.0, cell: str = "quad", series_dt: float = 0.05,
                   output_dt: float = 0.0) -> Scene:
    """Static droplet (Laplace's law, spurious currents), mode vof|sph|coupled;
    resolution: cells or particle spacings across the diameter D = 0.4 (even). Coupled:
    the SPH fills the hole ``[0.5, 0.5 + W] x [0.5 - W, 0.5 + W]`` (``W`` about
    :data:`HOLE`, whole cells of ``3 dx``) of a triangle mesh (:mod:`meshes.box_hole`),
    so the droplet straddles the coupled boundary ``x = 0.5``; the spacing is rounded to
    ``L / n`` with ``n`` a multiple of 6 (the hole's sides on cell lines)."""
    from hybrid.errors import ConfigError

    if mode not in MODES:
        raise ConfigError(f"mode = {mode!r} is not allowed: one of {MODES}")
    if not isinstance(resolution, (int, np.integer)) or resolution < 8 or resolution % 2:
        raise ConfigError(f"resolution = {resolution!r} is not allowed: an even integer "
                          f">= 8 (cells or spacings across D = {D})")
    if not (density_ratio >= 1.0):
        raise ConfigError(f"density_ratio = {density_ratio!r} is not allowed: >= 1 "
                          "(liquid over gas)")
    if not (la > 0):
        raise ConfigError(f"la = {la!r} is not allowed: a Laplace number > 0")
    n = int(round(resolution * L / D))
    if mode == "coupled":
        n = 6 * max(1, int(round(resolution * L / D / 6)))
    dx = L / n
    rho_l, rho_g = 1.0, 1.0 / density_ratio
    mu_l = math.sqrt(sigma * rho_l * D / la) if sigma > 0 else 0.0
    mu_g = mu_l / density_ratio
    r = 0.5 * D
    jump = sigma / r
    u_sigma = math.sqrt(sigma / (rho_l * D)) if sigma > 0 else 1.0
    c_l, c_g = sound_speeds([rho_l, rho_g], u_sigma, D, sigma=sigma, curvature_length=r)
    fluids = (Fluid("liquid", rho_l, c_l, gamma, mu_l), Fluid("gas", rho_g, c_g, gamma, mu_g))

    drop = Disc(CENTRE, r)
    fluid = Inside(drop, "liquid", "gas")

    def inside(x: np.ndarray) -> np.ndarray:
        return drop.signed_distance(x) < 0.0

    def velocity(x: np.ndarray) -> np.ndarray:
        return np.zeros_like(x)

    def pressure(x: np.ndarray) -> np.ndarray:
        return np.where(inside(x), jump, 0.0)

    walls = {"left": "wall", "right": "wall", "bottom": "wall", "top": "wall"}
    # the VoF-only mesh's cells are the particle spacing; coupled, the default 3 dx
    resolution = (Resolution(dx=dx) if mode == "coupled"
                  else Resolution(dx=dx, cell_over_h=1.0 / Resolution.h_over_dx))
    if mode == "vof":
        regions = Regions(mesh=MeshSpec("unit_square", {"n": n, "cell": cell}),
                          boundaries=walls)
    elif mode == "sph":
        regions = Regions(sph=Box((0.0, 0.0), (L, L)))
    else:
        size = resolution.cell
        w = size * round(HOLE / size)
        mesh = MeshSpec("box_hole", {"hole": ((0.5, 0.5 - w), (0.5 + w, 0.5 + w)),
                                     "size": size})
        regions = Regions(sph=Polygon.from_mesh(mesh, ("coupled",)), mesh=mesh,
                          coupled="coupled", boundaries={**walls, "coupled": "coupled"})
    return Scene(
        name="static_droplet",
        domain=Domain((0.0, 0.0), (L, L), (False, False)),
        fluids=fluids,
        initial=Initial(fluid=fluid, velocity=velocity, pressure=pressure),
        regions=regions,
        resolution=resolution,
        time=Time(t_end=t_end),
        physics=Physics(surface_tension=sigma),
        output=Output(every=output_dt, series_every=series_dt),
        analysis=("laplace",),
    )


@scene("square_droplet")
def square_droplet(mode: str = "vof", resolution: int = 32, density_ratio: float = 1.0,
                   la: float = 1200.0, sigma: float = 1.0, t_end: float = 3.0,
                   gamma: float = 7.0, series_dt: float = 0.05, output_dt: float = 0.0) -> Scene:
    """Square droplet relaxing to a circle (circularity), mode vof|sph; resolution: cells
    or particle spacings across the side 0.4 (even)."""
    base = static_droplet(mode=mode, resolution=resolution, density_ratio=density_ratio,
                          la=la, sigma=sigma, t_end=t_end, gamma=gamma, series_dt=series_dt,
                          output_dt=output_dt)
    # turned by ANGLE: a square on the grid lines has only pure cells, no interface
    # cells for a curvature, and stays a square in the VoF (docs/method/vof.md)
    a = np.radians(ANGLE)
    corners = [(CENTRE[0] + 0.5 * SIDE * (np.cos(a + k * np.pi / 2) - np.sin(a + k * np.pi / 2)),
                CENTRE[1] + 0.5 * SIDE * (np.sin(a + k * np.pi / 2) + np.cos(a + k * np.pi / 2)))
               for k in range(4)]
    square = Polygon(tuple((float(x), float(y)) for x, y in corners))

    def velocity(x: np.ndarray) -> np.ndarray:
        return np.zeros_like(x)

    return base.replace(name="square_droplet",
                        initial=Initial(fluid=Inside(square, "liquid", "gas"),
                                        velocity=velocity),
                        analysis=("bubble",))

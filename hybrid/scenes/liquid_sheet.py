r"""A planar liquid sheet atomizing in a gas co-flow: the showcase of the coupling.

The channel ``[0, 2] x [0, 1]`` is periodic in ``y`` and open at both ends
(:mod:`meshes.channel_band`): a liquid sheet of thickness ``2 h`` (``h = 0.05``) enters
through the inlet at ``x = 0`` with speed ``U_l = 1`` between two gas streams of
``U_g = 2.5``; the outlet at ``x = 2`` holds the pressure at 0. The sheet's centre line
is a sinuous wave carried by the liquid,

.. math::

    y_c(x, t) = \tfrac12 + a \sin\big(2\pi f (t - x / U_l)\big) ,

``a = h/2``, ``f = 4`` (wavelength ``U_l / f = 0.25``), and the liquid's speed pulses
with the same phase, ``U_l (1 + e sin(2 pi f (t - x / U_l)))`` with ``e = 1/2``: the
inlet flaps and pulses, and at ``t = 0`` the sheet in the channel already has the
wave's shape and speed. Where a fast part of the sheet runs into a slow one it
gathers into a bulge, behind it the sheet is stretched thin, and the gas (relative
speed ``Delta U = U_g - U_l``, Weber number ``rho_g Delta U^2 2h / sigma = 22.5``) tears
the thinned parts; surface tension pulls what breaks off into drops. The sinuous wave
alone grows slowly here: for a thin sheet (Squire, Br. J. Appl. Phys. 4 (1953) 167)
:math:`\omega^2 = (\rho_g \Delta U^2 k - \sigma k^2) / (\rho_l h)`, about 3 per unit
time at ``k = 2 pi f / U_l``, and without the pulsation the SPH band's sheet stayed
whole to ``t = 0.6`` (measured at ``dx = 1/48`` and ``mu_liquid = 1e-4``).

Modes (``mode``):

* ``coupled``: the SPH band ``[0.25, 1.25] x [0, 1]`` where the sheet breaks up, VoF
  upstream (the inlet) and downstream (the outlet), cells of ``3 dx``;
* ``vof``: the VoF on the whole channel at the same cells;
* ``sph``: SPH on the whole channel, the inlet and the outlet permeable boundaries of
  :mod:`hybrid.coupling.open_boundary`.

The speeds of sound follow :func:`hybrid.eos.sound_speeds` with the largest relative
speed ``U_g - U_l (1 - e)`` and the Laplace pressure of the sheet's half-thickness. The
SPH pressure term is the symmetric one with TIC (``Physics.sph_pressure = "symmetric"``), not the
Hu–Adams term that surface tension selects by default: in a coupled sheet of density
ratio 100 the Hu–Adams term let liquid particles at the coupled boundary fall below half
their reference density (t = 0.41), the symmetric one ran the same case to t = 1
(``docs/method/coupling.md``). The liquid's viscosity ``mu_liquid = 1e-3`` (Reynolds
number ``U_l 2h / nu_l = 100``; the gas has ten times its kinematic viscosity) is what
the SPH holds: at ``1e-4`` (``Re = 1000``) the SPH's velocities at the torn sheet grow
to ten times the gas's between ``t = 0.45`` and ``0.7`` until a liquid particle falls
below half its reference density, in the SPH-only run as in the coupled one; at
``1e-3`` the SPH-only run went to ``t = 0.8`` with speeds below 3.6, and the coupled
one to ``t = 0.8`` too (``docs/method/coupling.md``). The defaults: ``dx = 1/48``, to
``t = 0.8``.
"""

from __future__ import annotations

import math

import numpy as np

from hybrid.eos import sound_speeds
from hybrid.scene import (Box, Domain, Fluid, Initial, Inlet, MeshSpec, Outlet, Output,
                          Physics, Regions, Resolution, Scene, Time)
from hybrid.scenes.registry import scene

#: the channel, the SPH band of a coupled run and the sheet's half-thickness
LENGTH, WIDTH = 2.0, 1.0
BAND = (0.25, 1.25)
HALF = 0.05
#: liquid and gas speeds at the inlet
U_LIQUID, U_GAS = 1.0, 2.5
MODES = ("coupled", "vof", "sph")
#: the sinuous wave: amplitude over the half-thickness, frequency
FLAP, FREQUENCY = 0.5, 4.0
#: the liquid speed's relative pulsation at the same frequency
PULSE = 0.5


def phase(x: np.ndarray, t: float) -> np.ndarray:
    """The wave's phase ``2 pi f (t - x / U_l)`` at the points ``x`` (n, 2)."""
    return 2.0 * math.pi * FREQUENCY * (t - x[:, 0] / U_LIQUID)


def centre(x: np.ndarray, t: float, flap: float = FLAP) -> np.ndarray:
    """The sheet's centre line ``y_c(x, t)`` at the points ``x`` (n, 2), amplitude
    ``flap h``."""
    return 0.5 * WIDTH + flap * HALF * np.sin(phase(x, t))


def inlet_fraction(x: np.ndarray, t: float, size: float, flap: float = FLAP) -> np.ndarray:
    """Liquid fraction through faces (or in rows) of height ``size`` centred at ``x``: the
    share of ``[y - size/2, y + size/2]`` within ``h`` of the centre line (a sheet
    thinner than a face still enters)."""
    y, c = x[:, 1], centre(x, t, flap)
    lo = np.maximum(y - 0.5 * size, c - HALF)
    hi = np.minimum(y + 0.5 * size, c + HALF)
    return np.clip((hi - lo) / size, 0.0, 1.0)


def liquid_speed(x: np.ndarray, t: float, pulse: float = 0.0) -> np.ndarray:
    """The liquid's speed ``U_l (1 + e sin(2 pi f (t - x / U_l)))``, pulsing by ``e``
    with the wave's frequency."""
    return U_LIQUID * (1.0 + pulse * np.sin(phase(x, t)))


def inlet_velocity(x: np.ndarray, t: float, size: float, flap: float = FLAP,
                   u_gas: float = U_GAS, pulse: float = 0.0) -> np.ndarray:
    """Inlet velocity ``f U_l + (1 - f) U_g`` with ``f`` the liquid fraction entering and
    ``U_l`` the pulsing liquid speed, no transverse part."""
    f = inlet_fraction(x, t, size, flap)
    return np.column_stack([f * liquid_speed(x, t, pulse) + (1.0 - f) * u_gas,
                            np.zeros(len(x))])


def inlet(size: float, flap: float = FLAP, u_gas: float = U_GAS, pulse: float = 0.0) -> Inlet:
    """The inlet for faces (VoF) or particle rows (SPH) of height ``size``."""
    return Inlet(lambda x, t=0.0: inlet_velocity(x, t, size, flap, u_gas, pulse),
                 lambda x, t=0.0: inlet_fraction(x, t, size, flap))


@scene("liquid_sheet")
def liquid_sheet(mode: str = "coupled", resolution: int = 48, density_ratio: float = 100.0,
                 sigma: float = 1e-4, mu_liquid: float = 1e-3, gas_speed: float = U_GAS,
                 flap: float = FLAP, pulse: float = PULSE, t_end: float = 0.8,
                 output_dt: float = 0.1, series_dt: float = 0.01) -> Scene:
    """A liquid sheet from an inlet breaking up in a gas co-flow, mode coupled|vof|sph;
    resolution: particles per unit length (``dx = 1 / resolution``, a multiple of 12;
    VoF cells ``3 dx``)."""
    from hybrid.errors import ConfigError

    if mode not in MODES:
        raise ConfigError(f"mode = {mode!r} is not allowed: one of {MODES}")
    if not isinstance(resolution, (int, np.integer)) or resolution < 24 or resolution % 12:
        raise ConfigError(f"resolution = {resolution!r} is not allowed: a multiple of 12, "
                          ">= 24 (particles per unit length; the band's edges on cells)")
    if not (density_ratio >= 1.0):
        raise ConfigError(f"density_ratio = {density_ratio!r} is not allowed: >= 1 "
                          "(liquid over gas)")
    dx = 1.0 / resolution
    rho_l, rho_g = 1.0, 1.0 / density_ratio
    # the gas has ten times the liquid's kinematic viscosity (air against water: 15)
    mu_gas = 10.0 * mu_liquid / density_ratio
    if not (gas_speed > U_LIQUID):
        raise ConfigError(f"gas_speed = {gas_speed!r} is not allowed: > {U_LIQUID} (the "
                          "liquid's; the gas shear drives the breakup)")
    if not (0.0 <= flap < 0.5 * WIDTH / HALF - 1.0):
        raise ConfigError(f"flap = {flap!r} is not allowed: >= 0 and below "
                          f"{0.5 * WIDTH / HALF - 1.0:g} (the wave's amplitude over h)")
    if not (0.0 <= pulse < 1.0):
        raise ConfigError(f"pulse = {pulse!r} is not allowed: in [0, 1) (the liquid speed's "
                          "relative pulsation)")
    c_l, c_g = sound_speeds([rho_l, rho_g], gas_speed - U_LIQUID * (1.0 - pulse), 2 * HALF,
                            sigma=sigma, curvature_length=HALF)
    fluids = (Fluid("liquid", rho_l, c_l, 7.0, mu_liquid), Fluid("gas", rho_g, c_g, 1.4, mu_gas))

    def fluid(x: np.ndarray) -> np.ndarray:
        return np.where(np.abs(x[:, 1] - centre(x, 0.0, flap)) < HALF, "liquid", "gas")

    # the initial velocity is the inlet's formula at t = 0, averaged over a cell of the
    # VoF-only mesh and taken at the point for particles
    size = 3 * dx if mode == "vof" else dx

    def velocity(x: np.ndarray) -> np.ndarray:
        return inlet_velocity(x, 0.0, size, flap, gas_speed, pulse)

    outlet = Outlet(0.0)
    resolution_ = Resolution(dx=dx)
    params = {"L": LENGTH, "W": WIDTH, "dx": dx, "cell_over_dx": 3}
    if mode == "coupled":
        mesh = MeshSpec("channel_band", {**params, "band": BAND})
        regions = Regions(sph=Box((BAND[0], 0.0), (BAND[1], WIDTH)), mesh=mesh,
                          coupled="coupled",
                          boundaries={"left": inlet(3 * dx, flap, gas_speed, pulse),
                                      "right": outlet, "bottom": "periodic",
                                      "top": "periodic", "coupled": "coupled"})
    elif mode == "vof":
        mesh = MeshSpec("channel_band", {**params, "band": None})
        regions = Regions(mesh=mesh,
                          boundaries={"left": inlet(3 * dx, flap, gas_speed, pulse),
                                      "right": outlet, "bottom": "periodic",
                                      "top": "periodic"})
    else:
        regions = Regions(sph=Box((0.0, 0.0), (LENGTH, WIDTH)),
                          boundaries={"left": inlet(dx, flap, gas_speed, pulse),
                                      "right": outlet})
    return Scene(
        name="liquid_sheet",
        domain=Domain((0.0, 0.0), (LENGTH, WIDTH), (False, True)),
        fluids=fluids,
        initial=Initial(fluid=fluid, velocity=velocity),
        regions=regions,
        resolution=resolution_,
        time=Time(t_end=t_end),
        physics=Physics(surface_tension=sigma, sph_pressure="symmetric"),
        output=Output(every=output_dt, series_every=series_dt),
        analysis=("sheet",),
    )

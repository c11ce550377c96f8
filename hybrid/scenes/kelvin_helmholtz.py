"""The seed's Kelvin–Helmholtz benchmark (section IV), as VoF-only, SPH-only or coupled.

Periodic box ``x in [0, L]``, ``y in [-L, L]``; fluid ``inner`` in ``|y| < L/2``, fluid
``outer`` elsewhere; shear layer

    u_x = U [tanh((y + L/2)/a) - tanh((y - L/2)/a) - 1],
    u_y = A sin(2 pi x / L) [exp(-(y + L/2)^2/s^2) + exp(-(y - L/2)^2/s^2)],

with ``a = 0.05 L``, ``A = 0.01 U``, ``s = 0.2 L``, ``Re = rho 2U L / mu = 1e4`` and
``Ma = U / c = 0.1`` (Lecoanet et al. 2016 as adapted by the seed). The coupled case puts
the SPH band at ``y in [L/4, 3L/4]`` (the upper interface; ``band_half_width`` widens it)
and VoF cells of
``Δx = cell_over_dx dx`` everywhere else (the seed: ``Δx = H = 3 dx``); the VoF-only case
uses the same cells.
"""

from __future__ import annotations

import math

from functools import lru_cache

import numpy as np

from hybrid.scene import (Box, Domain, Fluid, Initial, MeshSpec, Output, Physics, Regions,
                          Resolution, Scene, Time, substeps_value)
from hybrid.scenes.registry import scene

L = 1.0
U = 1.0
A_SHEAR = 0.05
A_SEED = 0.01
S_SEED = 0.2
MODES = ("coupled", "sph", "vof")


def kh_velocity(x: np.ndarray) -> np.ndarray:
    """The seed's shear layer with the seeded ``k = 2 pi / L`` mode."""
    y = x[:, 1]
    ux = U * (np.tanh((y + 0.5 * L) / (A_SHEAR * L)) - np.tanh((y - 0.5 * L) / (A_SHEAR * L)) - 1.0)
    uy = (A_SEED * U * np.sin(2.0 * np.pi * x[:, 0] / L)
          * (np.exp(-((y + 0.5 * L) ** 2) / (S_SEED * L) ** 2)
             + np.exp(-((y - 0.5 * L) ** 2) / (S_SEED * L) ** 2)))
    return np.column_stack([ux, uy])


def _seed_profile(y: np.ndarray) -> np.ndarray:
    """``g(y)`` of the seeded ``u_y = A sin(k x) g(y)``: the two Gaussians."""
    return (np.exp(-((y + 0.5 * L) ** 2) / (S_SEED * L) ** 2)
            + np.exp(-((y - 0.5 * L) ** 2) / (S_SEED * L) ** 2))


@lru_cache(maxsize=1)
def _solenoidal_profiles(n: int = 1 << 14) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(y, g_v, h)`` on a fine periodic grid of ``[-L, L)`` (see :func:`kh_velocity_solenoidal`)."""
    y = -L + 2.0 * L * np.arange(n) / n
    q = 2.0 * np.pi * np.fft.fftfreq(n, d=2.0 * L / n)
    k = 2.0 * np.pi / L
    g_hat = np.fft.fft(_seed_profile(y))
    g_v = np.fft.ifft(k * k / (k * k + q * q) * g_hat).real
    h = np.fft.ifft(1j * q * k / (k * k + q * q) * g_hat).real
    return y, g_v, h


def kh_velocity_solenoidal(x: np.ndarray) -> np.ndarray:
    r"""The seed's field projected onto divergence-free fields (Leray projection).

    The shear layer is divergence-free already; the seeded mode
    :math:`u_y = A \sin(kx)\, g(y)` is not. Its projection keeps the vorticity and reads

    .. math::

        u_x = U_0(y) + A \cos(kx)\, h(y),\quad u_y = A \sin(kx)\, g_v(y),\qquad
        \hat g_v = \frac{k^2}{k^2 + q^2}\hat g,\quad
        \hat h = \frac{i q k}{k^2 + q^2}\hat g

    (``q`` the wavenumber in ``y`` on the period ``2L``; ``h = g_v'/k`` makes
    :math:`\nabla\cdot\vec u = 0`). ``g_v`` and ``h`` come from a 16384-point FFT and
    are interpolated linearly (error below 1e-7 of ``A``). This is the initial state
    of the incompressible reference (``workflows/kh_reference.py``); the seed's field
    differs from it by an irrotational part that a compressible run sheds as sound.
    """
    y0, g_v, h = _solenoidal_profiles()
    y = x[:, 1]
    yy = (y + L) % (2.0 * L) - L
    period = 2.0 * L
    yg = np.concatenate([y0, [y0[0] + period]])
    gv = np.interp(yy, yg, np.concatenate([g_v, g_v[:1]]))
    hh = np.interp(yy, yg, np.concatenate([h, h[:1]]))
    kx = 2.0 * np.pi * x[:, 0] / L
    ux = (U * (np.tanh((y + 0.5 * L) / (A_SHEAR * L)) - np.tanh((y - 0.5 * L) / (A_SHEAR * L)) - 1.0)
          + A_SEED * U * np.cos(kx) * hh)
    uy = A_SEED * U * np.sin(kx) * gv
    return np.column_stack([ux, uy])


def kh_fluid(x: np.ndarray) -> np.ndarray:
    """``inner`` in ``|y| < L/2``, ``outer`` elsewhere."""
    return np.where(np.abs(x[:, 1]) < 0.5 * L, "inner", "outer")


#: the initial velocity fields a scene may start from
INITIAL = {"seed": kh_velocity, "solenoidal": kh_velocity_solenoidal}


@scene("kelvin_helmholtz")
def kelvin_helmholtz(mode: str = "coupled", resolution: int = 120, density_ratio: float = 1.0,
                     t_end: float = 4.0, re: float = 1e4, ma: float = 0.1,
                     gamma: float = 7.0, kernel: str = "quintic", cfl: float = 0.25,
                     courant: float = 0.5, disorder: float = 0.0, series_dt: float = 0.05,
                     output_dt: float = 1.0, initial: str = "seed",
                     substeps: str = "auto", ghost_time: str = "extrapolate",
                     cell_over_dx: int = 3, band_half_width: float = 0.25) -> Scene:
    """Seed's Kelvin–Helmholtz benchmark (Re=1e4, Ma=0.1), mode coupled|sph|vof;
    initial seed|solenoidal (the seed's field or its divergence-free projection);
    substeps auto|K (coupled: SPH steps per VoF step, ``Time.substeps``); ghost_time
    extrapolate|lag (``Time.ghost_time``); cell_over_dx: VoF cell Δx / dx (seed 3);
    band_half_width: coupled SPH band ``y in L/2 ± w`` in units of L (the seed's 0.25;
    0.3 holds the roll-up's mixing zone to t = 4, docs/method/coupling.md)."""
    from hybrid.errors import ConfigError

    if mode not in MODES:
        raise ConfigError(f"mode = {mode!r} is not allowed: one of {MODES}")
    if initial not in INITIAL:
        raise ConfigError(f"initial = {initial!r} is not allowed: one of {tuple(INITIAL)}")
    if not isinstance(cell_over_dx, (int, np.integer)) or cell_over_dx <= 0:
        raise ConfigError(f"cell_over_dx = {cell_over_dx!r} is not allowed: a positive "
                          f"integer (VoF cells are cell_over_dx * dx; the seed's 3)")
    k = int(cell_over_dx)
    if resolution <= 0 or resolution % k:
        raise ConfigError(
            f"resolution = {resolution!r} is not allowed: L/dx must be a positive multiple "
            f"of cell_over_dx = {k} (VoF cells are {k} dx)")
    w = float(band_half_width)
    if not 0.0 < w < 0.5:
        raise ConfigError(f"band_half_width = {band_half_width!r} is not allowed: the SPH band "
                          f"y in L/2 ± w needs 0 < w < 0.5 (units of L; the seed's 0.25)")
    b0, b1 = round(0.5 - w, 12), round(0.5 + w, 12)  # 0.2, not 0.19999999999999998
    edge_cells = b0 * resolution / k
    if mode == "coupled" and abs(edge_cells - round(edge_cells)) > 1e-9:
        raise ConfigError(
            f"resolution = {resolution!r} is not allowed in mode 'coupled' with "
            f"band_half_width = {w!r}: (1/2 - w) L/dx must be a multiple of cell_over_dx = "
            f"{k}, so that the VoF cells ({k} dx) tile the bands between the coupled "
            f"boundaries at y = {b0:g} L, {b1:g} L and y = -L")
    dx = L / resolution
    # the speed-of-sound rule (hybrid.eos.sound_speeds) with the variation ma^2: the
    # densest fluid has c = U / ma, a lighter one sqrt(rho_max / rho) times that, so
    # that both follow the same dynamic pressure rho_max U^2 (the seed's one c at ratio 1)
    c = U / ma
    rho_max = max(1.0, density_ratio)
    nu = 2.0 * U * L / re
    fluids = (Fluid("outer", 1.0, c * math.sqrt(rho_max / 1.0), gamma, 1.0 * nu),
              Fluid("inner", density_ratio, c * math.sqrt(rho_max / density_ratio), gamma,
                    density_ratio * nu))
    domain = Domain((0.0, -L), (L, L), (True, True))
    periodic = {"left": "periodic", "right": "periodic", "bottom": "periodic", "top": "periodic"}
    cells = resolution // k
    h_over_dx = Resolution.h_over_dx
    # the VoF cell Δx = cell_over_h H = k dx (default k = 3: cell_over_h = 1, the seed's)
    cell_over_h = 1.0 if (mode == "sph" or k == h_over_dx) else k / h_over_dx
    if mode == "sph":
        regions = Regions(sph=Box((0.0, -L), (L, L)))
    elif mode == "vof":
        regions = Regions(mesh=MeshSpec("periodic_box", {"L": L, "y0": -L, "y1": L, "nx": cells,
                                                         "ny": 2 * cells, "cell": "quad"}),
                          boundaries=periodic)
    else:
        regions = Regions(sph=Box((0.0, b0 * L), (L, b1 * L)),
                          mesh=MeshSpec("kh_coupled_strip", {"L": L, "dx": dx,
                                                             "cell_over_dx": k, "cell": "quad",
                                                             "band": (b0, b1)}),
                          coupled="coupled", boundaries={**periodic, "coupled": "coupled"})
    return Scene(
        name="kelvin_helmholtz",
        domain=domain,
        fluids=fluids,
        initial=Initial(fluid=kh_fluid, velocity=INITIAL[initial]),
        regions=regions,
        resolution=Resolution(dx=dx, kernel=kernel, disorder=disorder, cell_over_h=cell_over_h),
        time=Time(t_end=t_end, cfl=cfl, courant=courant, substeps=substeps_value(substeps),
                  ghost_time=ghost_time),
        physics=Physics(),
        output=Output(every=output_dt, series_every=series_dt),
        analysis=("kh_mode",),
    )

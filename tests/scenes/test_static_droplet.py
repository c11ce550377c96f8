"""The static droplet scene and the surface-tension checks of every scene: bad input
is refused with one line naming the field, and the speed-of-sound rule."""

import dataclasses
import math

import numpy as np
import pytest

from hybrid.eos import sound_speeds
from hybrid.errors import ConfigError
from hybrid.scene import (CAPILLARY_MIN_SHARE, COUPLED_CAPILLARY_MAX_RATIO, Fluid, Physics,
                          capillary_dt)
from hybrid.scenes import make


def droplet(**kw):
    return make("static_droplet", kw)


@pytest.mark.parametrize("mode", ["vof", "sph", "coupled"])
def test_the_droplet_validates_in_every_mode(mode):
    s = droplet(mode=mode).validate(check_mesh=False)
    assert s.physics.surface_tension == 1.0 and s.mode == mode


def test_the_coupled_droplet_straddles_the_hole_s_side_on_whole_cells():
    """The SPH hole is the mesh's (``Polygon.from_mesh``), its left side the droplet's
    centre line x = 0.5, its sides whole cells of 3 dx."""
    s = droplet(mode="coupled", resolution=38).validate()
    r = s.resolution
    assert r.dx == pytest.approx(1.0 / 96.0) and r.cell == pytest.approx(3.0 * r.dx)
    (lo, hi) = s.regions.sph.bounds()
    assert lo[0] == pytest.approx(0.5)
    for length in (hi[0] - lo[0], hi[1] - lo[1]):
        assert length / r.cell == pytest.approx(round(length / r.cell), abs=1e-9)
    assert lo[1] < 0.5 - 0.2 and hi[1] > 0.5 + 0.2 and hi[0] > 0.5 + 0.2


def test_coupled_surface_tension_above_its_density_ratio_is_refused():
    droplet(mode="coupled", density_ratio=COUPLED_CAPILLARY_MAX_RATIO).validate(check_mesh=False)
    with pytest.raises(ConfigError, match="coupled scene at density ratio 1000"):
        droplet(mode="coupled", density_ratio=1000.0).validate(check_mesh=False)
    droplet(mode="sph", density_ratio=1000.0).validate(check_mesh=False)


@pytest.mark.parametrize("sigma", [-1.0, math.nan, math.inf, "1"])
def test_a_bad_surface_tension_is_refused(sigma):
    s = droplet().replace(physics=Physics(surface_tension=sigma))
    with pytest.raises(ConfigError, match="physics.surface_tension"):
        s.validate(check_mesh=False)


def test_surface_tension_with_one_fluid_is_refused():
    s = droplet()
    s = s.replace(fluids=(s.fluids[0],), initial=dataclasses.replace(s.initial, fluid="liquid"))
    with pytest.raises(ConfigError, match="surface tension needs two fluids"):
        s.validate(check_mesh=False)


def test_a_capillary_step_below_its_share_of_t_end_is_refused():
    s = droplet()
    sigma = 2.0  # find the t_end whose share the capillary step falls below
    h = min(s.resolution.dx, s.resolution.cell)
    dt = capillary_dt(0.5 * (s.fluids[0].rho0 + s.fluids[1].rho0), h, sigma)
    ok = s.replace(physics=Physics(surface_tension=sigma),
                   time=dataclasses.replace(s.time, t_end=0.5 * dt / CAPILLARY_MIN_SHARE))
    ok.validate(check_mesh=False)
    bad = ok.replace(time=dataclasses.replace(s.time, t_end=2.0 * dt / CAPILLARY_MIN_SHARE))
    with pytest.raises(ConfigError, match="capillary step"):
        bad.validate(check_mesh=False)


def test_the_sound_speed_rule_keeps_each_phase_within_its_density_variation():
    """``Delta p / (rho c^2) = 1 %``: the liquid set by its capillary velocity, the gas
    by the same Laplace pressure on a thousandth of the density."""
    r, sigma = 0.2, 1.0
    c_l, c_g = sound_speeds([1.0, 1e-3], math.sqrt(sigma / 0.4), 0.4, sigma=sigma,
                            curvature_length=r)
    assert (sigma / r) / (1.0 * c_l**2) == pytest.approx(0.01)
    assert (sigma / r) / (1e-3 * c_g**2) == pytest.approx(0.01)
    # a flow without surface tension: Monaghan's 10 U
    assert sound_speeds([1.0], 2.0, 1.0) == [pytest.approx(20.0)]
    with pytest.raises(ValueError):
        sound_speeds([1.0], 0.0, 1.0)


def test_bad_droplet_keys_are_refused():
    for kw in ({"mode": "sideways"}, {"resolution": 33}, {"density_ratio": 0.5}, {"la": -1}):
        with pytest.raises(ConfigError):
            droplet(**kw)


def test_the_square_droplet_and_the_rising_bubble_validate():
    for name, kw in (("square_droplet", {}), ("rising_bubble", {"case": 2}),
                     ("rising_bubble", {"mode": "sph"})):
        s = make(name, kw).validate(check_mesh=False)
        assert s.physics.surface_tension > 0


def test_an_initial_pressure_below_the_cavitation_limit_is_refused():
    """The droplet's liquid at its Laplace pressure 5, the gas at 0: with the gas's sound
    speed so low that ``rho0 c^2 / gamma`` is below a negative start, it cavitates."""
    s = droplet()
    gas = dataclasses.replace(s.fluids[1], c=1.0)  # rho0 c^2 / gamma = 1/7
    low = dataclasses.replace(s.initial, pressure=lambda x: np.full(len(x), -1.0))
    bad = s.replace(fluids=(s.fluids[0], gas), initial=low)
    with pytest.raises(ConfigError, match="cavitation limit"):
        bad.validate(check_mesh=False)

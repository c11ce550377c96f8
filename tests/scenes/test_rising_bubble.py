"""The rising bubble scene: Hysing et al.'s parameters per case, a liquid column in
hydrostatic balance with the Laplace jump inside the bubble, a Mach number that keeps
compressibility below the benchmark's tolerance, and clear errors for bad input."""

import numpy as np
import pytest

from hybrid.errors import ConfigError
from hybrid.scenes import make


@pytest.mark.parametrize("case, rho_g, mu_g, sigma", [(1, 100.0, 1.0, 24.5), (2, 1.0, 0.1, 1.96)])
def test_the_cases_are_hysings(case, rho_g, mu_g, sigma):
    sc = make("rising_bubble", {"case": case}).validate()
    liquid, gas = sc.fluids
    assert (liquid.rho0, liquid.mu, gas.rho0, gas.mu) == (1000.0, 10.0, rho_g, mu_g)
    assert sc.physics.surface_tension == sigma
    assert tuple(sc.physics.gravity) == (0.0, -0.98)
    assert sc.domain.hi == (1.0, 2.0)
    # the initial pressure: hydrostatic in the liquid, plus sigma / r in the bubble
    x = np.array([[0.5, 0.5], [0.5, 1.5], [0.1, 0.1]])
    p = sc.initial.pressure(x)
    assert p[0] == pytest.approx(1000 * 0.98 * 1.5 + sigma / 0.25)
    assert p[1] == pytest.approx(1000 * 0.98 * 0.5)
    assert p[2] == pytest.approx(1000 * 0.98 * 1.9)


def test_the_speeds_of_sound_keep_the_mach_number_low():
    """Rise velocity ~0.25 against the slower phase's speed of sound: Mach ~0.2 sqrt(variation)
    (about 0.006 at the default 0.1 %), so compressibility is far below the 1-2 % tolerance."""
    for case in (1, 2):
        sc = make("rising_bubble", {"case": case})
        ma = 0.25 / min(f.c for f in sc.fluids)
        assert ma < 0.01


@pytest.mark.parametrize("key, value", [("case", 3), ("mode", "coupled"), ("resolution", 42),
                                        ("resolution", 4), ("variation", 0.0),
                                        ("variation", 0.5)])
def test_bad_input_is_refused_with_its_name(key, value):
    with pytest.raises(ConfigError, match=key):
        make("rising_bubble", {key: value})

"""The acoustic pulse: a simple wave (``u_y = p / (rho0 c)``) starting in the lower VoF
part, and the VoF-only variant on the same box."""

import numpy as np
import pytest

from hybrid.scenes.coupled_pulse import C, RHO0, coupled_pulse


def test_a_right_moving_simple_wave_in_the_vof_part():
    sc = coupled_pulse(resolution=60, amplitude=0.3, width=0.05, y0=-0.3)
    y = np.linspace(-1.0, 1.0, 401)
    x = np.column_stack([np.full_like(y, 0.4), y])
    p, u = sc.initial.pressure(x), sc.initial.velocity(x)
    np.testing.assert_allclose(u[:, 1], p / (RHO0 * C), rtol=1e-15)
    assert np.all(u[:, 0] == 0.0)
    assert y[np.argmax(p)] == pytest.approx(-0.3, abs=0.005) and p.max() == pytest.approx(0.3)
    # the pulse (to 1e-6 of its peak) lies below the SPH band y in [0.25, 0.75]
    assert np.all(p[y > sc.regions.sph.lo[1]] < 1e-6 * p.max())
    assert sc.mode == "coupled" and sc.regions.coupled == "coupled"


def test_the_vof_variant_has_no_sph_and_the_same_pulse():
    a = coupled_pulse(resolution=60)
    b = coupled_pulse(resolution=60, mode="vof")
    assert b.mode == "vof" and b.regions.sph is None
    x = np.column_stack([np.full(9, 0.5), np.linspace(-1, 1, 9)])
    assert np.array_equal(a.initial.pressure(x), b.initial.pressure(x))
    assert a.hash() != b.hash()

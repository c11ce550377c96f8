"""Eq. (3) with the cap: below it the formula, above it the direction kept and the
length ``umax``."""

import numpy as np
import pytest

from hybrid.sph.shifting import SHIFT_CAP, shift_velocity


def test_below_the_cap_the_formula():
    sx, sy = shift_velocity(0.2, -0.1, 1.0, 2.0, 0.5, 0.01, 10.0)
    assert (sx, sy) == pytest.approx((-0.5 * (0.2 + 0.01), -0.5 * (-0.1 + 0.02)))
    assert shift_velocity(0.0, 0.0, 0.0, 0.0, 0.5, 0.01, 1.0) == (0.0, 0.0)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_the_cap_keeps_the_direction(seed):
    rng = np.random.default_rng(seed)
    g, rf = rng.normal(size=2) * 50, rng.normal(size=2) * 50
    dx, dt = 0.01, 1e-3
    umax = SHIFT_CAP * dx / dt
    s = np.array(shift_velocity(*g, *rf, 0.5, 0.01, umax))
    free = -0.5 * (g + 0.01 * rf)
    assert np.linalg.norm(s) == pytest.approx(min(umax, np.linalg.norm(free)), rel=1e-14)
    assert np.linalg.norm(s) * dt <= SHIFT_CAP * dx * (1 + 1e-14)
    np.testing.assert_allclose(s / np.linalg.norm(s), free / np.linalg.norm(free), rtol=1e-13)

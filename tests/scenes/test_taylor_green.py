"""The Taylor–Green scene's initial fields: divergence-free velocity and the pressure of
the steady Euler balance ``grad p = -rho (u . grad) u``; bad parameters refused."""

import numpy as np
import pytest

from hybrid.errors import ConfigError
from hybrid.scenes.taylor_green import RHO0, taylor_green, tg_pressure, tg_velocity


def _d(f, x, axis, h=1e-6):
    e = np.zeros(2)
    e[axis] = h
    return (f(x + e) - f(x - e)) / (2 * h)


def test_divergence_free_and_in_euler_balance():
    x = np.random.default_rng(0).uniform(0, 1, (60, 2))
    u = tg_velocity(x)
    div = _d(tg_velocity, x, 0)[:, 0] + _d(tg_velocity, x, 1)[:, 1]
    assert np.max(np.abs(div)) < 1e-8
    conv = u[:, :1] * _d(tg_velocity, x, 0) + u[:, 1:] * _d(tg_velocity, x, 1)
    grad_p = np.column_stack([_d(tg_pressure, x, 0), _d(tg_pressure, x, 1)])
    np.testing.assert_allclose(grad_p, -RHO0 * conv, atol=1e-7)


@pytest.mark.parametrize("kw, key", [({"nx": 5}, "nx"), ({"re": 0.0}, "re"),
                                     ({"ma": -1.0}, "ma")])
def test_bad_parameters_are_refused(kw, key):
    with pytest.raises(ConfigError, match=key):
        taylor_green(**kw)


def test_viscosity_and_sound_speed_from_re_and_ma():
    f = taylor_green(re=250.0, ma=0.05).fluids[0]
    assert f.mu == pytest.approx(RHO0 / 250.0) and f.c == pytest.approx(20.0)

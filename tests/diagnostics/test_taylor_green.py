"""Taylor–Green decay: the fit is exact for an exponential, and the analysis of the
exact decaying field reports zero errors."""

from types import SimpleNamespace

import numpy as np
import pytest

from samples import FakeSolver, grid_points
from hybrid.diagnostics.taylor_green import TGDecay, decay_rate, exact_speed, tg_mode


def test_decay_rate_of_an_exponential_is_exact():
    t = np.linspace(0.0, 2.0, 9)
    assert decay_rate(t, 3.0 * np.exp(-0.7 * t)) == pytest.approx(0.7, rel=1e-13)


def test_exact_speed_is_the_modes_speed_times_the_decay():
    x, _ = grid_points(16)
    nu, t = 0.01, 0.3
    sp = np.hypot(*tg_mode(x).T) * np.exp(-2 * (2 * np.pi) ** 2 * nu * t)
    np.testing.assert_allclose(exact_speed(x, t, nu), sp, rtol=1e-14)
    # periodic on the unit box and divergence-free: zero mean velocity
    np.testing.assert_allclose(tg_mode(x).mean(axis=0), 0.0, atol=1e-14)


def test_the_exact_field_has_no_error():
    nu = 0.01
    scene = SimpleNamespace(fluids=(SimpleNamespace(mu=nu, rho0=1.0),),
                            domain=SimpleNamespace(size=(1.0, 1.0)))
    a = TGDecay(scene, None)
    assert a.rate_exact == pytest.approx(8 * np.pi ** 2 * nu)
    x, V = grid_points(24)
    series = {"t": [], "umax": [], "umode": []}
    for t in (0.0, 0.5, 1.0, 1.5):
        s = FakeSolver(x, u=tg_mode(x) * np.exp(-a.rate_exact * t), volume=V, t=t)
        row = a.record(s)
        series["t"].append(t)
        for k in ("umax", "umode"):
            series[k].append(row[k])
        assert row["umode"] == pytest.approx(np.exp(-a.rate_exact * t), rel=1e-13)
    out = a.finish(s, series)
    assert out["decay_rate_error"] < 1e-12 and out["decay_rate_mode_error"] < 1e-12
    assert out["l1_velocity_error"] < 1e-13
    # a field decaying 10 % too fast is seen as such
    s = FakeSolver(x, u=tg_mode(x) * np.exp(-1.1 * a.rate_exact * 1.5), volume=V, t=1.5)
    assert a.finish(s, series)["l1_velocity_error"] == pytest.approx(
        1.0 - np.exp(-0.1 * a.rate_exact * 1.5), rel=1e-12)
    assert a.finish(s, {"t": [0.0]})["decay_rate"] is None

"""The two exceptions users see: bad input is a ValueError, a numerical failure says
where it happened."""

import math

import pytest

from hybrid.errors import ConfigError, SolverFailure


def test_config_error_is_a_value_error():
    with pytest.raises(ValueError, match="dx"):
        raise ConfigError("resolution.dx = -1 is not allowed: > 0")


def test_solver_failure_carries_step_and_time():
    e = SolverFailure("step 12, t = 0.3: NaN in rho", step=12, t=0.3)
    assert isinstance(e, RuntimeError) and e.step == 12 and e.t == 0.3
    assert str(e) == "step 12, t = 0.3: NaN in rho"
    d = SolverFailure("no place")
    assert d.step == -1 and math.isnan(d.t)

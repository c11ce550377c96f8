"""The hydrostatic column: the initial pressure is ``rho g (H - y)``, the fluid at rest
in a closed tank, the sound speed ten times the gravity wave speed."""

import numpy as np
import pytest

from hybrid.errors import ConfigError
from hybrid.scenes.hydrostatic import hydrostatic


def test_initial_state_is_at_rest_in_balance():
    sc = hydrostatic(nx=10, height=2.0, width=0.5, g=4.0)
    x = np.column_stack([np.full(5, 0.2), np.linspace(0.0, 2.0, 5)])
    p = sc.initial.pressure(x)
    rho0 = sc.fluids[0].rho0
    np.testing.assert_allclose(p, rho0 * 4.0 * (2.0 - x[:, 1]), rtol=1e-15)
    assert p[-1] == 0.0 and np.all(sc.initial.velocity(x) == 0.0)
    assert sc.physics.gravity == (0.0, -4.0) and sc.domain.periodic == (False, False)
    assert sc.resolution.dx == pytest.approx(0.05)
    assert sc.fluids[0].c == pytest.approx(10.0 * np.sqrt(4.0 * 2.0))


@pytest.mark.parametrize("kw", [{"nx": 3}, {"height": 0.0}, {"g": -1.0}])
def test_bad_parameters_are_refused(kw):
    with pytest.raises(ConfigError):
        hydrostatic(**kw)

import numpy as np
import pytest
from numba import njit

from hybrid import eos

FLUIDS = [(1.0, 10.0, 7.0), (1000.0, 50.0, 7.0), (2.0, 10.0, 1.0), (1.2, 30.0, 1.4)]


@pytest.mark.parametrize("rho0,c,gamma", FLUIDS)
@pytest.mark.parametrize("pb", [0.0, 3.5])
def test_round_trip(rho0, c, gamma, pb):
    rho = rho0 * np.linspace(0.8, 1.2, 101)
    back = eos.density(eos.pressure(rho, rho0, c, gamma, pb), rho0, c, gamma, pb)
    assert np.max(np.abs(back / rho - 1.0)) < 1e-12


@pytest.mark.parametrize("rho0,c,gamma", FLUIDS)
def test_sound_speed_at_rho0(rho0, c, gamma):
    assert eos.dp_drho(rho0, rho0, c, gamma) == pytest.approx(c * c, rel=1e-14)
    h = 1e-6 * rho0
    fd = (eos.pressure(rho0 + h, rho0, c, gamma) - eos.pressure(rho0 - h, rho0, c, gamma)) / (2 * h)
    assert fd == pytest.approx(c * c, rel=1e-7)
    assert eos.pressure(rho0, rho0, c, gamma) == 0.0
    assert eos.compressibility(rho0, rho0, c, gamma) == pytest.approx(1 / c**2, rel=1e-14)


@pytest.mark.parametrize("rho0,c,gamma", FLUIDS)
def test_monotone(rho0, c, gamma):
    rho = rho0 * np.linspace(0.5, 2.0, 1001)
    assert np.all(np.diff(eos.pressure(rho, rho0, c, gamma)) > 0)
    assert np.all(eos.dp_drho(rho, rho0, c, gamma) > 0)


def test_callable_from_njit():
    @njit
    def kernel(rho):
        out = np.empty_like(rho)
        for i in range(rho.size):
            out[i] = eos.pressure(rho[i], 1.0, 10.0, 7.0, 0.0)
        return out

    rho = np.linspace(0.9, 1.1, 11)
    assert np.allclose(kernel(rho), eos.pressure(rho, 1.0, 10.0, 7.0, 0.0), rtol=1e-15, atol=0)


def test_eos_table_of_fluids_holds_their_constants_in_order():
    from types import SimpleNamespace

    from hybrid.eos import EosTable

    fl = [SimpleNamespace(rho0=1000.0, c=40.0, gamma=7.0), SimpleNamespace(rho0=1, c=1260, gamma=1.4)]
    t = EosTable.of(fl, 0.5)
    assert t.rho0.tolist() == [1000.0, 1.0] and t.c.tolist() == [40.0, 1260.0]
    assert t.gamma.tolist() == [7.0, 1.4] and t.p_b == 0.5 and t.rho0.dtype == float

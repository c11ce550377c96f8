"""The SPH-only channels with open sides: the Poiseuille scene starts from the exact
steady solution, the slug inlet alternates its fluids, the pulse runs toward the
outlet; bad sizes are refused."""

import numpy as np
import pytest

from hybrid.errors import ConfigError
from hybrid.scene import Inlet, Outlet
from hybrid.scenes import make
from hybrid.scenes.sph_channel import U, slugs


def test_poiseuille_starts_from_the_exact_steady_flow():
    sc = make("sph_poiseuille", {"height": 0.5, "mu": 0.05}).validate()
    h, mu = 0.5, 0.05
    y = np.linspace(0.0, h, 2001)
    x = np.column_stack([np.full_like(y, 0.3), y])
    u = sc.initial.velocity(x)
    assert np.allclose(u[[0, -1], 0], 0.0)                   # no slip
    assert np.trapz(u[:, 0], y) / h == pytest.approx(U, rel=1e-6)   # mean velocity U
    # the pressure gradient balances the viscous term: -dp/dx = mu d2u/dy2 = 12 mu U / h^2
    p = sc.initial.pressure(np.array([[0.2, 0.1], [0.7, 0.1]]))
    assert (p[0] - p[1]) / 0.5 == pytest.approx(12 * mu * U / h**2)
    assert sc.initial.pressure(np.array([[1.0, 0.2]]))[0] == pytest.approx(0.0)  # outlet
    b = sc.regions.boundaries
    assert isinstance(b["left"], Inlet) and isinstance(b["right"], Outlet)


def test_the_slugs_alternate_every_fifth_of_a_time_unit():
    x = np.zeros((3, 2))
    assert [slugs(x, t)[0] for t in (0.05, 0.25, 0.45, 0.65)] == [1.0, 0.0, 1.0, 0.0]
    sc = make("sph_slugs").validate()
    assert [f.name for f in sc.fluids] == ["a", "b"]
    assert sc.domain.periodic == (False, True)


def test_the_pulse_is_a_simple_wave_toward_the_outlet():
    sc = make("sph_pulse_out", {"amplitude": 0.5, "c": 10.0}).validate()
    x = np.array([[0.4, 0.1], [0.9, 0.1]])
    p, u = sc.initial.pressure(x), sc.initial.velocity(x)
    assert p[0] == pytest.approx(0.5) and p[1] < 1e-20
    assert u[0, 0] == pytest.approx(p[0] / (1.0 * 10.0))   # u = p / (rho c): runs to +x
    assert set(sc.regions.boundaries) == {"right"}


@pytest.mark.parametrize("name, key, value", [("sph_poiseuille", "resolution", 2),
                                              ("sph_poiseuille", "mu", -1.0),
                                              ("sph_slugs", "resolution", 0),
                                              ("sph_pulse_out", "c", 0.0)])
def test_bad_sizes_are_refused_with_their_name(name, key, value):
    with pytest.raises(ConfigError, match=key):
        make(name, {key: value}).validate()

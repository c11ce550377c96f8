"""Inlets and outlets of the VoF: what crosses them is counted, bad input is refused."""

import numpy as np
import pytest

from hybrid.errors import ConfigError
from hybrid.run import run
from hybrid.scene import (Box, Domain, Fluid, Initial, Inlet, MeshSpec, Outlet, Output,
                          Regions, Resolution, Scene, Time)


def slugs(x, t):
    """Alternating slugs of the two fluids, 0.2 long in time."""
    return np.full(len(x), 1.0 if (t % 0.4) < 0.2 else 0.0)


def channel(t_end: float, inlet=None, outlet=None, periodic=(False, False), **bounds):
    kinds = {"left": inlet or Inlet((1.0, 0.0), slugs), "right": outlet or Outlet(0.0),
             "bottom": "slip", "top": "slip", **bounds}
    return Scene(name="channel", domain=Domain((0.0, 0.0), (2.0, 1.0), periodic),
                 fluids=(Fluid("a", 1.0, 10.0, 7.0, 0.01), Fluid("b", 1.0, 10.0, 7.0, 0.01)),
                 initial=Initial("a", lambda x: np.tile([1.0, 0.0], (len(x), 1))),
                 regions=Regions(mesh=MeshSpec("periodic_box", {"L": 2.0, "y0": 0.0, "y1": 1.0,
                                                                 "nx": 32, "ny": 16}),
                                 boundaries=kinds),
                 resolution=Resolution(dx=1 / 48), time=Time(t_end=t_end),
                 output=Output(every=0.0))


def test_channel_with_inflow_and_outflow_balances_each_fluid(tmp_path):
    """2,000 steps of slugs through the channel: storage = inflow - outflow per fluid
    (measured: 2e-15 and 2e-14 relative)."""
    s = run(channel(62.5), out=tmp_path, quiet=True).summary
    assert s["stable"] and s["steps"] == 2000
    assert max(abs(v) for v in s["mass_drift"].values()) < 1e-12
    m = s["mass"]
    # both fluids came in and went out: half of the channel holds the second fluid
    assert 0.3 < m["final"]["b"] < 0.7 * 2.0 and m["inflow"]["a"] < 0 < m["inflow"]["b"]


@pytest.mark.parametrize("change, match", [
    ({"inlet": Inlet((1.0, 0.0), 1.5)}, "fraction"),
    ({"inlet": Inlet((1.0, 0.0), lambda x, t: 2.0 * x[:, 1])}, "fraction"),
    ({"inlet": Inlet(lambda x: x)}, "callables of"),
    ({"outlet": Outlet(-20.0)}, "cavitation limit"),
    ({"outlet": Outlet(0.0, backflow=-0.1)}, "backflow"),
    ({"periodic": (True, False), "bottom": "slip"}, "periodic side"),
])
def test_bad_open_boundaries_are_one_clear_error(change, match):
    with pytest.raises(ConfigError, match=match):
        channel(1.0, **change).validate()


def test_open_boundary_needs_a_mesh():
    sc = channel(1.0)
    sph = sc.replace(regions=Regions(sph=Box((0.0, 0.0), (2.0, 1.0)),
                                     boundaries={"left": Inlet((1.0, 0.0))}))
    with pytest.raises(ConfigError, match="VoF mesh"):
        sph.validate()

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest

from hybrid.errors import ConfigError
from hybrid.scene import (Box, Disc, Domain, Fluid, Initial, Output, PrescribedFlow, Regions,
                          Resolution, Scene, Time)


def still(x):
    return np.zeros_like(x)


def base(**changes):
    s = Scene(
        name="box",
        domain=Domain((0.0, 0.0), (1.0, 1.0), (True, True)),
        fluids=(Fluid("water", 1.0, 10.0, 7.0, 0.01),),
        initial=Initial(fluid="water", velocity=still),
        regions=Regions(sph=Box((0.0, 0.0), (1.0, 1.0))),
        resolution=Resolution(dx=0.05),
        time=Time(t_end=1.0),
    )
    return dataclasses.replace(s, **changes)


def test_valid_scene_passes():
    assert base().validate().mode == "sph"


def fluid(**kw):
    f = dict(name="water", rho0=1.0, c=10.0, gamma=7.0, mu=0.0)
    f.update(kw)
    return (Fluid(**f),)


@pytest.mark.parametrize(
    "changes,field",
    [
        (dict(fluids=fluid(rho0=0.0)), "fluids[0].rho0"),
        (dict(fluids=fluid(rho0=-1.0)), "fluids[0].rho0"),
        (dict(fluids=fluid(c=0.0)), "fluids[0].c"),
        (dict(fluids=fluid(gamma=-7.0)), "fluids[0].gamma"),
        (dict(fluids=fluid(mu=-1e-3)), "fluids[0].mu"),
        (dict(fluids=fluid(rho0=math.nan)), "fluids[0].rho0"),
        (dict(resolution=Resolution(dx=0.0)), "resolution.dx"),
        (dict(resolution=Resolution(dx=-0.1)), "resolution.dx"),
        (dict(resolution=Resolution(dx=0.03)), "resolution.dx"),  # 1/0.03 not an integer
        (dict(resolution=Resolution(dx=0.05, kernel="gauss")), "resolution.kernel"),
        (dict(resolution=Resolution(dx=0.05, disorder=0.5)), "resolution.disorder"),
        (dict(resolution=Resolution(dx=0.05, disorder=-0.1)), "resolution.disorder"),
        (dict(regions=Regions(sph=Box((0.5, 0.5), (1.5, 1.0)))), "regions.sph"),
        (dict(regions=Regions(sph=Box((0.5, 0.5), (0.5, 1.0)))), "regions.sph"),
        (dict(regions=Regions(sph=Disc((0.5, 0.5), 0.0))), "regions.sph"),
        (dict(regions=Regions(sph=Disc((0.9, 0.5), 0.2))), "regions.sph"),
        (dict(regions=Regions()), "regions"),
        (dict(initial=Initial(fluid="oil", velocity=still)), "initial.fluid"),
        (dict(initial=Initial(fluid=lambda x: np.where(x[:, 0] < 0.5, "water", "oil"),
                              velocity=still)), "initial.fluid"),
        (dict(initial=Initial(fluid="water", velocity=lambda x: x / (x[:, :1] - 0.5))),
         "initial.velocity"),
        (dict(initial=Initial(fluid="water", velocity=lambda x: np.full_like(x, np.inf))),
         "initial.velocity"),
        (dict(initial=Initial(fluid="water", velocity=still,
                              pressure=lambda x: np.full(len(x), np.nan))), "initial.pressure"),
        (dict(time=Time(t_end=0.0)), "time.t_end"),
        (dict(time=Time(t_end=-1.0)), "time.t_end"),
        (dict(time=Time(t_end=1.0, cfl=0.0)), "time.cfl"),
        (dict(time=Time(t_end=1.0, cfl=1.5)), "time.cfl"),
        (dict(time=Time(t_end=1.0, courant=2.0)), "time.courant"),
        (dict(time=Time(t_end=1.0, viscous=-0.1)), "time.viscous"),
        (dict(prescribed_flow=PrescribedFlow(still, still, lambda t: 1.0, lambda t: t)),
         "prescribed_flow"),  # an SPH scene
    ],
)
def test_bad_input_names_the_field(changes, field):
    with pytest.raises(ConfigError) as err:
        base(**changes).validate()
    assert str(err.value).startswith(field), str(err.value)
    assert "\n" not in str(err.value)


def test_dx_divides_domain_within_roundoff():
    # 0.1 does not divide 1.0 exactly in binary floating point; within round-off it does
    base(resolution=Resolution(dx=0.1)).validate()
    base(domain=Domain((0.0, 0.0), (0.3, 0.7), (True, True)),
         regions=Regions(sph=Box((0.0, 0.0), (0.3, 0.7))),
         resolution=Resolution(dx=0.1)).validate()


def test_hash_stable_and_sensitive():
    a, b = base(), base()
    assert a.hash() == b.hash()
    assert base(time=Time(t_end=2.0)).hash() != a.hash()
    assert base(fluids=fluid(mu=0.01)).hash() != base(fluids=fluid(mu=0.02)).hash()
    fast = base(initial=Initial(fluid="water", velocity=lambda x: 2 * x))
    slow = base(initial=Initial(fluid="water", velocity=lambda x: 3 * x))
    assert fast.hash() != slow.hash()
    flow = PrescribedFlow(still, still, lambda t: 1.0, lambda t: t)
    assert base(prescribed_flow=flow).hash() != a.hash()
    assert (base(prescribed_flow=flow).hash()
            != base(prescribed_flow=dataclasses.replace(flow, g_max=2.0)).hash())


def test_hash_same_in_another_process():
    code = ("from hybrid.scenes import make; "
            "print(make('kelvin_helmholtz', {'mode': 'sph', 'resolution': 60}).hash())")
    here = __import__("hybrid.scenes", fromlist=["make"]).make(
        "kelvin_helmholtz", {"mode": "sph", "resolution": 60}).hash()
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == here


def test_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        base().name = "other"  # type: ignore[misc]


def test_shapes_signed_distance():
    b = Box((0.0, 0.0), (1.0, 2.0))
    pts = np.array([[0.5, 1.0], [1.5, 1.0], [2.0, 3.0], [0.0, 0.3]])
    assert np.allclose(b.signed_distance(pts), [-0.5, 0.5, math.sqrt(2), 0.0])
    d = Disc((0.0, 0.0), 1.0)
    assert np.allclose(d.signed_distance(np.array([[0.0, 0.0], [2.0, 0.0]])), [-1.0, 1.0])

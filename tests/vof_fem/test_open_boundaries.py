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


@pytest.mark.mpi
def test_channel_with_inflow_and_outflow_balances_each_fluid(tmp_path):
    """2,000 steps of slugs through the channel: storage = inflow - outflow per fluid
    (measured: 2e-15 and 2e-14 relative)."""
    from pathlib import Path

    from mpi4py import MPI

    out = Path(MPI.COMM_WORLD.bcast(str(tmp_path), root=0))  # one folder for every rank
    s = run(channel(62.5), out=out, quiet=True).summary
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


def test_open_boundary_without_a_mesh_is_a_side_of_an_sph_box():
    """Without a mesh an open boundary is an SPH-only scene's domain side
    (hybrid.coupling.open_boundary); a group name is refused."""
    sc = channel(1.0)
    sph = sc.replace(regions=Regions(sph=Box((0.0, 0.0), (2.0, 1.0)),
                                     boundaries={"left": Inlet((1.0, 0.0))}))
    sph.validate()
    named = sc.replace(regions=Regions(sph=Box((0.0, 0.0), (2.0, 1.0)),
                                       boundaries={"inlet": Inlet((1.0, 0.0))}))
    with pytest.raises(ConfigError, match="domain sides"):
        named.validate()


MU, U_MEAN = 0.05, 1.0


def parabola(y):
    """Poiseuille profile of mean ``U_MEAN`` between walls at ``y = 0`` and ``1``."""
    return 6.0 * U_MEAN * y * (1.0 - y)


def poiseuille(ny: int, t_end: float, open_ends: bool, c: float = 40.0,
               transmissive: bool = False) -> Scene:
    """A 4 x 1 channel with no-slip walls, from the exact profile: between an inlet
    (the profile) and an outlet (``p = 0``), or periodic and driven by a body force."""
    from hybrid.scene import Physics

    profile = lambda x, t=0.0: np.column_stack([parabola(x[:, 1]), 0.0 * x[:, 1]])  # noqa: E731
    ends = ({"left": Inlet(profile), "right": Outlet(0.0, transmissive=transmissive)}
            if open_ends
            else {"left": "periodic", "right": "periodic"})
    return Scene(name="poiseuille", domain=Domain((0.0, 0.0), (4.0, 1.0), (not open_ends, False)),
                 fluids=(Fluid("a", 1.0, c, 7.0, MU),), initial=Initial("a", profile),
                 regions=Regions(mesh=MeshSpec("periodic_box", {"L": 4.0, "y0": 0.0, "y1": 1.0,
                                                                 "nx": 64, "ny": ny}),
                                 boundaries={**ends, "bottom": "wall", "top": "wall"}),
                 physics=Physics(gravity=(0.0, 0.0) if open_ends else (12 * MU * U_MEAN, 0.0)),
                 resolution=Resolution(dx=1 / 48), time=Time(t_end=t_end),
                 output=Output(every=0.0))


def profile_and_gradient(result):
    smp = result.solver.sample()
    x, u, p = smp.x, smp.u, smp.p
    mid = np.abs(x[:, 0] - 2.0) < 0.04        # the two columns of cells next to x = 2
    err = np.abs(u[mid, 0] - parabola(x[mid, 1])).max() / parabola(0.5)
    core = (x[:, 0] > 1.0) & (x[:, 0] < 3.0)
    dpdx = np.polyfit(x[core, 0], p[core], 1)[0]
    return err, dpdx / (-12.0 * MU * U_MEAN) - 1.0, np.abs(u[:, 1]).max()


@pytest.mark.parametrize("transmissive", [False, True])
def test_poiseuille_between_an_inlet_and_an_outlet(tmp_path, transmissive):
    """Measured at Ma = 0.025, t = 10 (steady): profile 0.33 % / 0.095 % and pressure
    gradient 0.42 % / 0.02 % from the exact ones at 16 / 32 cells across, with either
    outlet (at Ma = 0.1 the density's 2.4 % fall along the channel adds ~1 % to the
    velocity)."""
    r = run(poiseuille(16, 10.0, open_ends=True, transmissive=transmissive), out=tmp_path,
            quiet=True)
    assert r.summary["stable"] and abs(r.summary["mass_drift"]["a"]) < 1e-12
    err, dp, vmax = profile_and_gradient(r)
    assert err < 0.01 and abs(dp) < 0.01 and vmax < 0.01


def test_viscous_step_holds_on_walls_and_stretched_cells(tmp_path):
    """Periodic Poiseuille on cells of 1/16 x 1/32: with the step 0.2 h^2 / nu of a
    square cell it blew up (vertical velocity 0.3 U by t = 2); on the operator's own
    stiffness it holds the profile to 0.095 % (0.37 % on 1/16 x 1/16)."""
    r = run(poiseuille(32, 2.0, open_ends=False, c=10.0), out=tmp_path, quiet=True)
    err, _, vmax = profile_and_gradient(r)
    assert r.summary["stable"] and err < 0.002 and vmax < 1e-10


def test_viscous_stiffness_of_square_and_wall_cells():
    from hybrid.vof_fem.flow import viscous_stiffness
    from hybrid.vof_fem.solver import VoFSolver
    from hybrid.vof_fem.mesh import load_mesh

    sc = poiseuille(16, 1.0, open_ends=False)
    md = load_mesh(sc.regions.mesh)
    vof = VoFSolver(sc, md.comm, md.mesh, md.facet_tags, md.groups)
    h = 1.0 / 16
    # interior cells 4 / h^2, cells on a no-slip wall 5 / h^2 (the wall's delta is h / 2)
    assert viscous_stiffness(vof.fv, vof.flow.bd.viscous) == pytest.approx(5.0 / h ** 2,
                                                                            rel=1e-12)
    assert viscous_stiffness(vof.fv, np.zeros(len(vof.fv.bc), bool)) == pytest.approx(
        4.0 / h ** 2, rel=1e-12)


def pulse_reflection(transmissive: bool, nx: int = 128) -> float:
    """A sound pulse (from a velocity bump ``1e-3 c``, half of it running right) leaves a
    4 x 0.25 channel through its outlet: the largest pressure at ``x = 3`` on the way
    back (before the half that went left comes back from the wall) over the largest on
    the way out."""
    from hybrid.run import build_solver

    c, x0, w = 10.0, 2.0, 0.15
    bump = lambda x: np.column_stack([1e-3 * np.exp(-((x[:, 0] - x0) / w) ** 2),  # noqa: E731
                                      0.0 * x[:, 0]])
    dt = 0.25 * (4.0 / nx) / c
    sc = Scene(name="pulse", domain=Domain((0.0, 0.0), (4.0, 0.25), (False, False)),
               fluids=(Fluid("a", 1.0, c, 7.0, 0.0),), initial=Initial("a", bump),
               regions=Regions(mesh=MeshSpec("periodic_box", {"L": 4.0, "y0": 0.0,
                                                               "y1": 0.25, "nx": nx, "ny": 2}),
                               boundaries={"left": "slip", "bottom": "slip", "top": "slip",
                                           "right": Outlet(0.0, transmissive=transmissive)}),
               resolution=Resolution(dx=1 / 48), time=Time(t_end=0.5, dt=dt),
               output=Output(every=0.0)).validate()
    s = build_solver(sc, None)
    probe = int(np.argmin(np.abs(s.sample().x[:, 0] - 3.0)))
    t, p = [], []
    while s.t < 0.42:
        s.advance(dt)
        t.append(s.t)
        p.append(s.sample().p[probe])
    t, p = np.array(t), np.abs(np.array(p))
    return float(p[(t > 0.23) & (t < 0.42)].max() / p[t < 0.18].max())


def test_transmissive_outlet_lets_sound_out():
    """Measured: 1.3 % reflected at 32 cells per length (4.2 % at 16), against 74 % from
    the outlet at fixed pressure."""
    assert pulse_reflection(True) < 0.05
    assert pulse_reflection(False) > 0.5

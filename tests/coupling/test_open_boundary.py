"""Open sides of SPH-only scenes: the permeable boundary against a prescribed state."""

import dataclasses

import numpy as np
import pytest

from hybrid.errors import ConfigError
from hybrid.run import build_solver, run
from hybrid.scene import Box, Inlet, Outlet
from hybrid.scenes import make


def test_slugs_balance_each_fluid_over_2000_steps():
    """Storage - inflow + outflow per fluid at round-off (measured 2e-15), and both
    fluids cross: the second fluid enters, the first one leaves on balance."""
    r = run(make("sph_slugs", {"t_end": 5.0}), out=None, quiet=True, max_steps=2000)
    s = r.summary
    assert s["stable"] and s["steps"] == 2000
    assert max(abs(v) for v in s["mass_drift"].values()) < 1e-10
    inflow = s["mass"]["inflow"]
    assert inflow["b"] > 0.2 and inflow["a"] < -0.2
    assert s["mass"]["final"]["b"] == pytest.approx(inflow["b"], rel=1e-12)


def test_poiseuille_between_an_inlet_and_an_outlet():
    """The exact profile stays within 1 % of the largest velocity over x in [0.3, 0.7] L
    (measured at 20 particles across: RMS 0.21 %, largest 0.51 %; at 10: 0.74 %, 1.3 %;
    at 40: 0.33 %, 0.61 %) and the mass balances."""
    r = run(make("sph_poiseuille", {"resolution": 20}), out=None, quiet=True)
    s = r.summary
    assert s["stable"]
    smp = r.solver.sample()
    x, u = smp.x, smp.u
    sel = (x[:, 0] > 0.3) & (x[:, 0] < 0.7)
    y = x[sel, 1]
    exact = 6.0 * y * (0.5 - y) / 0.25
    err = np.abs(u[sel, 0] - exact) / 1.5
    assert np.sqrt(np.mean(err**2)) < 0.005 and err.max() < 0.01
    assert np.abs(u[sel, 1]).max() < 0.01 * 1.5
    assert abs(s["mass_drift"]["liquid"]) < 1e-12


def _left_behind(transmissive: bool) -> float:
    """Largest |p| at x < 0.85 after the incident pulse has left, over its peak."""
    sc = make("sph_pulse_out", {"transmissive": transmissive})
    s = build_solver(sc)
    incident = behind = 0.0
    while s.t < sc.time.t_end - 1e-12:
        s.advance(s.stable_dt())
        smp = s.sample()
        if s.t < 0.03:
            incident = max(incident, smp.p.max())
        if s.t > (1.0 - 0.4 + 3 * 0.05) / 10.0:
            behind = max(behind, np.abs(smp.p[smp.x[:, 0] < 0.85]).max())
    return behind / incident


def test_a_pulse_leaves_through_a_transmissive_outlet():
    """Reflected below 5 % (measured 2.9 % at 60 particles per length, 2.4 % at 100,
    2.1 % at 200); a fixed-pressure outlet reflects 58 % of it."""
    assert _left_behind(True) < 0.05
    assert _left_behind(False) > 0.4


@pytest.mark.parametrize("boundaries, match", [
    ({"left": Inlet((1.0, 0.0))}, "SPH box"),                       # box short of the side
    ({"bottom": Inlet((0.0, 1.0))}, "periodic"),                    # y is periodic
    ({"inlet": Inlet((1.0, 0.0))}, "domain sides"),                 # not a side
    ({"right": Outlet(-1e9)}, "cavitation"),                        # below the EOS limit
    ({"left": Inlet((1.0, 0.0), 1.5)}, "fraction"),                 # not a fraction
    ({"left": Inlet((1.0, 0.0)), "top": Outlet(0.0)}, "both axes"),  # a corner between
])
def test_bad_open_sides_are_refused(boundaries, match):
    sc = make("sph_poiseuille" if match == "both axes" else "sph_slugs")
    regions = sc.regions
    if "SPH box" in match:
        regions = dataclasses.replace(regions, sph=Box((0.1, 0.0), (1.0, 0.5)))
    sc = sc.replace(regions=dataclasses.replace(regions, boundaries=boundaries))
    with pytest.raises(ConfigError, match=match):
        sc.validate()


def test_resume_is_bitwise_and_keeps_the_inflow(tmp_path):
    scene = make("sph_slugs", {"t_end": 0.3})
    whole = run(scene, out=tmp_path / "whole", quiet=True)
    stopped = tmp_path / "stopped"
    run(scene, out=stopped, quiet=True, checkpoint_every=40, max_steps=150)
    resumed = run(scene, out=stopped, quiet=True, resume=True)
    assert resumed.solver.step_index == whole.solver.step_index > 150
    a, b = whole.solver.sample(), resumed.solver.sample()
    assert np.array_equal(a.x, b.x) and np.array_equal(a.u, b.u)
    assert whole.summary["mass"]["inflow"] == resumed.summary["mass"]["inflow"]
    assert whole.summary["mass"]["inflow"]["b"] > 0


@pytest.mark.mpi
def test_open_sides_on_ranks_equal_serial(monkeypatch):
    """The band in slabs over the ranks: inflow and particles those of one rank (with
    the slabs' neighbour search, ``EDIT_NEIGHBOURS`` off)."""
    from mpi4py import MPI

    from hybrid.coupling import stepper
    from hybrid.sph.gather import gather_rows

    comm = MPI.COMM_WORLD
    scene = make("sph_slugs", {"t_end": 5.0})
    monkeypatch.setattr(stepper, "EDIT_NEIGHBOURS", False)  # also on 1 rank
    par = run(scene, out=None, quiet=True, max_steps=300, comm=comm)
    ser = run(scene, out=None, quiet=True, max_steps=300, comm=MPI.COMM_SELF)
    assert par.summary["stable"] and par.summary["steps"] == 300
    for k, v in ser.summary["mass"]["inflow"].items():
        assert par.summary["mass"]["inflow"][k] == pytest.approx(v, abs=1e-13)

    def rows(r, c):
        smp = r.solver.sample()
        mine = np.column_stack([smp.x, smp.u, smp.alpha])
        allr = gather_rows(c, mine, root=None) if c.size > 1 else mine
        return allr[np.lexsort((allr[:, 1], allr[:, 0]))]

    a, b = rows(par, comm), rows(ser, MPI.COMM_SELF)
    assert a.shape == b.shape
    assert np.abs(a - b).max() < 1e-10

"""The coupled SPH–VoF solver on the seed's Kelvin–Helmholtz set-up, and its failure
paths."""

import json

import numpy as np
import pytest

from hybrid.errors import SolverFailure
from hybrid.run import run
from hybrid.scenes import make
from hybrid.sph.particles import FLUID


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("kh_coupled")
    scene = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 36, "t_end": 0.05,
                                      "output_dt": 0.05, "series_dt": 0.025})
    return run(scene, out=out, quiet=True), out


def test_coupled_kh_runs_and_writes_both_domains(short_run):
    result, out = short_run
    s = json.loads((out / "summary.json").read_text())
    assert s["mode"] == "coupled" and s["stable"], s["failure"]
    assert s["n_particles"] > 0 and s["n_cells"] > 0
    # the initial mode amplitude over SPH particles (upper interface) and VoF cells
    assert s["M0"] == pytest.approx(0.00646, rel=0.03)
    files = {p.name for p in (out / "fields").iterdir()}
    assert "particles_00000.vtu" in files and "vof_00000.xdmf" in files


def test_coupled_kh_mass_drift_at_round_off(short_run):
    result, out = short_run
    # SPH mass + pending + VoF phase masses per fluid: the VoF gives up through each
    # coupled facet exactly the mass its segments hand to the SPH (measured: 1e-15 after
    # 80 steps; it was 7.7e-8 per 320 steps with EOS-derived VoF masses)
    s = json.loads((out / "summary.json").read_text())
    assert set(s["mass_drift"]) == {"outer", "inner"}
    for drift in s["mass_drift"].values():
        assert abs(drift) < 1e-13
    assert result.summary["sph_steps"] > 50


@pytest.mark.slow
def test_coupled_kh_conserves_each_fluid_through_the_roll_up():
    """t = 4 at L/36 (7,870 steps): the roll-up carries both fluids across the coupled
    boundaries from t ~ 2 on; per-fluid drift stays at round-off (measured 3.5e-14 at
    t = 3.6; 2.6e-2 before inflow took the VoF cell's composition)."""
    scene = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 36, "t_end": 4.0,
                                      "output_dt": 10.0})
    s = run(scene, out=None, quiet=True).summary
    assert s["stable"], s["failure"]
    for drift in s["mass_drift"].values():
        assert abs(drift) < 1e-12
    assert s["growth_rate_M_upper"] == pytest.approx(3.53, rel=0.10)


def test_coupled_state_shapes(short_run):
    result, _ = short_run
    st = result.solver
    P = st.sph.particles
    ghosts = P.kind[: P.n] != FLUID
    assert ghosts[: st.ghosts.stop].all() and not ghosts[st.ghosts.stop:].any()
    smp = st.sample()
    assert smp.x.shape[0] == result.summary["n_particles"] + result.summary["n_cells"]


# ------------------------------------------------------------------ failure paths
def channel_stepper():
    import importlib.util
    from pathlib import Path

    spec = importlib.util.spec_from_file_location(
        "ts", Path(__file__).with_name("test_stepper.py"))
    ts = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ts)
    from hybrid.coupling.outer import uniform_outer
    from hybrid.scene import Box, Fluid

    nx = 20
    dx = 1.0 / nx
    scene = ts.make_scene(Box((0.0, 0.25), (1.0, 0.75)), dx,
                          (Fluid("water", 1.0, 10.0, 7.0, 0.01),),
                          lambda x: np.tile([0.0, 0.5], (len(x), 1)))
    r, n, t = ts.straight_segments(nx, dx, [(0.25, 1.0), (0.75, -1.0)])
    return ts.stepper(scene, uniform_outer(0.0, (0.0, 0.5), (1.0,), m0=np.array([1.0])),
                      r, n, t)


def test_particle_stuck_outside_stops_the_run():
    st = channel_stepper()
    P = st.sph.particles
    i = int(np.flatnonzero(P.kind[: P.n] == FLUID)[0])
    P.x[i] = (0.5, 0.95)
    with pytest.raises(SolverFailure, match="outside the SPH region"):
        st.advance(st.stable_dt())


def test_negative_mass_stops_the_run():
    st = channel_stepper()
    P = st.sph.particles
    rows = np.flatnonzero(P.kind[: P.n] == FLUID)
    i = int(rows[np.argmin(np.abs(P.x[rows, 1] - 0.5))])  # an interior particle
    P.m[i] = -P.m[i]
    with pytest.raises(SolverFailure, match="negative mass"):
        st.advance(st.stable_dt())


def test_segment_without_neighbours_stops_the_run():
    st = channel_stepper()
    P = st.sph.particles
    P.x[: P.n, 1] = 0.5  # every particle on one line, far from both interfaces
    with pytest.raises(SolverFailure, match="no SPH neighbour"):
        st.segment_states()


def test_a_lattice_sliding_along_the_interface_creates_nothing():
    """Before the roll-up reaches them, the coupled boundaries see the SPH lattice slide
    along them at U: the fronts are full and 0.5 dx deep but up to 0.5 dx to the side of
    their segment's midpoint. Nothing is to be created or removed there (with a
    distance-only birth clearance 11 particles were created from step 146 on, each of
    ~0.01 m0; correction.py rule 3)."""
    from hybrid.coupling import build

    st = build(make("kelvin_helmholtz", {"mode": "coupled", "resolution": 36, "t_end": 4.0}))
    while st.sph_steps < 300:
        st.advance(st.stable_dt())
    assert st.stats["created"] == 0 and st.stats["removed"] == 0
    assert st.stats["merged"] == 0
    assert np.abs(st.stats["exchanged"]).max() > 0  # mass did cross the boundaries

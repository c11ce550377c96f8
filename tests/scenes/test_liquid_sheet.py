"""The liquid-sheet scene: its inlet, its three modes, and short runs of each."""

from __future__ import annotations

import numpy as np
import pytest

from hybrid.errors import ConfigError
from hybrid.run import run
from hybrid.scenes import make
from hybrid.scenes.liquid_sheet import (FLAP, HALF, U_GAS, U_LIQUID, centre, inlet_fraction,
                                        inlet_velocity, liquid_speed)


@pytest.mark.parametrize("size", [1.0 / 24, 1.0 / 72, 0.3])
@pytest.mark.parametrize("t", [0.0, 0.013, 0.07])
def test_inlet_carries_the_sheet_thickness_through_faces_of_any_size(size, t):
    """The faces' fractions add up to the sheet's thickness ``2 h`` wherever the flapping
    centre line is, also through faces thicker than the sheet."""
    y = (np.arange(round(1.0 / size)) + 0.5) * size
    x = np.column_stack([np.zeros_like(y), y])
    f = inlet_fraction(x, t, size)
    assert ((f >= 0) & (f <= 1)).all()
    assert np.sum(f) * size == pytest.approx(2 * HALF, rel=1e-12)
    u = inlet_velocity(x, t, size)
    np.testing.assert_allclose(u[:, 0], f * U_LIQUID + (1 - f) * U_GAS)
    assert (u[:, 1] == 0).all()
    assert np.all(np.abs(centre(x, t) - 0.5) <= FLAP * HALF)
    # a pulsing liquid: U_l (1 +- e) at most
    v = inlet_velocity(x, t, size, pulse=0.5)
    ul = liquid_speed(x, t, 0.5)
    assert np.all((ul >= 0.5 * U_LIQUID) & (ul <= 1.5 * U_LIQUID))
    np.testing.assert_allclose(v[:, 0], f * ul + (1 - f) * U_GAS)


@pytest.mark.parametrize("mode", ["coupled", "vof", "sph"])
def test_modes_validate(mode):
    s = make("liquid_sheet", {"mode": mode, "resolution": 24})
    s.validate()
    assert s.mode == mode
    assert s.physics.surface_tension > 0 and s.fluids[0].rho0 == 100 * s.fluids[1].rho0


@pytest.mark.parametrize("key,value", [("mode", "les"), ("resolution", 30),
                                       ("resolution", 12), ("density_ratio", 0.5)])
def test_bad_parameters_are_refused(key, value):
    with pytest.raises(ConfigError, match=key):
        make("liquid_sheet", {key: value})


@pytest.mark.parametrize("mode", ["coupled", "vof", "sph"])
def test_short_run_balances_each_fluid_and_records_the_sheet(mode):
    """A coarse, short run of each mode: stable, each fluid's storage equal to its net
    inflow to round-off, the sheet's analysis in the series and the summary."""
    res = run(make("liquid_sheet", {"mode": mode, "resolution": 24, "t_end": 0.05,
                                    "output_dt": 0.0, "series_dt": 0.025}), quiet=True)
    s = res.summary
    assert s["stable"], s["failure"]
    assert max(abs(v) for v in s["mass_drift"].values()) < 1e-12
    assert len(res.series["breakup_length"]) == 3
    assert 0.0 <= s["breakup_length_final"] <= 2.0


@pytest.mark.mpi
def test_coupled_sheet_on_ranks_equals_serial():
    """The coupled sheet on the ranks of the test (2 under mpirun) against one rank:
    the same inflow per fluid, mass balance at round-off and the same breakup."""
    from mpi4py import MPI

    scene = make("liquid_sheet", {"resolution": 24, "t_end": 0.05, "output_dt": 0.0,
                                  "series_dt": 0.025})
    par = run(scene, out=None, quiet=True, comm=MPI.COMM_WORLD).summary
    ser = run(scene, out=None, quiet=True, comm=MPI.COMM_SELF).summary
    assert par["stable"] and ser["stable"]
    assert par["steps"] == ser["steps"] and par["sph_steps"] == ser["sph_steps"]
    assert max(abs(v) for v in par["mass_drift"].values()) < 1e-12
    for k, v in ser["mass"]["inflow"].items():
        assert par["mass"]["inflow"][k] == pytest.approx(v, rel=1e-10, abs=1e-14)
    assert par["breakup_length_final"] == ser["breakup_length_final"]
    assert par["fragments_final"] == ser["fragments_final"]

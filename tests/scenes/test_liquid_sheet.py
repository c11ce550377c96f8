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
                                       ("resolution", 12), ("density_ratio", 0.5),
                                       ("gas_speed", 0.8), ("flap", 9.0), ("flap", -0.1),
                                       ("pulse", 1.0)])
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
@pytest.mark.parametrize("sigma", [0.0, 1e-4])
def test_coupled_sheet_on_ranks_against_serial(sigma):
    """The coupled sheet on the ranks of the test (2 under mpirun) against one rank.

    Without surface tension the runs agree to the pressure solver's tolerance (same SPH
    steps, inflow to 1e-10). With it they part: the coupled boundary's capillary terms
    carry the solver's differences into the SPH's step sizes (measured: 1108 against 1114
    SPH steps at mu_liquid = 1e-4, docs/method/coupling.md), so the check is each run's own mass balance, an
    inflow within 1e-6 and the breakup they both see."""
    from mpi4py import MPI

    scene = make("liquid_sheet", {"resolution": 24, "t_end": 0.05, "output_dt": 0.0,
                                  "series_dt": 0.025, "sigma": sigma})
    par = run(scene, out=None, quiet=True, comm=MPI.COMM_WORLD).summary
    ser = run(scene, out=None, quiet=True, comm=MPI.COMM_SELF).summary
    assert par["stable"] and ser["stable"]
    assert max(abs(v) for v in par["mass_drift"].values()) < 1e-12
    # the net inflow is a small difference of what enters and leaves (5e-3 of liquid and
    # 1.2e-3 of gas pass in 0.05); measured apart by 4e-12 / 4e-14 without surface
    # tension, 1.3e-8 / 7e-8 with it
    tol = 1e-10 if sigma == 0 else 1e-6
    for k, v in ser["mass"]["inflow"].items():
        assert par["mass"]["inflow"][k] == pytest.approx(v, rel=0, abs=tol)
    if sigma == 0:
        assert par["steps"] == ser["steps"]
        assert par["sph_steps"] == ser["sph_steps"]
    else:
        # measured 6 of 1,108 SPH steps apart at mu_liquid = 1e-4 and 15 of 1,098 at the
        # default 1e-3; the outer steps, which end where the SPH's stable step falls,
        # 108 against 107
        assert abs(par["sph_steps"] - ser["sph_steps"]) <= 0.02 * ser["sph_steps"]
        assert abs(par["steps"] - ser["steps"]) <= max(1, 0.02 * ser["steps"])
    assert abs(par["breakup_length_final"] - ser["breakup_length_final"]) <= 3.0 / 24

"""Hydrostatic column: zero error for the exact pressure, a particle outside the tank
is seen."""

from types import SimpleNamespace

import numpy as np
import pytest

from samples import FakeSolver, grid_points
from hybrid.diagnostics.hydrostatic import HydrostaticPressure


def _scene():
    return SimpleNamespace(fluids=(SimpleNamespace(rho0=1000.0),),
                           physics=SimpleNamespace(gravity=(0.0, -9.81)),
                           domain=SimpleNamespace(lo=(0.0, 0.0), hi=(2.0, 1.0)))


def test_exact_pressure_and_contained_particles():
    a = HydrostaticPressure(_scene(), None)
    x, _ = grid_points(10, hi=(2.0, 1.0))
    p = 1000.0 * 9.81 * (1.0 - x[:, 1])
    row = a.record(FakeSolver(x, p=p))
    assert row["p_error"] == pytest.approx(0.0, abs=1e-15)
    assert row["wall_gap"] == pytest.approx(0.05)
    p[7] += 0.02 * 1000.0 * 9.81
    out = a.finish(FakeSolver(x, p=p), {"wall_gap": [0.05]})
    assert out["pressure_error"] == pytest.approx(0.02)
    assert out["min_wall_gap"] == pytest.approx(0.05) and not out["left_tank"]


def test_a_particle_out_of_the_tank_is_reported():
    a = HydrostaticPressure(_scene(), None)
    x, _ = grid_points(4, hi=(2.0, 1.0))
    out = a.finish(FakeSolver(x), {"wall_gap": [0.1, -0.01, 0.2]})
    assert out["left_tank"] and out["min_wall_gap"] == -0.01
    x[0, 0] = 2.03
    assert a.record(FakeSolver(x))["wall_gap"] == pytest.approx(-0.03)

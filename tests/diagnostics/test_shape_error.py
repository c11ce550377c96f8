"""Shape error of advection tests: E1 against the first record, volume error, bounds."""

from types import SimpleNamespace

import numpy as np
import pytest
from mpi4py import MPI

from samples import FakeSolver, grid_points
from hybrid.diagnostics.shape_error import ShapeError


def test_e1_and_volume_against_the_first_record():
    x, V = grid_points(10)
    a0 = (x[:, 0] < 0.5).astype(float)[:, None]
    sh = ShapeError(None, MPI.COMM_SELF)
    row = sh.record(FakeSolver(x, alpha=a0, volume=V))
    assert row == {"volume": pytest.approx(0.5), "E1": 0.0}
    moved = (x[:, 0] < 0.6).astype(float)[:, None]  # one column more: 0.1 of the area
    assert sh.record(FakeSolver(x, alpha=moved, volume=V))["E1"] == pytest.approx(0.1)
    solver = FakeSolver(x, alpha=np.clip(moved - 0.5 * (x[:, :1] > 0.95), -0.5, 1.0),
                        volume=V)
    solver.clip_count, solver.clip_volume = 3, 1e-9
    out = sh.finish(solver, {})
    assert out["E1"] == pytest.approx(0.1 + 0.05)
    assert out["volume_error"] == pytest.approx(abs(0.6 - 0.05 - 0.5) / 0.5)
    assert out["alpha_min"] == -0.5 and out["alpha_max"] == 1.0
    assert out["clip_count"] == 3 and out["clip_volume"] == 1e-9


def test_finish_without_records_compares_with_itself():
    x, V = grid_points(4)
    out = ShapeError(None, MPI.COMM_SELF).finish(FakeSolver(x, volume=V), {})
    assert out["E1"] == 0.0 and out["volume_error"] == 0.0 and out["clip_count"] == 0

"""Validation runs: Taylor–Green decay (Re = 100) and the hydrostatic column.

Tolerances come from the convergence study of docs/validation/taylor_green.md and
hydrostatic.md (measured through ``hybrid run``: see those pages for the tables).
"""

import numpy as np
import pytest

from hybrid.run import run
from hybrid.scenes import make
from hybrid.sph import build


def _tg(nx: int, tmp_path) -> dict:
    res = run(make("taylor_green", {"nx": nx}), out=tmp_path, quiet=True)
    return res.summary


def test_taylor_green_50(tmp_path):
    s = _tg(50, tmp_path)
    assert s["stable"] and s["steps"] > 0
    assert s["decay_rate_error"] <= 0.02
    assert s["l1_velocity_error"] <= 0.03
    assert s["mass"]["relative_error"]["water"] <= 1e-14


@pytest.mark.slow
def test_taylor_green_100_and_convergence(tmp_path):
    s25 = _tg(25, tmp_path / "25")
    s100 = _tg(100, tmp_path / "100")
    assert s100["decay_rate_error"] <= 0.01
    assert s100["decay_rate_error"] < s25["decay_rate_error"]
    assert s100["l1_velocity_error"] < s25["l1_velocity_error"]


def _hydrostatic(nx: int, t_end: float, tmp_path):
    sc = make("hydrostatic", {"nx": nx, "t_end": t_end})
    s = run(sc, out=tmp_path, quiet=True).summary
    assert s["stable"]
    return s["pressure_error"], s["min_wall_gap"], s["left_tank"]


def test_hydrostatic_column(tmp_path):
    err, gap, left = _hydrostatic(20, 1.0, tmp_path)
    assert err <= 0.02
    assert gap > 0.0 and not left


@pytest.mark.slow
def test_hydrostatic_column_long_fine(tmp_path):
    err, gap, left = _hydrostatic(40, 3.0, tmp_path)
    assert err <= 0.02
    assert gap > 0.0 and not left

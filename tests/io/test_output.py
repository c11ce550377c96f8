import json
import math

import numpy as np
import pytest

from hybrid.io.series import read_series, write_series
from hybrid.io.summary import write_summary
from hybrid.io.vtu import write_particles

CONTRACT = dict(scene="s", scene_hash="abc", mode="sph", n_particles=3, n_cells=0, steps=1,
                t_end=1.0, wall_s=0.1, mass={}, mass_drift={}, stable=True, failure=None)


def test_summary_contract_and_nan(tmp_path):
    write_summary(tmp_path, {**CONTRACT, "E1": math.nan, "x": np.float64(2.5)})
    data = json.loads((tmp_path / "summary.json").read_text())
    assert data["E1"] is None and data["x"] == 2.5
    assert not (tmp_path / "summary.json.tmp").exists()


def test_summary_rejects_missing_keys(tmp_path):
    bad = dict(CONTRACT)
    del bad["stable"]
    with pytest.raises(KeyError):
        write_summary(tmp_path, bad)


def test_series_round_trip(tmp_path):
    s = {"M": [0.1, 0.2, 0.3], "t": [0.0, 0.5, 1.0]}
    write_series(tmp_path / "series.csv", s)
    assert (tmp_path / "series.csv").read_text().splitlines()[0] == "t,M"
    assert read_series(tmp_path / "series.csv") == s


def test_vtu_readable(tmp_path):
    import meshio

    x = np.random.default_rng(0).random((10, 2))
    p = write_particles(tmp_path / "p.vtu", x, {"u": x * 2, "rho": x[:, 0]})
    m = meshio.read(p)
    assert m.points.shape == (10, 3)
    assert np.allclose(m.point_data["u"][:, :2], 2 * x)

"""summary.json: the results contract enforced, NaN written as null, written atomically."""

import json
import math

import numpy as np
import pytest

from hybrid.io.summary import write_summary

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

"""``examples/open_channel``: a coupled run between a VoF inlet and a VoF outlet."""

import json
import subprocess
import sys
from pathlib import Path

import meshio
import numpy as np

CASE = Path(__file__).resolve().parents[2] / "examples" / "open_channel" / "case.py"


def test_slugs_through_the_sph_band_balance_each_fluid(tmp_path):
    out = subprocess.run([sys.executable, "-m", "hybrid.cli", "run", str(CASE), "--set",
                          "t_end=1.5", "--out", str(tmp_path), "--quiet"],
                         capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["mode"] == "coupled" and s["stable"] and s["sph_steps"] > 1500
    # storage = inflow - outflow per fluid (measured 4e-15 and 1e-15)
    assert max(abs(v) for v in s["mass_drift"].values()) < 1e-12
    # the inlet's flux: slugs of the second fluid during 0.7 of the 1.5 time units, at
    # U = 1 through a unit height (measured 0.690: the step-wise switch of the slugs);
    # none of it has reached the outlet yet
    m = s["mass"]
    assert abs(m["inflow"]["b"] - 0.7) < 0.02
    assert abs(m["final"]["b"] - m["inflow"]["b"]) < 1e-12
    # the second fluid went through the band: particles of it in the SPH
    b = [np.count_nonzero((f.point_data["fluid"].ravel() == 1)
                          & (f.point_data["kind"].ravel() == 0))
         for f in map(meshio.read, sorted((tmp_path / "fields").glob("particles_*.vtu")))]
    assert b[0] == 0 and max(b) > 100

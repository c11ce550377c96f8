"""The example of a user's own case (``examples/vortex_box``): a scene file and its
``.geo`` mesh, run from the command line as a user runs it."""

import json
import subprocess
import sys
from pathlib import Path

import meshio
import numpy as np

CASE = Path(__file__).resolve().parents[2] / "examples" / "vortex_box" / "case.py"


def test_vortex_box_runs_from_its_file_conserving_each_fluid(tmp_path):
    out = subprocess.run([sys.executable, "-m", "hybrid.cli", "run", str(CASE), "--set",
                          "t_end=1.0", "--out", str(tmp_path), "--quiet"],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["mode"] == "coupled" and s["stable"]
    assert s["sph_steps"] > 2 * s["steps"]           # multi-rate on the user's triangles
    # measured: 4.6e-16 (liquid) and 1.5e-11 (the drop, 3 % of the mass)
    assert max(abs(v) for v in s["mass_drift"].values()) < 1e-10
    # the drop's edge passes through the SPH patch
    drop = [np.count_nonzero((m.point_data["fluid"].ravel() == 1)
                             & (m.point_data["kind"].ravel() == 0))
            for m in map(meshio.read, sorted((tmp_path / "fields").glob("particles_*.vtu")))]
    assert drop[0] == 0 and max(drop) > 0

"""Running an example case as a user does: ``hybrid run examples/NAME/case.py``."""

import json
import subprocess
import sys
from pathlib import Path

import meshio
import numpy as np

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def run_case(name: str, out: Path, t_end: float) -> dict:
    """Run ``examples/<name>/case.py`` to ``t_end`` into ``out``; its ``summary.json``."""
    proc = subprocess.run([sys.executable, "-m", "hybrid.cli", "run",
                           str(EXAMPLES / name / "case.py"), "--set", f"t_end={t_end}",
                           "--out", str(out), "--quiet"],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr
    return json.loads((out / "summary.json").read_text())


def particles_of_fluid(out: Path, fluid: int) -> list[int]:
    """Fluid particles of fluid index ``fluid`` in each written particle file, in order."""
    return [int(np.count_nonzero((m.point_data["fluid"].ravel() == fluid)
                                 & (m.point_data["kind"].ravel() == 0)))
            for m in map(meshio.read, sorted((out / "fields").glob("particles_*.vtu")))]

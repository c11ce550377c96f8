"""Pressure pulse crossing VoF -> SPH -> VoF: the reflection at the coupled interface."""

import numpy as np
import pytest

from hybrid.diagnostics.pressure_profile import arrival_shift
from hybrid.run import run
from hybrid.scenes import make
from hybrid.scenes.coupled_pulse import C


def reflection(resolution: int, substeps: str = "auto") -> tuple[float, dict, dict]:
    """Largest difference of the x-averaged pressure below y = 0.2 between the coupled run
    and a VoF-only run with the same (VoF) steps, relative to the incident peak; and the
    two runs' summaries."""
    coupled = run(make("coupled_pulse", {"resolution": resolution, "substeps": substeps}),
                  quiet=True).summary
    dt = coupled["dt_max"]
    vof = run(make("coupled_pulse", {"resolution": resolution, "mode": "vof", "dt": dt}),
              quiet=True).summary
    y = np.array(coupled["profile_y"])
    pc, pv = np.array(coupled["profiles"]), np.array(vof["profiles"])
    low = y < 0.2
    diff = np.nanmax(np.abs(pc[:, low] - pv[:, low]))
    return float(diff / coupled["incident_peak"]), coupled, vof


@pytest.mark.slow
@pytest.mark.parametrize("substeps", ["1", "auto"])
def test_pulse_reflection_below_five_percent(substeps):
    """Measured at L/dx = 72: single-rate 3.1 % reflection, multi-rate (32 VoF steps of 8
    SPH steps) 1.4 %. The pulse's centroid at the end lies 0.40 % (single-rate) and
    0.69 % (multi-rate) of the distance travelled ahead of the VoF-only run's at the same
    step (0.21 %, -0.07 % with K = 2, 4); the tracked peak's slope, 9.84 and 10.53, moves
    with the pulse's shape at the crossing (docs/method/coupling.md)."""
    ratio, summary, vof = reflection(72, substeps)
    assert summary["stable"]
    assert ratio < 0.05
    shift = arrival_shift(summary, vof, C)
    assert abs(shift) < 0.02

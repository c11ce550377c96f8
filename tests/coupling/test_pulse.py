"""Pressure pulse crossing VoF -> SPH -> VoF: the reflection at the coupled interface."""

import numpy as np
import pytest

from hybrid.run import run
from hybrid.scenes import make


def reflection(resolution: int) -> tuple[float, dict]:
    """Largest difference of the x-averaged pressure below y = 0.2 between the coupled run
    and a VoF-only run with the same steps, relative to the incident peak."""
    coupled = run(make("coupled_pulse", {"resolution": resolution}), quiet=True).summary
    dt = coupled["dt_max"]
    vof = run(make("coupled_pulse", {"resolution": resolution, "mode": "vof", "dt": dt}),
              quiet=True).summary
    y = np.array(coupled["profile_y"])
    pc, pv = np.array(coupled["profiles"]), np.array(vof["profiles"])
    low = y < 0.2
    diff = np.nanmax(np.abs(pc[:, low] - pv[:, low]))
    return float(diff / coupled["incident_peak"]), coupled


@pytest.mark.slow
def test_pulse_reflection_below_five_percent():
    # measured at L/dx = 72: 3.1 % (docs/validation/pressure_pulse.md)
    ratio, summary = reflection(72)
    assert summary["stable"]
    assert ratio < 0.05
    assert summary["wave_speed"] == pytest.approx(10.0, rel=0.05)

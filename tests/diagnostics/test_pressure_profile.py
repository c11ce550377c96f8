"""The plane wave's pressure profile: volume-weighted bin means, and the wave's speed
and reflection from its recorded peaks."""

from types import SimpleNamespace

import numpy as np
import pytest

from samples import FakeSolver, grid_points
from hybrid.diagnostics.pressure_profile import PressureProfile, profile


def test_profile_is_the_volume_weighted_mean_per_bin():
    x, V = grid_points(20)
    V = V * (1.0 + x[:, 0])  # unequal volumes along x: weights matter
    p = np.sin(3 * x[:, 1]) + x[:, 0]
    edges = np.linspace(0.0, 1.0, 5)
    got = profile(FakeSolver(x, p=p, volume=V).sample(), edges)
    for b in range(4):
        sel = (x[:, 1] >= edges[b]) & (x[:, 1] < edges[b + 1])
        assert got[b] == pytest.approx(np.sum(V[sel] * p[sel]) / np.sum(V[sel]), rel=1e-14)
    assert np.isnan(profile(FakeSolver(x, p=p).sample(), np.array([2.0, 3.0]))[0])


def test_a_pulse_moving_at_ten_gives_its_speed_and_no_reflection():
    scene = SimpleNamespace(domain=SimpleNamespace(lo=(0.0, -1.0), hi=(1.0, 1.0)),
                            resolution=SimpleNamespace(cell=0.02),
                            regions=SimpleNamespace(sph=SimpleNamespace(lo=(0.0, 0.25))))
    a = PressureProfile(scene, None)
    x, V = grid_points(100, lo=(0.0, -1.0), hi=(1.0, 1.0))
    series = {"t": [], "y_peak": [], "p_peak": [], "p_behind": [], "y_centroid": []}
    for t in np.arange(0.0, 0.151, 0.01):
        yc = -0.7 + 10.0 * t
        row = a.record(FakeSolver(x, p=np.exp(-((x[:, 1] - yc) / 0.05) ** 2), volume=V, t=t))
        series["t"].append(t)
        for k in ("y_peak", "p_peak", "p_behind", "y_centroid"):
            series[k].append(row[k])
        # the centroid of the (symmetric, positive) pulse is its centre
        assert row["y_centroid"] == pytest.approx(yc, abs=1e-3)
    out = a.finish(None, series)
    assert out["wave_speed"] == pytest.approx(10.0, rel=0.02)
    assert out["y_centroid_final"] == pytest.approx(-0.7 + 10.0 * series["t"][-1], abs=1e-3)
    assert out["incident_peak"] == pytest.approx(1.0, rel=0.05)
    assert out["reflected_peak"] < 1e-6 and out["reflection_ratio"] < 1e-6
    assert len(out["profiles"]) == len(series["t"]) and len(out["profile_y"]) == 100


def test_centroid_of_a_skewed_pulse_is_its_mean_not_its_peak():
    """A pulse whose peak sits off its middle: the centroid is the mean of the positive
    profile (negative and empty bins left out), not the peak's position."""
    from hybrid.diagnostics.pressure_profile import centroid

    y = np.linspace(0.0, 1.0, 201)
    p = np.where(y < 0.4, np.exp(-((y - 0.4) / 0.02) ** 2), np.exp(-((y - 0.4) / 0.2) ** 2))
    want = np.sum(y * p) / np.sum(p)
    assert want > 0.5  # the long tail pulls the mean ahead of the peak at 0.4
    q = p.copy()
    q[:20] = -0.3  # a trough behind it, and an empty bin
    q[150] = np.nan
    keep = np.isfinite(q) & (q > 0)
    want_q = np.sum((y * p)[keep]) / np.sum(p[keep])
    assert centroid(y, q) == pytest.approx(want_q, rel=1e-12)
    assert centroid(y, p) == pytest.approx(want, rel=1e-12)
    assert np.isnan(centroid(y, -p))

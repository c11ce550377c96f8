"""The square droplet relaxes to a circle under surface tension (VoF and SPH)."""

import pytest

from hybrid.run import run
from hybrid.scenes import make


@pytest.mark.parametrize("mode, n", [("vof", 16), ("sph", 20)])
def test_square_droplet_becomes_a_circle(mode, n):
    """From circularity 0.886 (the square; 0.90-0.98 as each perimeter estimate rounds the
    corners) to within 0.01 of 1 after three capillary times (measured at these sizes:
    VoF 0.9988, SPH 1.0011 at t = 1; docs/validation/square_droplet.md), conserving mass."""
    sc = make("square_droplet", {"mode": mode, "resolution": n, "t_end": 0.8})
    r = run(sc, out=None, quiet=True)
    s = r.summary
    assert s["stable"]
    for key in ("circularity", "circularity_contour"):
        assert r.series[key][0] < 0.985  # it starts as a square
        assert s[f"{key}_final"] == pytest.approx(1.0, abs=0.01)
    assert max(abs(v) for v in s["mass_drift"].values()) < 1e-12

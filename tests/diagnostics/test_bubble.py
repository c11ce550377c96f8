"""The bubble analysis (Hysing et al. 2009): circularity, centroid and rise velocity of
a circular bubble at rest, from the VoF's fitted circles and from SPH particles."""

import numpy as np
import pytest
from mpi4py import MPI

from hybrid.diagnostics.bubble import Bubble, particle_perimeter
from hybrid.scenes import make


def test_a_vof_circle_has_circularity_one():
    from hybrid import vof_fem

    sc = make("rising_bubble", {"resolution": 40}).validate()
    rec = Bubble(sc, MPI.COMM_WORLD).record(vof_fem.build(sc, MPI.COMM_WORLD))
    assert rec["circularity"] == pytest.approx(1.0, abs=1e-6)
    assert rec["centroid_y"] == pytest.approx(0.5, abs=1e-12)
    assert rec["rise_velocity"] == 0.0


def test_the_contour_circularity_of_vof_disc_fractions_converges_at_second_order():
    """The smoothed level-1/2 line of the exact fractions of a disc (the static droplet
    at t = 0): circularity 1.0051 and 1.0012 at D = 16 and 32 cells measured, the
    excess falling about four times per halving."""
    from hybrid.run import build_solver

    excess = []
    for d in (16, 32):
        sc = make("static_droplet", {"mode": "vof", "resolution": d}).validate()
        rec = Bubble(sc, None).record(build_solver(sc, None))
        assert rec["circularity"] == pytest.approx(1.0, abs=1e-6)  # the fitted circles
        excess.append(rec["circularity_contour"] - 1.0)
    assert 0.0 < excess[1] < 0.002 and excess[0] < 0.006
    assert excess[0] / excess[1] > 3.0


@pytest.mark.parametrize("n", [40, 80])
def test_the_particle_perimeter_of_a_lattice_disc(n):
    """Particles on the lattice ``(i + 1/2) dx`` inside r = 0.25: the smoothed colour's
    level 1/2 is the circle to about 1 % (measured: +0.8 % at 40, +1.3 % at 80 spacings
    per unit; the lattice's staircase is what is smoothed)."""
    dx = 1.0 / n
    g = (np.arange(n) + 0.5) * dx
    x = np.array(np.meshgrid(g, g)).reshape(2, -1).T
    chi = (np.hypot(x[:, 0] - 0.5, x[:, 1] - 0.5) < 0.25).astype(float)
    p = particle_perimeter(x, chi, dx)
    assert p == pytest.approx(2 * np.pi * 0.25, rel=0.02)


def test_the_second_velocity_peak_is_one_after_a_real_dip():
    """A wiggle just after the first peak is not the second peak; the later peak after a
    dip of more than 2 % of the first is."""
    from hybrid.diagnostics.bubble import _second_peak

    v = [0.0, 0.2, 0.250, 0.249, 0.2495, 0.24, 0.215, 0.22, 0.231, 0.225, 0.19]
    assert _second_peak(v, 2) == 8
    assert _second_peak([0.0, 0.1, 0.2, 0.199, 0.1995, 0.1, 0.05], 2) is None

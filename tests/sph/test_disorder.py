"""Initial lattice disorder (a stress-test knob): bounded, inside, deterministic."""

import numpy as np

from hybrid.scenes import make
from hybrid.sph import build
from hybrid.sph.builder import lattice
from hybrid.sph.particles import FLUID


def fluid_positions(scene):
    P = build(scene).particles
    return P.x[: P.n][P.kind[: P.n] == FLUID]


def test_disorder_is_bounded_inside_and_repeatable():
    scene = make("kelvin_helmholtz", {"mode": "sph", "resolution": 24, "disorder": 0.3})
    dx = scene.resolution.dx
    ref = lattice(scene)
    x = fluid_positions(scene)
    d = x - ref
    d -= np.round(d / np.array([1.0, 2.0])) * np.array([1.0, 2.0])  # periodic wrap
    assert np.abs(d).max() <= 0.3 * dx * (1 + 1e-12)
    assert np.abs(d).max() > 0.2 * dx  # it did move them
    assert np.array_equal(x, fluid_positions(scene))
    assert np.all(scene.regions.sph.signed_distance(x) < 0)
    flat = make("kelvin_helmholtz", {"mode": "sph", "resolution": 24})
    assert np.array_equal(fluid_positions(flat), ref)

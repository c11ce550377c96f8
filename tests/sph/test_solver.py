"""The SPH solver's views for diagnostics: the sample holds the active fluid particles
only, the mass counts deactivated ones too, the counts and the description by kind."""

import numpy as np
import pytest

from helpers import box_scene
from hybrid.eos import pressure
from hybrid.sph import build
from hybrid.sph.particles import DEACTIVATED, FLUID, GHOST


def test_sample_mass_and_counts_by_kind():
    s = build(box_scene(n=16, fluids=2))
    P = s.particles
    n0 = P.n
    P.append(np.array([[0.5, 0.5]]), np.zeros((1, 2)), np.array([1.0]), np.array([5.0]),
             np.array([0], np.int32), GHOST)
    P.kind[3] = DEACTIVATED
    s.invalidate_neighbours()
    s.refresh()
    smp = s.sample()
    fluid_rows = np.flatnonzero(P.kind[: P.n] == FLUID)
    assert len(smp.x) == len(fluid_rows) == n0 - 1
    assert np.array_equal(smp.x, P.x[fluid_rows])
    np.testing.assert_allclose(smp.volume, P.m[fluid_rows] / P.rho[fluid_rows], rtol=1e-15)
    assert np.array_equal(smp.alpha.sum(axis=1), np.ones(len(fluid_rows)))
    assert np.array_equal(np.argmax(smp.alpha, axis=1), P.fluid[fluid_rows])
    fl = P.fluid[fluid_rows]
    np.testing.assert_allclose(smp.p, pressure(smp.rho, s.rho0_f[fl], s.c_f[fl],
                                               s.gamma_f[fl], s.p_b), rtol=1e-14)
    # the sample is a copy
    smp.x[0] = -1.0
    assert P.x[fluid_rows[0], 0] != -1.0
    # mass: fluid and deactivated particles, per fluid; the ghost's is not counted
    m = s.mass()
    live = (P.kind[: P.n] == FLUID) | (P.kind[: P.n] == DEACTIVATED)
    for k, name in enumerate(s.fluid_names):
        want = P.m[: P.n][live & (P.fluid[: P.n] == k)].sum()
        assert m[name] == pytest.approx(want, rel=1e-15)
    assert sum(m.values()) == pytest.approx(P.m[:n0].sum(), rel=1e-14)
    assert s.counts() == {"n_particles": n0 - 1, "n_cells": 0}
    kinds = s.describe()["kinds"]
    assert kinds == {"fluid": n0 - 1, "ghost": 1, "wall": 0, "deactivated": 1}

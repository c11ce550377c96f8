"""Tangential-only shifting next to segments that hold two fluids."""

import numpy as np

from hybrid.coupling.shift_constraint import (ShiftConstraint, remove_normal,
                                              remove_normal_reference)
from hybrid.sph.particles import FLUID, GHOST


def test_remove_normal_matches_reference_and_keeps_the_tangential_part():
    rng = np.random.default_rng(2)
    ds = rng.normal(size=(50, 2))
    rows = np.array([1, 4, 7, 30], dtype=np.int64)
    ang = rng.uniform(0, 2 * np.pi, len(rows))
    nrm = np.column_stack([np.cos(ang), np.sin(ang)])
    a, b = ds.copy(), ds.copy()
    remove_normal(rows, nrm, a)
    remove_normal_reference(rows, nrm, b)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-15)
    np.testing.assert_allclose(np.einsum("ij,ij->i", a[rows], nrm), 0.0, atol=1e-15)
    tang = np.column_stack([-nrm[:, 1], nrm[:, 0]])
    np.testing.assert_allclose(np.einsum("ij,ij->i", a[rows], tang),
                               np.einsum("ij,ij->i", ds[rows], tang), rtol=1e-14)
    others = np.setdiff1d(np.arange(50), rows)
    assert np.array_equal(a[others], ds[others])


class _P:
    def __init__(self, x, kind):
        self.x, self.kind, self.n = x, kind, len(x)


def test_rows_are_the_fluid_particles_near_segments_that_see_two_fluids():
    dx = 0.1
    xs = (np.arange(20) + 0.5) * dx
    seg_x = np.column_stack([xs, np.zeros(20)])
    seg_n = np.tile([0.0, 1.0], (20, 1))
    H = 3 * dx
    sc = ShiftConstraint(seg_x, seg_n, H, (2.0, 0.0))
    gx, gy = np.meshgrid(xs, (np.arange(8) + 0.5) * dx, indexing="ij")
    x = np.column_stack([gx.ravel(), gy.ravel()])
    kind = np.full(len(x), FLUID, dtype=np.int32)
    kind[:5] = GHOST
    P = _P(x, kind)
    alpha = np.tile([1.0, 0.0], (20, 1))
    sc.update(P, alpha)
    assert len(sc.rows) == 0  # one fluid everywhere: shifting left whole
    alpha[10] = [0.5, 0.5]  # segment at x = 1.05 holds both
    sc.update(P, alpha)
    # reference: fluid particles within H of a segment whose x is within 2H of 1.05
    d = np.hypot(x[:, None, 0] - seg_x[None, :, 0], x[:, None, 1] - seg_x[None, :, 1])
    j = d.argmin(axis=1)
    want = np.flatnonzero((d.min(axis=1) <= H) & (np.abs(seg_x[j, 0] - 1.05) <= 2 * H + 1e-12)
                          & (kind == FLUID))
    assert np.array_equal(np.sort(sc.rows), want)
    np.testing.assert_array_equal(sc.normals, np.tile([0.0, 1.0], (len(want), 1)))

"""Polygon clipping and signed areas: the compiled kernels against slow references."""

import numpy as np
import pytest

import vof_reference as vref
from hybrid.vof_fem.polygon import MAXV, clip, signed_area

RNG = np.random.default_rng(7)


def _random_convex(m):
    ang = np.sort(RNG.uniform(0, 2 * np.pi, m))
    r = RNG.uniform(0.5, 1.5)
    return np.column_stack([r * np.cos(ang), r * np.sin(ang)]) + RNG.normal(size=2)


def test_clip_matches_reference():
    qx, qy = np.empty(MAXV), np.empty(MAXV)
    for _ in range(200):
        poly = _random_convex(RNG.integers(3, 6))
        n = RNG.normal(size=2)
        s = float(n @ poly.mean(axis=0)) + RNG.normal() * 0.5
        k = clip(poly[:, 0].copy(), poly[:, 1].copy(), len(poly), n[0], n[1], s, qx, qy)
        ref = vref.clip_reference(poly, n, s)
        assert k == len(ref)
        if k:
            np.testing.assert_allclose(np.column_stack([qx[:k], qy[:k]]), ref, atol=1e-14)
            assert abs(signed_area(qx, qy, k) - vref.area_reference(ref)) < 1e-14


def test_clip_signed_area_of_self_intersecting_polygon():
    """A bow-tie's two lobes have opposite orientation; clipping keeps the signs."""
    bow = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]])
    qx, qy = np.empty(MAXV), np.empty(MAXV)
    left = clip(bow[:, 0].copy(), bow[:, 1].copy(), 4, 1.0, 0.0, 0.5, qx, qy)
    a_left = signed_area(qx, qy, left)
    right = clip(bow[:, 0].copy(), bow[:, 1].copy(), 4, -1.0, 0.0, -0.5, qx, qy)
    a_right = signed_area(qx, qy, right)
    assert a_left == pytest.approx(0.25, abs=1e-15)
    assert a_right == pytest.approx(-0.25, abs=1e-15)

"""The polygon's compiled signed distance against the obvious NumPy formula."""

import numpy as np
import pytest

from hybrid.scene import Box, Polygon
from hybrid.shape_kernels import polygon_signed_distance


def signed_distance_reference(x, v):
    """All point-edge distances, and the even-odd crossing count, in NumPy."""
    a, b = v, np.roll(v, -1, axis=0)
    e = b - a
    s = np.clip(np.einsum("nek,ek->ne", x[:, None, :] - a[None], e) / np.sum(e * e, 1), 0, 1)
    d = np.linalg.norm(x[:, None, :] - a[None] - s[..., None] * e[None], axis=2).min(axis=1)
    y = x[:, 1:2]
    crosses = (a[None, :, 1] > y) != (b[None, :, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = a[None, :, 0] + (y - a[None, :, 1]) * e[None, :, 0] / e[None, :, 1]
    odd = np.sum(crosses & (x[:, :1] < xc), axis=1) % 2 == 1
    return np.where(odd, -d, d)


@pytest.mark.parametrize("orientation", [1, -1])
def test_star_polygon_matches_the_reference(orientation):
    rng = np.random.default_rng(3)
    t = np.linspace(0, 2 * np.pi, 23, endpoint=False)[::orientation]
    r = 0.3 + 0.15 * np.cos(5 * t) + 0.02 * rng.standard_normal(len(t))
    v = np.column_stack([0.5 + r * np.cos(t), 0.5 + r * np.sin(t)])
    x = rng.uniform(-0.1, 1.1, (5000, 2))
    out = polygon_signed_distance(x, v[:, 0].copy(), v[:, 1].copy(), np.empty(len(x)))
    assert np.allclose(out, signed_distance_reference(x, v), rtol=0, atol=1e-15)
    assert (out < 0).any() and (out > 0).any()


def test_polygon_of_a_rectangle_is_the_box():
    box = Box((0.25, 0.1), (0.75, 0.6))
    poly = Polygon(((0.25, 0.1), (0.5, 0.1), (0.75, 0.1), (0.75, 0.6), (0.25, 0.6)))
    x = np.random.default_rng(0).uniform(0, 1, (4000, 2))
    assert np.abs(poly.signed_distance(x) - box.signed_distance(x)).max() < 1e-15
    assert poly.area() == pytest.approx(box.area(), rel=1e-15)
    assert poly.bounds() == box.bounds()

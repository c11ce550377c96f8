"""The SPH region taken from the mesh: the loop of the hole's curves."""

from pathlib import Path

import numpy as np
import pytest

from hybrid.errors import ConfigError
from hybrid.scene import Box, MeshSpec, Polygon
from meshes import disc_hole

GEO = Path(__file__).resolve().parents[2] / "examples" / "vortex_box" / "box_hole.geo"


def test_square_hole_of_a_geo_file_is_its_box():
    poly = Polygon.from_mesh(MeshSpec.file(GEO))
    assert len(poly.vertices) == 32                   # 8 facets per side
    x = np.random.default_rng(1).uniform(0, 1, (5000, 2))
    assert np.abs(poly.signed_distance(x) - Box((0.25, 0.25), (0.75, 0.75))
                  .signed_distance(x)).max() < 1e-15


def test_disc_hole_is_its_mesh_polygon():
    spec = MeshSpec("disc_hole", {"dx": 1 / 60, "radius": 0.25})
    poly = Polygon.from_mesh(spec)
    v = np.asarray(poly.vertices)
    n = len(v)
    assert np.allclose(np.hypot(v[:, 0] - 0.5, v[:, 1] - 0.5), 0.25, rtol=0, atol=1e-12)
    assert poly.area() == pytest.approx(0.5 * n * 0.25 ** 2 * np.sin(2 * np.pi / n), rel=1e-12)
    x, y = v[:, 0], v[:, 1]
    assert np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0      # counter-clockwise


@pytest.mark.parametrize("spec, curves, match", [
    (MeshSpec("kh_coupled_strip", {"dx": 1 / 24}), ("coupled",), "does not close"),
    (MeshSpec.file(GEO), ("left",), "does not close"),
    (MeshSpec.file(GEO), ("inlet",), "is not a physical curve"),
    (MeshSpec.file(GEO), ("coupled", "left"), "does not close"),
])
def test_curves_that_do_not_close_one_hole_are_refused(spec, curves, match):
    with pytest.raises(ConfigError, match=match):
        Polygon.from_mesh(spec, curves)

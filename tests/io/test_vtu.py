"""Particles as VTU: points padded to 3D, vector and scalar point data, readable by meshio."""

import numpy as np

from hybrid.io.vtu import write_particles


def test_vtu_readable(tmp_path):
    import meshio

    x = np.random.default_rng(0).random((10, 2))
    p = write_particles(tmp_path / "p.vtu", x, {"u": x * 2, "rho": x[:, 0]})
    m = meshio.read(p)
    assert m.points.shape == (10, 3)
    assert np.allclose(m.point_data["u"][:, :2], 2 * x)


def test_scalars_and_kinds_are_kept(tmp_path):
    import meshio

    x = np.array([[0.0, 1.0], [2.0, 3.0], [4.0, 5.0]])
    p = write_particles(tmp_path / "sub" / "p.vtu", x, {"fluid": np.array([0, 1, 1]),
                                                        "p": np.array([1.5, -2.0, 0.0])})
    m = meshio.read(p)
    assert np.array_equal(m.points[:, :2], x) and np.all(m.points[:, 2] == 0.0)
    assert np.array_equal(m.point_data["fluid"], [0, 1, 1])
    assert np.array_equal(m.point_data["p"], [1.5, -2.0, 0.0])
    assert sum(len(c.data) for c in m.cells) == 3  # one vertex cell per particle

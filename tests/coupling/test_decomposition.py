"""The coupled SPH band's decomposition helpers, serially (``hybrid.coupling.decomposition``)."""

import numpy as np

from hybrid.coupling.decomposition import coupled_slabs, gather_layer
from hybrid.scenes import make
from hybrid.sph.particles import FLUID, GHOST, Particles


def cloud(seed, n):
    rng = np.random.default_rng(seed)
    P = Particles(n + 10)
    P.append(rng.uniform(0.0, 1.0, (n, 2)), rng.normal(size=(n, 2)), np.ones(n),
             np.full(n, 1e-3), rng.integers(0, 2, n).astype(np.int32), FLUID)
    P.append(rng.uniform(0.0, 1.0, (5, 2)), np.zeros((5, 2)), np.ones(5), np.ones(5) * 1e-4,
             np.zeros(5, np.int32), GHOST)
    return P


def test_layer_orders_rows_by_global_id():
    P = cloud(6, n=50)
    P.gid[: P.n] = np.random.default_rng(0).permutation(P.n) + 100
    rows = np.array([3, 7, 11, 20, 41])
    L = gather_layer(None, P, rows, P.x)
    assert np.all(np.diff(L.gid) > 0)
    assert np.array_equal(L.gid[L.mine], P.gid[rows])
    assert np.array_equal(L.x[L.mine], P.x[rows]) and np.array_equal(L.m[L.mine], P.m[rows])


def test_coupled_kh_slabs_cut_the_band_along_x():
    scene = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 36})
    s = coupled_slabs(scene, 2, 0.1)
    assert s.axis == 0 and s.periodic and s.lo == 0.0 and s.length == 1.0
    assert list(s.owner(np.array([[0.1, 0.3], [0.6, 0.7], [1.05, 0.4]]))) == [0, 1, 0]


def test_whole_band_layout_answers_for_one_rank():
    import pytest

    from hybrid.coupling.decomposition import WholeBand
    from hybrid.errors import SolverFailure

    P = cloud(1, n=20)
    serial, replica = WholeBand(0), WholeBand(1)
    assert serial.reports_particles and not replica.reports_particles
    assert serial.owns(P.x[:7]).all() and serial.owns(P.x[:7]).shape == (7,)
    # the rows within H + margin of a segment, as a layer of copies in row order
    from types import SimpleNamespace

    from hybrid.coupling.cells import PointGrid

    r = P.x[[2, 5]] + 0.01
    grid = PointGrid(r, 0.1)
    exchange = SimpleNamespace(reach=0.03, area=np.array([0.05, 0.05]), dx=0.05)
    rows, layer = serial.boundary_layer(P, P.n, P.x, grid, None, exchange, np.zeros(2))
    d = np.linalg.norm(P.x[: P.n, None] - r[None], axis=2).min(axis=1)
    assert np.array_equal(rows, np.flatnonzero(d < 0.15)) and 2 <= layer.n == len(rows) < P.n
    for name in ("gid", "kind", "fluid", "x", "u", "rho", "m", "p", "V"):
        assert np.array_equal(getattr(layer, name)[layer.mine], getattr(P, name)[rows])
    assert np.array_equal(layer.x_old, P.x[rows])
    assert serial.name(P, 4) == 4
    m = np.array([1.0, 2.0])
    assert serial.sum(m) is m
    serial.raise_first(None)
    with pytest.raises(SolverFailure, match="boom"):
        serial.raise_first(SolverFailure("boom", 3, 0.5))

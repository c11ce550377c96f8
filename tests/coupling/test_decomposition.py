"""The coupled SPH band's decomposition helpers, serially (``hybrid.coupling.decomposition``)."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from hybrid.coupling.decomposition import coupled_slabs, gather_layer
from hybrid.coupling.particle_count import merge_light, merge_light_distributed
from hybrid.scenes import make
from hybrid.sph.particles import FLUID, GHOST, Particles


def light_cloud(seed, n=400, light_share=0.3):
    """Fluid particles of two fluids in the unit square, some light; segments on
    y = 0.5 (so some light ones are far from them and merge)."""
    rng = np.random.default_rng(seed)
    P = Particles(n + 10)
    x = rng.uniform(0.0, 1.0, (n, 2))
    fl = rng.integers(0, 2, n).astype(np.int32)
    m = np.where(rng.uniform(size=n) < light_share, rng.uniform(0.05, 0.45, n), 1.0)
    P.append(x, rng.normal(size=(n, 2)), np.ones(n), m * 1e-3, fl, FLUID)
    P.append(rng.uniform(0.0, 1.0, (5, 2)), np.zeros((5, 2)), np.ones(5), np.ones(5) * 1e-4,
             np.zeros(5, np.int32), GHOST)
    seg = np.column_stack([np.linspace(0.0, 1.0, 40), np.full(40, 0.5)])
    return P, cKDTree(seg)


def _copy(P):
    Q = Particles(P.capacity)
    n = P.n
    Q.append(P.x[:n], P.u[:n], P.rho[:n], P.m[:n], P.fluid[:n], P.kind[:n], gid=P.gid[:n])
    return Q


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_replicated_merge_is_the_serial_merge(seed):
    """One rank: the table replay (k nearest, chains of merges, particles queried again
    after an earlier merge moved them) gives merge_light's result bit for bit."""
    P, tree = light_cloud(seed)
    Q = _copy(P)
    m0 = np.array([1e-3, 1e-3])
    merged = merge_light(P, tree, m0, reach=0.05)
    assert merged > 20
    remove, changed, total, notes = merge_light_distributed(None, Q, tree, m0, reach=0.05,
                                                            note="x")
    assert len(remove) == total == merged and notes == ["x"]
    for r, v in changed.items():
        Q.x[r], Q.u[r], Q.m[r] = v[0:2], v[2:4], v[4]
    keep = np.ones(Q.n, dtype=bool)
    keep[remove] = False
    for k in ("x", "u", "m", "gid", "fluid", "kind"):
        assert np.array_equal(getattr(Q, k)[: Q.n][keep], getattr(P, k)[: P.n]), k


def test_merge_with_nothing_light_changes_nothing():
    P, tree = light_cloud(5, light_share=0.0)
    remove, changed, total, _ = merge_light_distributed(None, P, tree, np.array([1e-3, 1e-3]),
                                                        0.05)
    assert len(remove) == 0 and changed == {} and total == 0


def test_layer_orders_rows_by_global_id():
    P, _ = light_cloud(6, n=50)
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


def test_light_rows_equal_numpy():
    from hybrid.coupling.particle_count import light_rows

    rng = np.random.default_rng(4)
    n = 500
    kind = rng.integers(0, 3, n + 20).astype(np.int32)
    fluid = rng.integers(0, 2, n + 20).astype(np.int32)
    m = rng.uniform(0, 2e-3, n + 20)
    limit = np.array([0.5e-3, 1e-3])
    got = light_rows(kind, fluid, m, n, 1, limit)
    want = np.flatnonzero((kind[:n] == 1) & (m[:n] < limit[fluid[:n]]))
    assert np.array_equal(got, want) and len(want) > 50

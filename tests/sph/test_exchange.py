"""Rows packed for the ranks and unpacked again: every dtype round-trips, and the
compiled halo-update kernels equal the generic ones bit for bit."""

import numpy as np

from hybrid.sph.exchange import columns, pack, unpack


def test_pack_unpack_round_trip():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(20, 2))
    rho = rng.normal(size=20)
    kind = rng.integers(0, 4, 20).astype(np.int32)
    gid = rng.integers(0, 2**40, 20)
    idx = np.array([3, 7, 11])
    buf = pack([x, rho, kind, gid], idx)
    assert buf.shape == (3, 5)
    y, r, k, g = np.zeros((5, 2)), np.zeros(5), np.zeros(5, np.int32), np.zeros(5, np.int64)
    unpack([y, r, k, g], buf, 2)
    assert np.array_equal(y[2:], x[idx]) and np.array_equal(r[2:], rho[idx])
    assert np.array_equal(k[2:], kind[idx]) and np.array_equal(g[2:], gid[idx])


def test_compiled_update_pack_matches_the_generic_one():
    """pack_update / unpack_update (the halo update's kernels) against pack / unpack
    of ``(x, u, rho, p, V)``, bit for bit."""
    from hybrid.sph.exchange import pack_update, unpack_update

    rng = np.random.default_rng(1)
    x, u = rng.normal(size=(30, 2)), rng.normal(size=(30, 2))
    rho, p, V = rng.normal(size=30), rng.normal(size=30), rng.normal(size=30)
    idx = np.array([0, 4, 5, 17, 29], dtype=np.int64)
    ref = pack([x, u, rho, p, V], idx)
    out = np.full((5, 7), np.nan)
    pack_update(idx, x, u, rho, p, V, out)
    assert np.array_equal(out, ref)
    a = [np.zeros((9, 2)), np.zeros((9, 2)), np.zeros(9), np.zeros(9), np.zeros(9)]
    b = [q.copy() for q in a]
    unpack(a, ref, 3)
    unpack_update(ref, 3, *b)
    assert all(np.array_equal(q, r) for q, r in zip(a, b))
    assert np.array_equal(b[0][3:8], x[idx]) and not np.any(b[2][:3])


def test_columns_count_a_vector_as_two():
    assert columns([np.zeros((4, 2)), np.zeros(4), np.zeros(4, np.int32)]) == 4

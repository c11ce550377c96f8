"""The serial halo update's compiled row copy against NumPy's fancy assignment."""

import numpy as np
from mpi4py import MPI

from hybrid.vof_fem.halo import Halo, copy_rows


def test_copy_rows_equals_fancy_assignment():
    rng = np.random.default_rng(0)
    n_own, n_halo = 50, 17
    src = rng.integers(0, n_own, n_halo)
    halo = Halo(MPI.COMM_SELF, n_own, np.zeros(n_halo, dtype=np.int64), src)
    for shape in ((n_own + n_halo,), (n_own + n_halo, 2), (n_own + n_halo, 2, 2)):
        a = rng.normal(size=shape)
        ref = a.copy()
        ref[halo.recv_slots] = ref[halo.send_idx]
        halo.update(a)
        assert np.array_equal(a, ref)
        b = rng.normal(size=shape)
        ref = b.copy()
        ref[halo.recv_slots] = ref[halo.send_idx]
        copy_rows(b.reshape(len(b), -1), halo.recv_slots, halo.send_idx)
        assert np.array_equal(b, ref)
    # a non-contiguous array takes NumPy's path, with the same result
    c = rng.normal(size=(n_own + n_halo, 3))[:, ::2]
    ref = c.copy()
    ref[halo.recv_slots] = ref[halo.send_idx]
    halo.update(c)
    assert np.array_equal(c, ref)
    ints = rng.integers(0, 9, n_own + n_halo)
    ref = ints.copy()
    ref[halo.recv_slots] = ref[halo.send_idx]
    halo.update(ints)
    assert np.array_equal(ints, ref)

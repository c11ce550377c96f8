"""Rows of every rank gathered in rank order, on the root or on every rank."""

import numpy as np
import pytest
from mpi4py import MPI

from hybrid.sph.gather import gather_rows


@pytest.mark.mpi
def test_rows_in_rank_order():
    comm = MPI.COMM_WORLD
    k = comm.rank + 1  # unequal counts; rank 0 also sends
    rows = np.column_stack([np.full(k, comm.rank), np.arange(k)]).astype(np.int64)
    want = np.concatenate([np.column_stack([np.full(r + 1, r), np.arange(r + 1)])
                           for r in range(comm.size)]).astype(float)
    every = gather_rows(comm, rows, root=None)
    assert every.dtype == np.float64 and np.array_equal(every, want)
    root = gather_rows(comm, rows, root=comm.size - 1)
    if comm.rank == comm.size - 1:
        assert np.array_equal(root, want)
    else:
        assert root is None


@pytest.mark.mpi
def test_a_rank_without_rows():
    comm = MPI.COMM_WORLD
    rows = np.zeros((0, 3)) if comm.rank == 0 else np.ones((2, 3)) * comm.rank
    out = gather_rows(comm, rows, root=None)
    assert out.shape == (2 * (comm.size - 1), 3)

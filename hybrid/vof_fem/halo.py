"""Halo exchange of cell values: ghost cells, periodic images, vertex neighbours.

The finite-volume cells of a rank are *extended*: its owned cells ``0..n_own-1``
followed by halo cells ``n_own..n_ext-1``, each a copy of an owned cell of some rank
(possibly this one: a periodic image), translated into this rank's frame. The exchange
is built once (who sends which owned cells to whom, one ``Alltoallv`` per update) and
moves any number of columns at once.
"""

from __future__ import annotations

import numpy as np
from mpi4py import MPI
from numba import njit


@njit(cache=True)
def copy_rows(a, dst, src):
    """``a[dst[r]] = a[src[r]]`` row by row for a 2-D ``a``: the serial update, whose
    sources (owned rows) and destinations (halo rows) are disjoint, so the order does
    not matter and this equals NumPy's ``a[dst] = a[src]``."""
    for r in range(dst.shape[0]):
        d = dst[r]
        s = src[r]
        for k in range(a.shape[1]):
            a[d, k] = a[s, k]


class Halo:
    """Copies owned values into the halo slots of every rank.

    Parameters
    ----------
    comm : the communicator.
    n_own : owned cells on this rank.
    src_rank, src_local : for every halo slot, the owning rank and its local index there.
    """

    def __init__(self, comm: MPI.Comm, n_own: int, src_rank: np.ndarray,
                 src_local: np.ndarray) -> None:
        self.comm = comm
        self.n_own = n_own
        self.n_halo = len(src_rank)
        size, rank = comm.size, comm.rank
        order = np.argsort(src_rank, kind="stable")
        self.recv_slots = (n_own + order).astype(np.int64)
        req = src_local[order].astype(np.int64)
        self.recv_counts = np.bincount(src_rank, minlength=size).astype(np.int64)
        if size == 1:
            self.send_idx = req
            self.send_counts = self.recv_counts.copy()
        else:
            self.send_counts = np.empty(size, dtype=np.int64)
            comm.Alltoall(self.recv_counts, self.send_counts)
            self.send_idx = np.empty(int(self.send_counts.sum()), dtype=np.int64)
            comm.Alltoallv([req, (self.recv_counts, _displ(self.recv_counts)), MPI.INT64_T],
                           [self.send_idx, (self.send_counts, _displ(self.send_counts)),
                            MPI.INT64_T])
        self.parallel = size > 1

    def update(self, a: np.ndarray) -> None:
        """Fill the halo rows of ``a`` (shape (n_ext,) or (n_ext, k)) from the owners."""
        if self.n_halo == 0 and not self.parallel:
            return
        if not self.parallel:
            if a.ndim > 1 and a.flags.c_contiguous:
                # rows of several values: one compiled loop over a view (NumPy's fancy
                # indexing of rows costs ~6 us; for a plain vector it is the faster)
                copy_rows(a.reshape(a.shape[0], -1), self.recv_slots, self.send_idx)
            else:
                a[self.recv_slots] = a[self.send_idx]
            return
        k = 1 if a.ndim == 1 else int(np.prod(a.shape[1:]))
        send = np.ascontiguousarray(a[self.send_idx]).reshape(-1)
        recv = np.empty(self.n_halo * k, dtype=a.dtype)
        sc, rc = self.send_counts * k, self.recv_counts * k
        mpi_t = MPI.DOUBLE if a.dtype == np.float64 else MPI.INT64_T
        self.comm.Alltoallv([send, (sc, _displ(sc)), mpi_t], [recv, (rc, _displ(rc)), mpi_t])
        a[self.recv_slots] = recv.reshape((self.n_halo,) + a.shape[1:])


def _displ(counts: np.ndarray) -> np.ndarray:
    d = np.zeros_like(counts)
    d[1:] = np.cumsum(counts)[:-1]
    return d

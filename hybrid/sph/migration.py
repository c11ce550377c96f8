"""Migration: particles that left their slab move to the rank that owns them now.

Done at every neighbour-list rebuild, before the halo is rebuilt
(:mod:`hybrid.sph.halo`); the halo copies are dropped first. A migrating particle takes
all its rows along: the particle arrays and the integrator's stage buffers (a rebuild
may fall on the second stage of a step), given by the caller as one list of arrays.
Since the last rebuild no particle moved more than half the Verlet skin, so a particle
can only go to an adjacent slab; anything else is reported as an error.

The kept rows are compacted in their order, the received ones appended in the order of
the neighbour ranks; the order of owned particles does not change any result (the
neighbour search bins in global-id order, and per-particle updates are independent).
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np

from hybrid.sph.decomposition import Slabs
from hybrid.sph.exchange import exchange_counts, exchange_rows, pack, unpack

_TAG_COUNT, _TAG_ROWS = 21, 22


def destinations(slabs: Slabs, x: np.ndarray, n_own: int) -> np.ndarray:
    """Owning rank of each of the first ``n_own`` positions."""
    return slabs.owner(x[:n_own])


def migrate(comm: Any, slabs: Slabs, nbrs: np.ndarray, n_own: int, x: np.ndarray,
            reserve: Callable[[int], Sequence[np.ndarray]]) -> tuple[int, int, int]:
    """Send the owned particles that left this rank's slab to their new owners.

    Parameters
    ----------
    comm : the communicator.
    slabs : the decomposition.
    nbrs : neighbouring ranks (:meth:`Slabs.neighbours`).
    n_own : owned rows ``[0, n_own)`` (no halo behind them).
    x : positions, to find the owners.
    reserve : ``reserve(rows)`` makes every per-particle array hold at least ``rows``
        rows (keeping rows ``[0, n_own)``) and returns the arrays that migrate.

    Returns ``(new n_own, particles sent, bytes sent)``.
    """
    rank = int(comm.rank)
    dest = destinations(slabs, x, n_own)
    leaving = dest != rank
    if np.any(leaving):
        bad = np.setdiff1d(np.unique(dest[leaving]), nbrs)
        if len(bad):
            i = int(np.flatnonzero(leaving & np.isin(dest, bad))[0])
            raise RuntimeError(f"SPH migration: particle {i} at {tuple(x[i])} on rank {rank} "
                               f"belongs to rank {int(dest[i])}, which is not a neighbour "
                               f"(it crossed a whole slab between two neighbour rebuilds)")
    sel = [np.flatnonzero(dest == s) for s in nbrs]
    recv_n = exchange_counts(comm, nbrs, [len(s) for s in sel], _TAG_COUNT)
    keep = np.flatnonzero(~leaving)
    arrays = reserve(max(n_own, len(keep) + int(recv_n.sum())))
    send = [pack(arrays, s) for s in sel]
    ncol = send[0].shape[1] if send else 0
    recv = [np.empty((int(k), ncol)) for k in recv_n]
    nbytes = exchange_rows(comm, nbrs, send, recv, _TAG_ROWS)
    nk = len(keep)
    if nk < n_own:
        for a in arrays:
            a[:nk] = a[keep]
    start = nk
    for b in recv:
        unpack(arrays, b, start)
        start += len(b)
    return start, int(np.count_nonzero(leaving)), nbytes

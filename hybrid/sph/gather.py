"""Gather per-particle rows of every rank (output, tests): ``Gatherv``/``Allgatherv``."""

from __future__ import annotations

from typing import Any

import numpy as np


def gather_rows(comm: Any, rows: np.ndarray, root: int | None = 0) -> np.ndarray | None:
    """All ranks' ``rows`` (k_r, m) stacked in rank order (``float64``).

    ``root = None`` gives the result on every rank (``Allgatherv``); otherwise on
    ``root`` only, and None elsewhere.
    """
    from mpi4py import MPI

    rows = np.ascontiguousarray(rows, dtype=np.float64)
    m = rows.shape[1]
    counts = np.array(comm.allgather(rows.size), dtype=np.int64)
    displs = np.zeros_like(counts)
    displs[1:] = np.cumsum(counts)[:-1]
    total = int(counts.sum())
    if root is None:
        out = np.empty(total)
        comm.Allgatherv([rows, MPI.DOUBLE], [out, counts, displs, MPI.DOUBLE])
        return out.reshape(-1, m)
    out = np.empty(total) if comm.rank == root else None
    comm.Gatherv([rows, MPI.DOUBLE], [out, counts, displs, MPI.DOUBLE] if out is not None
                 else None, root=root)
    return out.reshape(-1, m) if out is not None else None

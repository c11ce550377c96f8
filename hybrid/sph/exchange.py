"""Point-to-point exchange of particle rows with the neighbouring ranks (mpi4py).

Particle data travel as one ``float64`` buffer of shape ``(rows, columns)`` per
neighbour: :func:`pack` gathers the selected rows of a list of per-particle arrays
(float and integer; integers below ``2**53`` are exact in ``float64``) into it,
:func:`unpack` scatters a received buffer into rows ``[start, start + k)`` of the same
arrays. Messages use the uppercase (buffer) mpi4py calls, ``Irecv``/``Isend`` and
``Waitall``; with two periodic ranks both sides of a slab are the same rank and there
is one message each way.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np


def columns(arrays: Sequence[np.ndarray]) -> int:
    """Number of ``float64`` columns the rows of ``arrays`` take."""
    return sum(a.shape[1] if a.ndim == 2 else 1 for a in arrays)


def pack(arrays: Sequence[np.ndarray], idx: np.ndarray) -> np.ndarray:
    """Rows ``idx`` of every array, side by side, as a C-contiguous (k, columns) buffer."""
    k = len(idx)
    out = np.empty((k, columns(arrays)))
    c = 0
    for a in arrays:
        w = a.shape[1] if a.ndim == 2 else 1
        out[:, c:c + w] = a[idx].reshape(k, w)
        c += w
    return out


def unpack(arrays: Sequence[np.ndarray], buf: np.ndarray, start: int) -> None:
    """Write the rows of ``buf`` (from :func:`pack`) into ``arrays[start:start + k]``."""
    k = len(buf)
    c = 0
    for a in arrays:
        w = a.shape[1] if a.ndim == 2 else 1
        block = buf[:, c:c + w]
        if a.ndim == 2:
            a[start:start + k] = block
        elif np.issubdtype(a.dtype, np.integer):
            a[start:start + k] = np.rint(block[:, 0]).astype(a.dtype)
        else:
            a[start:start + k] = block[:, 0]
        c += w


def exchange_counts(comm: Any, nbrs: Sequence[int], counts: Sequence[int],
                    tag: int) -> np.ndarray:
    """Send ``counts[i]`` to ``nbrs[i]`` and return what each neighbour sent (int64)."""
    from mpi4py import MPI

    send = np.ascontiguousarray(counts, dtype=np.int64)
    recv = np.zeros(len(nbrs), dtype=np.int64)
    reqs = []
    for i, r in enumerate(nbrs):
        reqs.append(comm.Irecv([recv[i:i + 1], MPI.INT64_T], source=int(r), tag=tag))
    for i, r in enumerate(nbrs):
        reqs.append(comm.Isend([send[i:i + 1], MPI.INT64_T], dest=int(r), tag=tag))
    MPI.Request.Waitall(reqs)
    return recv


def exchange_rows(comm: Any, nbrs: Sequence[int], send: Sequence[np.ndarray],
                  recv: Sequence[np.ndarray], tag: int) -> int:
    """Send ``send[i]`` to ``nbrs[i]`` and receive ``recv[i]`` (preallocated to the
    announced sizes) from it; returns the bytes sent."""
    from mpi4py import MPI

    reqs = []
    for b, r in zip(recv, nbrs):
        reqs.append(comm.Irecv([b, MPI.DOUBLE], source=int(r), tag=tag))
    for b, r in zip(send, nbrs):
        reqs.append(comm.Isend([b, MPI.DOUBLE], dest=int(r), tag=tag))
    MPI.Request.Waitall(reqs)
    return int(sum(b.nbytes for b in send))

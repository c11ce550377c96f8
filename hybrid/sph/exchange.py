"""Point-to-point exchange of particle rows with the neighbouring ranks (mpi4py).

Particle data travel as one ``float64`` buffer of shape ``(rows, columns)`` per
neighbour: :func:`pack` gathers the selected rows of a list of per-particle arrays
(float and integer; integers below ``2**53`` are exact in ``float64``) into it,
:func:`unpack` scatters a received buffer into rows ``[start, start + k)`` of the same
arrays; :func:`pack_update` / :func:`unpack_update` do the same for the halo update's
fixed columns ``(x, u, rho, p, V)`` into preallocated buffers (compiled, no
temporaries: it runs twice a step). Messages use the uppercase (buffer) mpi4py calls,
``Irecv``/``Isend`` and ``Waitall`` (:func:`post_rows` returns the requests, so a
caller can complete them together with other requests); with two periodic ranks both
sides of a slab are the same rank and there is one message each way.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from numba import njit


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


@njit(cache=True)
def pack_update(idx, x, u, rho, p, V, out):
    """:func:`pack` of ``(x, u, rho, p, V)`` (the halo update's 7 columns) into the
    preallocated ``out`` (len(idx), 7), without temporaries."""
    for t in range(len(idx)):
        i = idx[t]
        out[t, 0] = x[i, 0]
        out[t, 1] = x[i, 1]
        out[t, 2] = u[i, 0]
        out[t, 3] = u[i, 1]
        out[t, 4] = rho[i]
        out[t, 5] = p[i]
        out[t, 6] = V[i]


@njit(cache=True)
def unpack_update(buf, start, x, u, rho, p, V):
    """:func:`unpack` of a :func:`pack_update` buffer into rows ``[start, start + k)``."""
    for t in range(buf.shape[0]):
        i = start + t
        x[i, 0] = buf[t, 0]
        x[i, 1] = buf[t, 1]
        u[i, 0] = buf[t, 2]
        u[i, 1] = buf[t, 3]
        rho[i] = buf[t, 4]
        p[i] = buf[t, 5]
        V[i] = buf[t, 6]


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


def post_rows(comm: Any, nbrs: Sequence[int], send: Sequence[np.ndarray],
              recv: Sequence[np.ndarray], tag: int) -> list:
    """Post the receives of ``recv[i]`` from and the sends of ``send[i]`` to ``nbrs[i]``
    (non-blocking); returns the requests (complete them with ``Waitall``)."""
    from mpi4py import MPI

    reqs = []
    for b, r in zip(recv, nbrs):
        reqs.append(comm.Irecv([b, MPI.DOUBLE], source=int(r), tag=tag))
    for b, r in zip(send, nbrs):
        reqs.append(comm.Isend([b, MPI.DOUBLE], dest=int(r), tag=tag))
    return reqs


def exchange_rows(comm: Any, nbrs: Sequence[int], send: Sequence[np.ndarray],
                  recv: Sequence[np.ndarray], tag: int) -> int:
    """Send ``send[i]`` to ``nbrs[i]`` and receive ``recv[i]`` (preallocated to the
    announced sizes) from it; returns the bytes sent."""
    from mpi4py import MPI

    MPI.Request.Waitall(post_rows(comm, nbrs, send, recv, tag))
    return int(sum(b.nbytes for b in send))

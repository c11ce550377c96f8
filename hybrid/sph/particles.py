"""Particle storage: structure of arrays with spare capacity.

Kinds (``int32`` constants) decide which particle takes part in which sum:

``FLUID``
    Evolves by eqs. (1)–(3) of the seed.
``GHOST``
    Static; its ``u, rho`` (hence ``p``) are set from outside (the coupling fills them
    from the VoF). Takes part as a neighbour ``j`` in every sum.
``WALL``
    Adami et al. (2012) dummy particle: static, its pressure/density/velocity are
    extrapolated from the fluid every stage (:mod:`hybrid.sph.walls`); a neighbour in
    every sum.
``DEACTIVATED``
    Trapped boundary particle (seed III.B): excluded from the sums of eqs. (1), (2) and
    not advanced by this solver; the coupling moves it.

Arrays are allocated with ``capacity >= n``; the live particles are ``[0, n)``: on
more than one MPI rank the first ``n_own`` are owned by this rank and the last
``n_halo`` are read-only copies of other ranks' particles (:mod:`hybrid.sph.halo`);
serially ``n_halo = 0``. ``gid`` is a persistent global particle id (the position in
the serial build order), carried along by migration and used to order output.
:meth:`Particles.reserve` grows the capacity (reallocation, never inside a step), and
:meth:`Particles.append` adds particles (the coupling's ghosts / new boundary particles).
Callers that change ``x``, ``kind`` or ``n`` must call the solver's
``invalidate_neighbours()``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hybrid.kernel_tuple import kernel_tuple

FLUID = np.int32(0)
GHOST = np.int32(1)
WALL = np.int32(2)
DEACTIVATED = np.int32(3)
KIND_NAMES = {int(FLUID): "fluid", int(GHOST): "ghost", int(WALL): "wall",
              int(DEACTIVATED): "deactivated"}

#: per-particle float arrays of shape (capacity,) and (capacity, 2)
SCALARS = ("rho", "m", "p", "V")
VECTORS = ("x", "u")
INTS = ("fluid", "kind")
#: per-particle int64 arrays of shape (capacity,)
IDS = ("gid",)


@kernel_tuple
class ParticleArrays(NamedTuple):
    """The per-particle arrays the compiled pair loops read, by name (the arrays of a
    :class:`Particles`, shared; make it afresh after :meth:`Particles.reserve`)."""

    x: np.ndarray
    u: np.ndarray
    rho: np.ndarray
    p: np.ndarray
    V: np.ndarray
    m: np.ndarray
    fluid: np.ndarray
    kind: np.ndarray


class Particles:
    """Structure-of-arrays particle set.

    Attributes
    ----------
    n : number of live particles.
    x, u : (capacity, 2) position and velocity.
    rho, m : (capacity,) density and (constant) mass.
    p, V : (capacity,) pressure and volume ``m/rho`` (derived, refreshed each stage).
    fluid, kind : (capacity,) int32 fluid index into ``scene.fluids`` and kind.
    gid : (capacity,) int64 global particle id.
    n_halo : halo copies at the end of ``[0, n)`` (0 serially).
    next_gid : the id the next appended particle gets when none is given.
    """

    def __init__(self, capacity: int) -> None:
        self.n = 0
        self.n_halo = 0
        self.next_gid = 0
        self.capacity = 0
        for name in SCALARS:
            setattr(self, name, np.zeros(0))
        for name in VECTORS:
            setattr(self, name, np.zeros((0, 2)))
        for name in INTS:
            setattr(self, name, np.zeros(0, dtype=np.int32))
        for name in IDS:
            setattr(self, name, np.zeros(0, dtype=np.int64))
        self.reserve(capacity)

    def arrays(self) -> ParticleArrays:
        """The current arrays as one :class:`ParticleArrays`."""
        return ParticleArrays(self.x, self.u, self.rho, self.p, self.V, self.m, self.fluid,
                              self.kind)

    @property
    def n_own(self) -> int:
        """Particles owned by this rank, ``[0, n_own)`` (``n`` minus the halo)."""
        return self.n - self.n_halo

    def reserve(self, capacity: int) -> bool:
        """Grow every array to at least ``capacity`` rows (copying live rows).

        Returns True when arrays were reallocated (views held elsewhere are stale).
        """
        if capacity <= self.capacity:
            return False
        for name in SCALARS + VECTORS + INTS + IDS:
            old = getattr(self, name)
            new = np.zeros((capacity,) + old.shape[1:], dtype=old.dtype)
            new[: self.n] = old[: self.n]
            setattr(self, name, new)
        self.kind[self.n:] = DEACTIVATED
        self.capacity = capacity
        return True

    def append(self, x: np.ndarray, u: np.ndarray, rho: np.ndarray, m: np.ndarray,
               fluid: np.ndarray, kind: np.ndarray | int,
               gid: np.ndarray | None = None) -> slice:
        """Append particles; grows capacity by 1.5x when needed. Returns their slice.

        ``gid`` defaults to consecutive ids from :attr:`next_gid`. Not allowed while a
        halo is held (the appended rows would land among the halo copies).
        """
        if self.n_halo:
            raise RuntimeError("Particles.append with a halo present: append on one rank only")
        k = len(x)
        if self.n + k > self.capacity:
            self.reserve(max(self.n + k, int(1.5 * self.capacity) + 16))
        s = slice(self.n, self.n + k)
        self.x[s] = x
        self.u[s] = u
        self.rho[s] = rho
        self.m[s] = m
        self.fluid[s] = fluid
        self.kind[s] = kind
        self.V[s] = np.asarray(m) / np.asarray(rho)
        if gid is None:
            gid = self.next_gid + np.arange(k, dtype=np.int64)
        self.gid[s] = gid
        if k:
            self.next_gid = max(self.next_gid, int(np.max(gid)) + 1)
        self.n += k
        return s

    def live(self, name: str) -> np.ndarray:
        """View of array ``name`` over the live particles."""
        return getattr(self, name)[: self.n]

r"""Slab decomposition of the SPH particles over MPI ranks.

The domain is cut along its longer axis (``x`` on a tie) into ``size`` slabs of equal
extent, ``[a_r, b_r)`` with ``a_r = lo + r L / size``; rank ``r`` owns the particles
whose coordinate on that axis lies in its slab. On a non-periodic slab axis the first
and the last slab reach to ``-inf`` and ``+inf`` (the wall layers outside the domain
belong to the edge ranks); on a periodic axis slab ``size - 1`` and slab ``0`` touch
across the wrap.

Equal extent, not equal count: the scenes this is for (Kelvin–Helmholtz, Taylor–Green,
boxes) fill the domain uniformly, so equal slabs carry equal particle counts to within
a lattice row; a scene with a clustered SPH region would want count-balanced cuts.

The halo of a rank is every other rank's particle within ``W = H + skin`` (the Verlet
radius, :class:`~hybrid.sph.neighbours.NeighbourList`) of its slab, measured along the
slab axis (periodic distance on a periodic axis). Slabs must be at least ``W`` wide, so
that halos and migrating particles only ever come from the adjacent slabs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hybrid.errors import ConfigError


@dataclass(frozen=True)
class Slabs:
    """Equal-extent slabs along ``axis`` for ``size`` ranks.

    Attributes
    ----------
    axis : 0 (x) or 1 (y).
    lo, length : start and extent of the domain along ``axis``.
    periodic : whether ``axis`` wraps.
    size : number of ranks (slabs).
    width : halo width ``W = H + skin``.
    """

    axis: int
    lo: float
    length: float
    periodic: bool
    size: int
    width: float

    @staticmethod
    def for_domain(lo: np.ndarray, hi: np.ndarray, periodic: tuple[bool, bool], size: int,
                   width: float) -> "Slabs":
        """Slabs along the longer axis of the box ``[lo, hi]`` (x on a tie).

        Raises :class:`ConfigError` when a slab would be thinner than ``width``.
        """
        ext = np.asarray(hi, float) - np.asarray(lo, float)
        axis = 0 if ext[0] >= ext[1] else 1
        slabs = Slabs(axis, float(lo[axis]), float(ext[axis]), bool(periodic[axis]),
                      int(size), float(width))
        slab = slabs.length / size
        if slab < width:
            most = int(np.floor(slabs.length / width))
            raise ConfigError(
                f"ranks = {size} is not allowed for this SPH scene: slabs along "
                f"{'xy'[axis]} would be {slab:.4g} wide, less than the halo width H + skin "
                f"= {width:.4g}; use at most {max(most, 1)} ranks")
        return slabs

    def cut(self, r: int) -> float:
        """Lower cut of slab ``r`` along the axis (``r = size`` gives the upper end)."""
        return self.lo + r * self.length / self.size

    def owner(self, x: np.ndarray) -> np.ndarray:
        """Owning rank of each position ``x`` (N, 2) (int64)."""
        s = (np.asarray(x)[:, self.axis] - self.lo) * (self.size / self.length)
        r = np.floor(s).astype(np.int64)
        if self.periodic:
            return np.mod(r, self.size)
        return np.clip(r, 0, self.size - 1)

    def distance(self, x: np.ndarray, r: int) -> np.ndarray:
        """Distance of each position ``x`` (N, 2) from slab ``r`` along the axis
        (0 inside; periodic distance on a periodic axis; edge slabs of a non-periodic
        axis are unbounded outward)."""
        c = np.asarray(x)[:, self.axis]
        a, b = self.cut(r), self.cut(r + 1)
        if self.periodic:
            # minimum-image offset from the slab's centre, less the half width
            L = self.length
            off = c - 0.5 * (a + b)
            off -= L * np.round(off / L)
            return np.maximum(np.abs(off) - 0.5 * (b - a), 0.0)
        if r == 0:
            a = -np.inf
        if r == self.size - 1:
            b = np.inf
        return np.maximum(np.maximum(a - c, c - b), 0.0)

    def neighbours(self, rank: int) -> tuple[int, ...]:
        """The distinct other ranks whose slabs touch slab ``rank`` (sorted)."""
        out = set()
        for r in (rank - 1, rank + 1):
            if self.periodic:
                r %= self.size
            if 0 <= r < self.size and r != rank:
                out.add(r)
        return tuple(sorted(out))

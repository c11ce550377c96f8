r"""The structures the placement kernels share: candidates, rule constants, births.

The corrective increments (:mod:`hybrid.coupling.correction`) and the particle-count
rules (:mod:`hybrid.coupling.particle_count`) read the same candidate rows and the same
constants. They travel as three NamedTuples of arrays and numbers, which numba passes to
``@njit`` functions as typed tuples (fields read by name, no copies; the arrays inside
change in place):

* :class:`Candidates`: the particles an exchange step may change, their columns and
  their cell grid;
* :class:`Rules`: the mass limits per fluid and the lengths of the rules;
* :class:`Births`: the buffers the births of a step are written to.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hybrid.kernel_tuple import kernel_tuple


@kernel_tuple
class Candidates(NamedTuple):
    """The candidates of an exchange step as the placement kernels see them.

    Attributes
    ----------
    cand : (C,) int64
        The candidates' particle rows; "candidate ``c``" is row ``cand[c]``.
    x : (N, 2) float
        Particle positions (rows ``cand`` are read).
    fluid : (N,) int64
        Particle fluid tags.
    m : (N,) float
        Particle masses, changed in place.
    col, depth : (C,) int64, (C,) float
        Column segment of each candidate (-1: none) and its depth ``(r_s - x) . n``
        (:func:`~hybrid.coupling.columns.columns`).
    skip : (C,) bool
        Candidates that take no part (drained below ``m_min``, or merged away); the
        kernels set it for the candidates they drain.
    grid : tuple
        ``(h, origin, dims, order, start)``, the candidates' cell grid
        (:func:`~hybrid.coupling.cells.candidate_grid`) with ``h`` at least every search
        radius of :class:`Rules`.
    """

    cand: np.ndarray
    x: np.ndarray
    fluid: np.ndarray
    m: np.ndarray
    col: np.ndarray
    depth: np.ndarray
    skip: np.ndarray
    grid: tuple


@kernel_tuple
class Rules(NamedTuple):
    """Mass limits per fluid and lengths of the placement and particle-count rules.

    Attributes
    ----------
    m_min, m_max, m_create : (F,) float
        Lightest particle kept, heaviest, and the smallest birth from inflow.
    dx : float
        Particle spacing.
    clearance, gap : float
        A birth crowds a particle within ``clearance`` of the segment's midpoint or
        ``gap`` of the new particle's centre.
    radius : float
        Rests fill (and unmet outflow drains) the particles within ``radius`` of a
        segment's midpoint; an excess those within it of the heavy particle.
    """

    m_min: np.ndarray
    m_max: np.ndarray
    m_create: np.ndarray
    dx: float
    clearance: float
    gap: float
    radius: float


@kernel_tuple
class Births(NamedTuple):
    """Buffers for the births of a step, birth ``b`` of mass ``mass[b]`` and fluid
    ``fluid[b]`` on segment ``seg[b]`` (at most one per segment and fluid and call:
    length ``S F``)."""

    seg: np.ndarray
    fluid: np.ndarray
    mass: np.ndarray


def births_buffer(size: int) -> Births:
    """Empty :class:`Births` buffers of ``size`` entries."""
    return Births(np.zeros(size, dtype=np.int64), np.zeros(size, dtype=np.int64),
                  np.zeros(size))

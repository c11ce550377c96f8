"""The interface every solver (SPH, VoF, coupled) offers to the run loop.

``hybrid.run`` drives any object with this shape; the builders are
``hybrid.sph.build(scene, comm)``, ``hybrid.vof_fem.build(scene, comm)`` and
``hybrid.coupling.build(scene, comm)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np


@dataclass
class Sample:
    """Point values of a solver's state on this rank, for diagnostics.

    SPH: one row per active fluid particle (ghosts, walls, deactivated excluded);
    VoF: one row per owned cell (centroid). Reductions over ranks are the
    diagnostics' job (``comm.allreduce``).

    Attributes
    ----------
    x : (N, 2) positions.
    u : (N, 2) velocities.
    volume : (N,) particle volume ``m / rho`` or cell area.
    alpha : (N, n_fluids) volume fractions (one-hot for particles).
    rho : (N,) mixture density.
    p : (N,) pressure.
    """

    x: np.ndarray
    u: np.ndarray
    volume: np.ndarray
    alpha: np.ndarray
    rho: np.ndarray
    p: np.ndarray

    def take(self, rows: np.ndarray) -> "Sample":
        """The sample of ``rows`` only."""
        return Sample(*(getattr(self, k)[rows] for k in
                        ("x", "u", "volume", "alpha", "rho", "p")))

    @staticmethod
    def empty(n_fluids: int) -> "Sample":
        """No points (a domain with no cells or particles on this rank)."""
        return Sample(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0),
                      np.zeros((0, n_fluids)), np.zeros(0), np.zeros(0))

    @staticmethod
    def concatenate(parts: list["Sample"]) -> "Sample":
        return Sample(*(np.concatenate([getattr(s, k) for s in parts]) for k in
                        ("x", "u", "volume", "alpha", "rho", "p")))


class Solver(Protocol):
    """What ``hybrid.run`` needs from a solver.

    ``advance`` checks the new state (NaN/inf, density band, ...) and raises
    :class:`hybrid.errors.SolverFailure` with a one-line message naming step, time,
    location, quantity and value; ``restore_last_good`` then puts back the state of the
    last successful step so that it can be written. ``advance(dt)`` reaches ``t + dt``,
    except that a step of the length ``stable_dt`` has just returned may end earlier
    (the coupled multi-rate step, when its SPH's stable step falls within it): ``t`` is
    the time reached.
    """

    mode: str
    t: float
    step_index: int

    def stable_dt(self) -> float: ...

    def advance(self, dt: float) -> None: ...

    def restore_last_good(self) -> None: ...

    def sample(self) -> Sample: ...

    def mass(self) -> dict[str, float]: ...

    def net_inflow(self) -> dict[str, float]:
        """Mass per fluid that entered through open boundaries since t = 0 (negative
        when it left); zeros for a closed or periodic domain."""
        ...

    def on_checkpoint(self) -> None:
        """A checkpoint is about to be written: drop what a resumed run rebuilds (a
        preconditioner, say), so that both runs go on from the same state."""
        ...

    def counts(self) -> dict[str, Any]: ...

    def write_fields(self, directory: Path, index: int) -> None: ...

"""The domain outside the SPH region, as the coupled stepping sees it.

The coupled solver needs two things from the outside: states at the ghost particles
(``p, u, alpha`` at ``t_n``) and a place to hand the interface's Dirichlet data and the
exchanged mass. :class:`FieldOuter` is an analytic outer flow (e.g. a uniform stream) used to
validate the permeable boundary on its own; the VoF adapter
(:mod:`hybrid.coupling.vof_outer`) is the real thing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Protocol

import numpy as np


class Outer(Protocol):
    """What the coupled stepping needs from the domain outside the SPH region."""

    def ghost_states(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``p (G,), u (G, 2), alpha (G, F)`` at the ghost positions at ``t_n``."""

    def set_interface(self, p: np.ndarray, u: np.ndarray, alpha: np.ndarray,
                      mass_out: np.ndarray) -> None:
        """Dirichlet data per interface facet and the mass per facet and fluid that the
        outer domain gives up to the SPH over the coming step."""

    def stable_dt(self) -> float: ...

    def advance(self, dt: float) -> None: ...

    def mass(self) -> np.ndarray: ...


@dataclass
class FieldOuter:
    """An analytic outer flow: ``p(x, t)``, ``u(x, t)``, ``alpha(x, t)`` outside the SPH
    region (an infinite reservoir), for validating the permeable boundary on its own.

    Its mass is its initial mass ``m0`` minus what it gave up, so the bookkeeping of a
    coupled run against it is the same as against a VoF.
    """

    p: Callable[[np.ndarray, float], np.ndarray]
    u: Callable[[np.ndarray, float], np.ndarray]
    alpha: Callable[[np.ndarray, float], np.ndarray]
    n_fluids: int
    m0: np.ndarray | None = None
    t: float = 0.0
    interface: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.given = np.zeros(self.n_fluids)
        self._pending = np.zeros(self.n_fluids)
        if self.m0 is None:
            self.m0 = np.zeros(self.n_fluids)

    def ghost_states(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return (np.asarray(self.p(x, self.t), float), np.asarray(self.u(x, self.t), float),
                np.asarray(self.alpha(x, self.t), float).reshape(len(x), self.n_fluids))

    def set_interface(self, p: np.ndarray, u: np.ndarray, alpha: np.ndarray,
                      mass_out: np.ndarray) -> None:
        self.interface = {"p": p.copy(), "u": u.copy(), "alpha": alpha.copy()}
        self._pending = mass_out.sum(axis=0)

    def stable_dt(self) -> float:
        return np.inf

    def advance(self, dt: float) -> None:
        self.given += self._pending
        self._pending = np.zeros_like(self.given)
        self.t += dt

    def mass(self) -> np.ndarray:
        return self.m0 - self.given


def uniform_outer(p: float, u: tuple[float, float], alpha: tuple[float, ...],
                  m0: np.ndarray | None = None) -> FieldOuter:
    """A uniform stream ``p, u, alpha``."""
    uu, aa = np.asarray(u, float), np.asarray(alpha, float)
    return FieldOuter(p=lambda x, t: np.full(len(x), float(p)),
                      u=lambda x, t: np.tile(uu, (len(x), 1)),
                      alpha=lambda x, t: np.tile(aa, (len(x), 1)), n_fluids=len(aa), m0=m0)

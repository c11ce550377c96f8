"""The domain outside the SPH region, as the coupled stepping sees it.

The coupled solver needs two things from the outside: states at the ghost particles
(``p, u, alpha`` at ``t_n``) and a place to hand the interface's Dirichlet data and the
exchanged mass, per facet (:func:`facet_data`: the mean of its segments' states and the
sum of their ``Delta m``). :class:`Outer` declares all it calls. :class:`FieldOuter`
is an analytic outer flow (e.g. a uniform stream) used to validate the permeable
boundary on its own; the VoF adapter (:mod:`hybrid.coupling.vof_outer`) is the real
thing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Protocol

import numpy as np
from numba import njit

from hybrid.solver import Sample


class Outer(Protocol):
    """Everything the coupled stepping (:class:`~hybrid.coupling.stepper.CoupledStepper`)
    asks of the domain outside the SPH region."""

    def ghost_states(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``p (G,), u (G, 2), alpha (G, F)`` at the ghost positions at ``t_n``."""

    def facet_alpha(self) -> np.ndarray | None:
        """(facets, F) volume fractions next to each coupled facet, the composition of
        what flows into the SPH; None when the inflow takes the SPH's own."""

    def set_interface(self, p: np.ndarray, u: np.ndarray, alpha: np.ndarray,
                      mass_out: np.ndarray) -> None:
        """Dirichlet data per interface facet and the mass per facet and fluid that the
        outer domain gives up to the SPH over the coming step."""

    def facet_width(self) -> np.ndarray | None:
        """(facets,) the width of the outer cell across each coupled facet, twice its
        centroid's distance from the facet (a rectangle's: the facet length); None when
        the outer domain has no cells (the facet lengths bound the step)."""

    def stable_dt(self) -> float: ...

    def advance(self, dt: float) -> None: ...

    def mass(self) -> np.ndarray:
        """(F,) mass per fluid in the outer domain."""

    def net_inflow(self) -> np.ndarray:
        """(F,) mass per fluid that entered through the outer domain's open boundaries."""

    def on_checkpoint(self) -> None:
        """The run loop wrote a checkpoint (the last good state is now)."""

    def restore_last_good(self) -> None:
        """Put back the state of the last successful step."""

    def sample(self) -> Sample:
        """This rank's point values (cells), for diagnostics."""

    def counts(self) -> dict[str, int]:
        """Sizes for the run summary; ``n_cells`` at least."""

    def write_fields(self, directory: Path, index: int) -> None:
        """Write this outer domain's fields of output ``index``."""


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

    def facet_width(self) -> None:
        return None

    def stable_dt(self) -> float:
        return np.inf

    def advance(self, dt: float) -> None:
        self.given += self._pending
        self._pending = np.zeros_like(self.given)
        self.t += dt

    def mass(self) -> np.ndarray:
        return self.m0 - self.given

    def facet_alpha(self) -> None:
        return None

    def net_inflow(self) -> np.ndarray:
        return np.zeros(self.n_fluids)

    def on_checkpoint(self) -> None:
        pass

    def restore_last_good(self) -> None:
        pass

    def sample(self) -> Sample:
        return Sample.empty(self.n_fluids)

    def counts(self) -> dict[str, int]:
        return {"n_cells": 0}

    def write_fields(self, directory: Path, index: int) -> None:
        pass


def uniform_outer(p: float, u: tuple[float, float], alpha: tuple[float, ...],
                  m0: np.ndarray | None = None) -> FieldOuter:
    """A uniform stream ``p, u, alpha``."""
    uu, aa = np.asarray(u, float), np.asarray(alpha, float)
    return FieldOuter(p=lambda x, t: np.full(len(x), float(p)),
                      u=lambda x, t: np.tile(uu, (len(x), 1)),
                      alpha=lambda x, t: np.tile(aa, (len(x), 1)), n_fluids=len(aa), m0=m0)


@njit(cache=True)
def facet_data(seg_facet, per_facet, p_s, u_s, a_s, dm_s, pf, uf, af, dm):
    """Per facet: the mean ``p, u, alpha`` of its segments and the sum of their
    ``Delta m`` (sums in segment order from 0, as ``np.bincount`` and ``np.add.at``)."""
    nf = pf.shape[0]
    F = a_s.shape[1]
    for j in range(nf):
        pf[j] = 0.0
        for a in range(2):
            uf[j, a] = 0.0
        for k in range(F):
            af[j, k] = 0.0
            dm[j, k] = 0.0
    for s in range(seg_facet.shape[0]):
        j = seg_facet[s]
        pf[j] += p_s[s]
        for a in range(2):
            uf[j, a] += u_s[s, a]
        for k in range(F):
            af[j, k] += a_s[s, k]
            dm[j, k] += dm_s[s, k]
    for j in range(nf):
        w = per_facet[j]
        pf[j] = pf[j] / w
        for a in range(2):
            uf[j, a] = uf[j, a] / w
        for k in range(F):
            af[j, k] = af[j, k] / w
    return pf, uf, af, dm

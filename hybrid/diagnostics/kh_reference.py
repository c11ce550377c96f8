r"""The converged incompressible reference of the seed's Kelvin–Helmholtz case.

``hybrid/diagnostics/data/kh_reference.csv`` holds ``M(t)`` of both interfaces every
0.01 from ``t = 0`` to 4, and ``kh_reference.json`` how it was made: Dedalus,
Fourier x Fourier, the scene's initial velocity projected onto divergence-free fields,
``nu = 2 U L / Re``, two resolutions and their largest difference
(``workflows/kh_reference.py``, ``make reference``).

The error of a run is

.. math::

    E = \frac{\sqrt{\overline{(M(t) - M_{ref}(t))^2}}}{\max M_{ref}},
    \qquad t \in [0.5, t_{end}],

the mean over the run's series times in the window and the maximum of the reference
over the same window. A reference is used only for a scene with its parameters
(:func:`matches`); anything else gets no error and no reference growth rate.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from hybrid.errors import ConfigError

DATA = Path(__file__).resolve().parent / "data"
CSV = DATA / "kh_reference.csv"
META = DATA / "kh_reference.json"
#: start of the error window (the linear phase has settled; the seed's Fig. 3 range)
T_ERROR = 0.5
#: relative tolerance on the kinematic viscosity and the domain for a match
MATCH_RTOL = 1e-9


@dataclass(frozen=True)
class Reference:
    """``M(t)`` of the reference and its metadata."""

    t: np.ndarray
    M_upper: np.ndarray
    M_lower: np.ndarray
    meta: dict[str, Any]

    @property
    def growth_rate(self) -> float:
        return float(self.meta["growth_rate"])

    def error(self, t: np.ndarray, M: np.ndarray, which: str = "upper",
              t0: float = T_ERROR) -> float:
        """RMS of ``M - M_ref`` over the run's times in ``[t0, min(t_end, ref end)]``,
        divided by the largest ``M_ref`` there (NaN if the run does not reach ``t0``)."""
        t = np.asarray(t, float)
        M = np.asarray(M, float)
        ref = self.M_upper if which == "upper" else self.M_lower
        sel = (t >= t0 - 1e-9) & (t <= self.t[-1] + 1e-9) & np.isfinite(M)
        if sel.sum() < 2:
            return float("nan")
        Mr = np.interp(t[sel], self.t, ref)
        return float(np.sqrt(np.mean((M[sel] - Mr) ** 2)) / np.max(Mr))


class MissingReference(ConfigError):
    """The reference data are not where they should be (bad installation: exit code 2
    with one line naming the command that makes them)."""


@lru_cache(maxsize=1)
def load() -> Reference:
    """The shipped reference; one line naming the command that makes it when missing."""
    if not CSV.exists() or not META.exists():
        raise MissingReference(
            f"Kelvin–Helmholtz reference {CSV} is missing: `make reference` makes it")
    data = np.loadtxt(CSV, delimiter=",", skiprows=1)
    meta = json.loads(META.read_text())
    return Reference(data[:, 0], data[:, 1], data[:, 2], meta)


def matches(scene: Any, ref: Reference) -> bool:
    """Whether ``scene`` is the reference's initial-value problem (or its compressible
    version): the seed's KH box, every fluid of the same density and of the reference's
    kinematic viscosity, and the seed's initial velocity or its projection."""
    from hybrid.scenes.kelvin_helmholtz import INITIAL

    par = ref.meta["parameters"]
    d = scene.domain
    L = par["L"]
    box = np.array([*d.lo, *d.hi], float)
    if not np.allclose(box, [0.0, -L, L, L], rtol=0, atol=MATCH_RTOL * L):
        return False
    if not all(d.periodic):
        return False
    if scene.initial.velocity not in INITIAL.values():
        return False
    rho = np.array([f.rho0 for f in scene.fluids])
    nu = np.array([f.mu / f.rho0 for f in scene.fluids])
    if np.ptp(rho) > MATCH_RTOL * rho.max():
        return False
    if np.any(np.abs(nu / par["nu"] - 1.0) > MATCH_RTOL):
        return False
    return bool(scene.physics.viscosity)

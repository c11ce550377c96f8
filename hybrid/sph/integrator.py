r"""Explicit two-stage time integration (Heun's method, SSP-RK2) and the step size.

With ``y = (x, u, rho)`` and ``f(y) = (u + du, du/dt, drho/dt)``:

.. math::

    y^* = y^n + \delta t\, f(y^n), \qquad
    y^{n+1} = y^n + \tfrac{\delta t}{2}\left[f(y^n) + f(y^*)\right].

Positions move with the transport velocity ``u + du``. The step is

.. math::

    \delta t = \min\Big( C_{cfl}\frac{dx}{\max_i(c_i + |\vec u_i + \vec{\delta u}_i|)},\;
      C_\mu \frac{dx^2}{\max_\chi \mu_\chi/\rho_{0,\chi}},\;
      C_f\sqrt{\frac{dx}{\max_i |\vec a_i|}} \Big)

(Monaghan 1992; Morris et al. 1997), ``c_i = c (rho_i/rho0)^((gamma-1)/2)``, factors
``scene.time.cfl``, ``.viscous``, ``.force``. The stage-``n`` state is kept in the
``*0`` buffers, which is the last good state when a step fails.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from hybrid.sph.particles import Particles
from hybrid.eos import EosTable
from hybrid.sph.state import Rates, StepStart, correct, predict


class Heun:
    """Buffers and stages of the two-stage scheme.

    ``evaluate(dt, drho, du, ds, moved2)`` must bring neighbours (rebuilt when
    ``moved2`` exceeds the squared half skin) and walls up to date for the current state
    and write the rates of the fluid particles. ``eos`` holds the fluids' Tait constants,
    ``band`` the allowed ``(lo, hi)`` of ``rho/rho0``. After :meth:`step`, ``moved2``, ``bad``, ``vmax``, ``amax`` hold
    the reductions of the final update.
    """

    def __init__(self, particles: Particles, evaluate: Callable, neighbours, lo: np.ndarray,
                 period: np.ndarray, eos: EosTable, band: tuple[float, float]) -> None:
        self.P = particles
        self.evaluate = evaluate
        self.nl = neighbours
        self.lo = lo
        self.period = period
        self.eos = eos
        self.band = (float(band[0]), float(band[1]))
        self.capacity = 0
        self.moved2 = np.inf
        self.bad = 0
        self.vmax = 0.0
        self.amax = 0.0
        self.resize()

    #: the per-particle stage buffers (they migrate with their particles)
    BUFFERS = ("x0", "u0", "rho0", "drho1", "du1", "ds1", "drho", "du", "ds")
    #: those of them with two components per particle
    VECTORS = ("x0", "u0", "du1", "ds1", "du", "ds")

    def resize(self) -> None:
        """(Re)allocate the stage buffers for the particles' capacity, keeping the rows
        they already hold."""
        cap = self.P.capacity
        if cap == self.capacity:
            return
        keep = min(cap, self.capacity)
        for name in self.BUFFERS:
            shape = (cap, 2) if name in self.VECTORS else (cap,)
            new = np.zeros(shape)
            if keep:
                new[:keep] = getattr(self, name)[:keep]
            setattr(self, name, new)
        self.capacity = cap

    def save(self) -> None:
        """Copy the current state into the ``*0`` buffers (start of a step)."""
        n = self.P.n
        self.x0[:n] = self.P.x[:n]
        self.u0[:n] = self.P.u[:n]
        self.rho0[:n] = self.P.rho[:n]

    def restore(self) -> None:
        """Put the state saved by :meth:`save` back."""
        n = self.P.n
        self.P.x[:n] = self.x0[:n]
        self.P.u[:n] = self.u0[:n]
        self.P.rho[:n] = self.rho0[:n]

    def _start(self) -> StepStart:
        return StepStart(self.x0, self.u0, self.rho0)

    def _rates1(self) -> Rates:
        return Rates(self.drho1, self.du1, self.ds1)

    def step(self, dt: float) -> None:
        """One full step of size ``dt`` (state checked by the caller via ``bad``)."""
        P = self.P
        nl = self.nl
        self.save()
        self.evaluate(dt, self.drho1, self.du1, self.ds1, self.moved2)
        # owned particles only (on several ranks the halo follows its owners); the arrays
        # are read after each evaluation, which may have migrated particles (and grown
        # every buffer): the named tuples are made afresh for each stage
        d2, bad = predict(P.n_own, dt, self._start(), self._rates1(), P.arrays(), self.lo,
                          self.period, nl.xref, nl.box, self.eos, self.band)
        self.evaluate(dt, self.drho, self.du, self.ds, d2)
        d2, bad2, vmax, amax = correct(P.n_own, dt, self._start(), self._rates1(),
                                       Rates(self.drho, self.du, self.ds), P.arrays(), self.lo,
                                       self.period, nl.xref, nl.box, self.eos, self.band)
        self.moved2, self.bad, self.vmax, self.amax = d2, bad2, vmax, amax

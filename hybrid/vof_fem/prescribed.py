r"""Prescribed-velocity flows for pure advection tests (no pressure solve).

A flow is a stream function separated in space and time,
``psi(x, t) = psi_s(x) g(t)``, with ``u = (-d psi/dy, d psi/dx)``. The volume crossing a
face ``a -> b`` (normal ``rot(b - a)``) over ``[t, t + dt]`` is exact and discretely
divergence free:

.. math::

    \Phi_f \delta t = (\psi_s(a) - \psi_s(b)) \, (G(t + \delta t) - G(t)),
    \qquad G' = g .

Scenes register their flow under the scene's name; the VoF builder switches to the
prescribed mode when the scene's name is registered here. Pure Python, no PETSc.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

Array = np.ndarray


@dataclass(frozen=True)
class PrescribedFlow:
    """``psi(x, t) = stream(x) g(t)``; ``velocity(x)`` the spatial part of ``u``.

    ``G`` is an antiderivative of ``g``; ``g_max`` bounds ``|g|`` (for the Courant dt).
    """

    stream: Callable[[Array], Array]
    velocity: Callable[[Array], Array]
    g: Callable[[float], float]
    G: Callable[[float], float]
    g_max: float = 1.0


PRESCRIBED: dict[str, PrescribedFlow] = {}


def register(name: str, flow: PrescribedFlow) -> PrescribedFlow:
    """Register ``flow`` for scene ``name`` (idempotent for the same object)."""
    if name in PRESCRIBED and PRESCRIBED[name] is not flow:
        raise RuntimeError(f"prescribed flow {name!r} registered twice")
    PRESCRIBED[name] = flow
    return flow


def trace_back(x: Array, flow: PrescribedFlow, t: float, dt: float) -> Array:
    """Departure points of ``x`` over ``[t, t + dt]``.

    With ``tau = G(t)`` the trajectories obey the autonomous ``dx/dtau = u_s(x)``;
    one classical Runge–Kutta step of ``-(G(t + dt) - G(t))`` integrates them back.
    """
    h = -(flow.G(t + dt) - flow.G(t))
    v = flow.velocity
    k1 = v(x)
    k2 = v(x + 0.5 * h * k1)
    k3 = v(x + 0.5 * h * k2)
    k4 = v(x + h * k3)
    return x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

r"""Prescribed-velocity flows for pure advection tests (no pressure solve).

A flow is a stream function separated in space and time,
``psi(x, t) = psi_s(x) g(t)``, with ``u = (-d psi/dy, d psi/dx)``. The volume crossing a
face ``a -> b`` (normal ``rot(b - a)``) over ``[t, t + dt]`` is exact and discretely
divergence free:

.. math::

    \Phi_f \delta t = (\psi_s(a) - \psi_s(b)) \, (G(t + \delta t) - G(t)),
    \qquad G' = g .

A scene declares its flow in :attr:`hybrid.scene.Scene.prescribed_flow` (a
:class:`~hybrid.scene.PrescribedFlow`); the VoF solver runs the prescribed mode when it
is set. Pure Python, no PETSc.
"""

from __future__ import annotations

import numpy as np

from hybrid.scene import PrescribedFlow

Array = np.ndarray

__all__ = ["PrescribedFlow", "trace_back"]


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

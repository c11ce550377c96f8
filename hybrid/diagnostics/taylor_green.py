r"""Taylor–Green decay: ``max |u|`` per series time, fitted decay rate, L1 error.

The exact decay of the velocity of the Taylor–Green vortex with wave number
``k = 2 pi / L`` in both directions is ``exp(-2 k^2 nu t)`` (``8 pi^2 / Re`` for
``L = U = 1``). ``finish`` returns

* ``decay_rate``: least-squares slope ``-d ln max|u| / dt`` over the recorded times,
* ``decay_rate_error``: ``|rate - 2 k^2 nu| / (2 k^2 nu)``,
* ``l1_velocity_error``: ``sum V | |u| - |u_exact| | / sum V |u_exact|`` at the last
  time, ``u_exact`` the initial field times ``exp(-2 k^2 nu t)`` at the current points,
* ``decay_rate_mode`` and ``decay_rate_mode_error``: the same fit for the amplitude of
  the Taylor–Green mode, ``A = sum V u . phi / sum V |phi|^2`` with ``phi`` the initial
  field (a least-squares projection over all particles, less noisy than a maximum).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hybrid.diagnostics.registry import analysis


def exact_speed(x: np.ndarray, t: float, nu: float, L: float = 1.0, U: float = 1.0) -> np.ndarray:
    """``|u|`` of the decaying Taylor–Green vortex at points ``x``."""
    k = 2.0 * np.pi / L
    s = U * np.exp(-2.0 * k * k * nu * t)
    ux = np.sin(k * x[:, 0]) * np.cos(k * x[:, 1])
    uy = -np.cos(k * x[:, 0]) * np.sin(k * x[:, 1])
    return s * np.hypot(ux, uy)


def tg_mode(x: np.ndarray, L: float = 1.0) -> np.ndarray:
    """The Taylor–Green velocity field of unit amplitude at points ``x``."""
    k = 2.0 * np.pi / L
    return np.column_stack([np.sin(k * x[:, 0]) * np.cos(k * x[:, 1]),
                            -np.cos(k * x[:, 0]) * np.sin(k * x[:, 1])])


def decay_rate(t: np.ndarray, umax: np.ndarray) -> float:
    """Least-squares slope of ``-ln umax`` against ``t``."""
    t = np.asarray(t, float)
    y = np.log(np.asarray(umax, float))
    A = np.column_stack([t, np.ones_like(t)])
    slope = np.linalg.lstsq(A, y, rcond=None)[0][0]
    return float(-slope)


@analysis("tg_decay")
class TGDecay:
    """Records ``umax`` (max |u| over fluid particles) at every series time."""

    def __init__(self, scene: Any, comm: Any) -> None:
        self.comm = comm
        f = scene.fluids[0]
        self.nu = f.mu / f.rho0
        self.L = scene.domain.size[0]
        self.U = 1.0
        k = 2.0 * np.pi / self.L
        self.rate_exact = 2.0 * k * k * self.nu

    def _max(self, v: float) -> float:
        if self.comm is None:
            return v
        from mpi4py import MPI

        return self.comm.allreduce(v, op=MPI.MAX)

    def _sum(self, v: float) -> float:
        return v if self.comm is None else self.comm.allreduce(v)

    def record(self, solver: Any) -> dict[str, float]:
        s = solver.sample()
        umax = float(np.max(np.hypot(s.u[:, 0], s.u[:, 1]))) if len(s.u) else 0.0
        phi = tg_mode(s.x, self.L)
        num = self._sum(float(np.sum(s.volume * np.einsum("ij,ij->i", s.u, phi))))
        den = self._sum(float(np.sum(s.volume * np.einsum("ij,ij->i", phi, phi))))
        return {"umax": self._max(umax), "umode": num / den if den > 0 else 0.0,
                "umax_exact": self.U * float(np.exp(-self.rate_exact * solver.t))}

    def finish(self, solver: Any, series: dict[str, list[float]]) -> dict[str, Any]:
        t = np.asarray(series.get("t", []), float)
        umax = np.asarray(series.get("umax", []), float)
        out: dict[str, Any] = {"decay_rate_exact": self.rate_exact}
        if len(t) >= 2 and np.all(umax > 0):
            rate = decay_rate(t, umax)
            out["decay_rate"] = rate
            out["decay_rate_error"] = abs(rate - self.rate_exact) / self.rate_exact
        else:
            out["decay_rate"] = None
            out["decay_rate_error"] = None
        amp = np.asarray(series.get("umode", []), float)
        if len(t) >= 2 and len(amp) == len(t) and np.all(amp > 0):
            rate = decay_rate(t, amp)
            out["decay_rate_mode"] = rate
            out["decay_rate_mode_error"] = abs(rate - self.rate_exact) / self.rate_exact
        s = solver.sample()
        ex = exact_speed(s.x, solver.t, self.nu, self.L, self.U)
        sp = np.hypot(s.u[:, 0], s.u[:, 1])
        num = self._sum(float(np.sum(s.volume * np.abs(sp - ex))))
        den = self._sum(float(np.sum(s.volume * ex)))
        out["l1_velocity_error"] = num / den if den > 0 else None
        return out

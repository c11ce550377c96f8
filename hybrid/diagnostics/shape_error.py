"""Shape error of pure advection tests (single vortex, Zalesak).

``E1 = sum_c |alpha_c(T) - alpha_c(0)| V_c`` over all cells (fluid 0), the relative
volume error ``|sum alpha(T) V - sum alpha(0) V| / sum alpha(0) V``, the extreme values
of ``alpha`` and the bounding clip count of the solver (cells clipped, volume clipped).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hybrid.diagnostics.registry import analysis


@analysis("shape_error")
class ShapeError:
    """Records ``alpha(0)`` at the first call, compares at the end."""

    def __init__(self, scene: Any, comm: Any) -> None:
        self.comm = comm
        self.alpha0: np.ndarray | None = None
        self.volume0 = 0.0

    def _alpha(self, solver: Any) -> tuple[np.ndarray, np.ndarray]:
        s = solver.sample()
        return s.alpha[:, 0].copy(), s.volume

    def record(self, solver: Any) -> dict[str, float]:
        a, v = self._alpha(solver)
        vol = self.comm.allreduce(float(np.sum(a * v)))
        if self.alpha0 is None:
            self.alpha0 = a
            self.volume0 = vol
        e1 = self.comm.allreduce(float(np.sum(np.abs(a - self.alpha0) * v)))
        return {"volume": vol, "E1": e1}

    def finish(self, solver: Any, series: dict[str, list[float]]) -> dict[str, Any]:
        from mpi4py import MPI

        a, v = self._alpha(solver)
        if self.alpha0 is None:
            self.record(solver)
        e1 = self.comm.allreduce(float(np.sum(np.abs(a - self.alpha0) * v)))
        vol = self.comm.allreduce(float(np.sum(a * v)))
        amin = self.comm.allreduce(float(a.min()) if len(a) else np.inf, op=MPI.MIN)
        amax = self.comm.allreduce(float(a.max()) if len(a) else -np.inf, op=MPI.MAX)
        return {
            "E1": e1,
            "volume_error": abs(vol - self.volume0) / self.volume0 if self.volume0 else 0.0,
            "alpha_min": amin,
            "alpha_max": amax,
            "clip_count": int(getattr(solver, "clip_count", 0)),
            "clip_volume": float(getattr(solver, "clip_volume", 0.0)),
        }

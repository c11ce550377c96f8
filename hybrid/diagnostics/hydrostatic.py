r"""Hydrostatic column: pressure against ``rho0 g (H - y)`` and containment.

``record`` gives ``p_error = max_i |p_i - rho0 g (H - y_i)| / (rho0 g H)`` over the fluid
particles and ``wall_gap``, the smallest distance of a particle to the tank's sides
(negative: it left the tank). ``finish`` returns the final ``pressure_error``, the
series' ``min_wall_gap`` and ``left_tank``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hybrid.diagnostics.registry import analysis


@analysis("hydrostatic_pressure")
class HydrostaticPressure:
    def __init__(self, scene: Any, comm: Any) -> None:
        self.comm = comm
        self.rho0 = scene.fluids[0].rho0
        self.g = float(np.hypot(*scene.physics.gravity))
        self.lo = np.asarray(scene.domain.lo, float)
        self.hi = np.asarray(scene.domain.hi, float)
        self.H = float(self.hi[1])

    def _red(self, v: float, op: str) -> float:
        if self.comm is None:
            return v
        from mpi4py import MPI

        return self.comm.allreduce(v, op=MPI.MAX if op == "max" else MPI.MIN)

    def record(self, solver: Any) -> dict[str, float]:
        s = solver.sample()
        ref = self.rho0 * self.g * (self.H - s.x[:, 1])
        err = float(np.max(np.abs(s.p - ref))) / (self.rho0 * self.g * self.H)
        gap = float(np.min(np.concatenate([s.x - self.lo, self.hi - s.x])))
        return {"p_error": self._red(err, "max"), "wall_gap": self._red(gap, "min")}

    def finish(self, solver: Any, series: dict[str, list[float]]) -> dict[str, Any]:
        last = self.record(solver)
        gaps = list(series.get("wall_gap", [])) + [last["wall_gap"]]
        return {"pressure_error": last["p_error"], "min_wall_gap": min(gaps),
                "left_tank": bool(min(gaps) < 0.0)}

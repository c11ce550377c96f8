"""Plane-wave diagnostics: the x-averaged pressure profile ``p(y)`` and its extrema."""

from __future__ import annotations

from typing import Any

import numpy as np

from hybrid.diagnostics.registry import analysis


def profile(sample: Any, edges: np.ndarray, comm: Any = None) -> np.ndarray:
    """Volume-weighted mean pressure in bins of ``y`` (reduced over ranks)."""
    y = sample.x[:, 1]
    w = np.histogram(y, bins=edges, weights=sample.volume)[0]
    pv = np.histogram(y, bins=edges, weights=sample.volume * sample.p)[0]
    if comm is not None and comm.size > 1:
        w, pv = comm.allreduce(w), comm.allreduce(pv)
    with np.errstate(invalid="ignore"):
        return pv / w


def centroid(y: np.ndarray, p: np.ndarray) -> float:
    r"""Centroid of the positive part of a profile, :math:`\sum_b y_b p_b^+ / \sum_b
    p_b^+` (empty bins left out): where a pulse is, also when its shape changes and its
    peak moves within it; NaN without a positive bin."""
    q = np.where(np.isfinite(p), np.maximum(p, 0.0), 0.0)
    total = q.sum()
    return float((q * y).sum() / total) if total > 0 else float("nan")


def arrival_shift(run: dict, reference: dict, c: float) -> float:
    """How far the pulse of ``run`` ends ahead of that of ``reference`` (both summaries
    of this analysis), as a share of the distance ``c t_end`` it travelled:
    ``(y_centroid_final - y_centroid_final_ref) / (c t_end)``."""
    return float((run["y_centroid_final"] - reference["y_centroid_final"])
                 / (c * run["t_end"]))


@analysis("pressure_profile")
class PressureProfile:
    """Records the peak of ``p(y)`` and its position, the centroid of the positive
    ``p(y)`` (:func:`centroid`), and the largest ``|p|`` below the lower coupled boundary
    behind the peak (the reflected wave) once the peak is past it.
    """

    def __init__(self, scene: Any, comm: Any) -> None:
        self.comm = comm
        lo, hi = scene.domain.lo[1], scene.domain.hi[1]
        n = int(round((hi - lo) / scene.resolution.cell))
        self.edges = np.linspace(lo, hi, n + 1)
        self.mid = 0.5 * (self.edges[1:] + self.edges[:-1])
        self.y_if = scene.regions.sph.lo[1] if scene.regions.sph is not None else 0.25
        self.profiles: list[np.ndarray] = []

    def record(self, solver: Any) -> dict[str, float]:
        p = profile(solver.sample(), self.edges, self.comm)
        self.profiles.append(p)
        i = int(np.nanargmax(p))
        behind = self.mid < min(self.mid[i] - 0.25, self.y_if - 0.05)
        refl = float(np.nanmax(np.abs(p[behind]))) if behind.any() else 0.0
        return {"p_peak": float(p[i]), "y_peak": float(self.mid[i]),
                "y_centroid": centroid(self.mid, p), "p_behind": refl}

    def finish(self, solver: Any, series: dict[str, list[float]]) -> dict[str, Any]:
        y = np.asarray(series["y_peak"])
        peak = np.asarray(series["p_peak"])
        behind = np.asarray(series["p_behind"])
        t = np.asarray(series["t"])
        inc = peak[y < self.y_if - 0.1]
        past = y > self.y_if + 0.2  # peak well inside the SPH band
        out = {"profile_y": self.mid.tolist(),
               "profiles": [p.tolist() for p in self.profiles],
               "incident_peak": float(inc.max()) if len(inc) else None,
               "reflected_peak": float(behind[past].max()) if past.any() else None}
        if out["incident_peak"] and out["reflected_peak"] is not None:
            out["reflection_ratio"] = out["reflected_peak"] / out["incident_peak"]
        sel = (y > -0.1) & (y < 0.6)
        if sel.sum() >= 3:
            out["wave_speed"] = float(np.polyfit(t[sel], y[sel], 1)[0])
        if "y_centroid" in series:
            out["y_centroid_final"] = float(series["y_centroid"][-1])
        return out

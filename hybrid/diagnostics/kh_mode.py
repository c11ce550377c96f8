r"""Kelvin–Helmholtz mode amplitude (McNally et al. 2012, as used by Tricco 2019).

For the interface at :math:`y_0`, over the half-domain holding it,

.. math::

    s = \sum_i v_{y,i} \sin(k x_i) e_i V_i,\quad
    c = \sum_i v_{y,i} \cos(k x_i) e_i V_i,\quad
    d = \sum_i e_i V_i,\quad e_i = \exp(-k |y_i - y_0|),

    M = 2 \sqrt{s^2 + c^2} / d ,

with :math:`k = 2\pi/L` (the seed prints :math:`2\pi L`; docs/method/README.md) and
:math:`V_i` the particle volume or the cell area. The linear growth rate is the
least-squares slope of :math:`\ln M` over :math:`t \in [0.4, 1.2]`; the inviscid
Rayleigh value for the seed's tanh profile is 3.5327.

The Rayleigh value is a bound only: the answer at ``Re = 1e4`` is the converged
incompressible reference of :mod:`hybrid.diagnostics.kh_reference` (growth 3.37),
against which a run with the reference's parameters gets ``M_error_upper`` and
``M_error_lower``.

The series also carries ``V_inner_above``: the volume of the ``inner`` fluid above
``y = 3L/4``, the seed band's upper edge, :math:`\sum_i \alpha_{inner,i} V_i` over
``y_i >= 3L/4``. It is the measure of the band-edge sheet (docs/method/coupling.md):
SPH-only carries about 0.003 L² there at ``t = 4``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hybrid.diagnostics import kh_reference
from hybrid.diagnostics.registry import analysis
from hybrid.solver import Sample

RAYLEIGH_RATE = 3.5327


def mode_sums(sample: Sample, y0: float, y_lo: float, y_hi: float, L: float) -> np.ndarray:
    """Local sums ``(s, c, d)`` over points with ``y_lo <= y < y_hi`` (this rank)."""
    x, y = sample.x[:, 0], sample.x[:, 1]
    sel = (y >= y_lo) & (y < y_hi)
    k = 2.0 * np.pi / L
    w = np.exp(-k * np.abs(y[sel] - y0)) * sample.volume[sel]
    vy = sample.u[sel, 1]
    return np.array([np.sum(vy * np.sin(k * x[sel]) * w), np.sum(vy * np.cos(k * x[sel]) * w),
                     np.sum(w)])


def volume_above(sample: Sample, y0: float, fluid: int = -1) -> float:
    """Local volume of fluid ``fluid`` (column of ``alpha``) at ``y >= y0`` (this rank)."""
    sel = sample.x[:, 1] >= y0
    return float(np.sum(sample.alpha[sel, fluid] * sample.volume[sel]))


def mode_amplitude(sums: np.ndarray) -> float:
    """``M = 2 sqrt(s^2 + c^2) / d`` from globally reduced sums."""
    s, c, d = sums
    return float(2.0 * np.hypot(s, c) / d) if d > 0 else float("nan")


def growth_rate(t: np.ndarray, M: np.ndarray, t0: float = 0.4, t1: float = 1.2) -> float:
    """Least-squares slope of ``ln M`` over ``t0 <= t <= t1`` (NaN if < 3 points)."""
    t, M = np.asarray(t, float), np.asarray(M, float)
    sel = (t >= t0 - 1e-12) & (t <= t1 + 1e-12) & (M > 0)
    if sel.sum() < 3:
        return float("nan")
    return float(np.polyfit(t[sel], np.log(M[sel]), 1)[0])


@analysis("kh_mode")
class KHMode:
    """Records ``M`` for the upper (y0 = L/2, over y in [0, L]) and the lower interface
    (y0 = -L/2, over y in [-L, 0]) and their mean, and ``V_inner_above`` (the inner
    fluid's volume above y = 3L/4); reports growth rate and M at t=1..4."""

    def __init__(self, scene: Any, comm: Any) -> None:
        self.comm = comm
        self.L = scene.domain.size[0]
        self.y_mid = 0.5 * (scene.domain.lo[1] + scene.domain.hi[1])
        self.lo, self.hi = scene.domain.lo[1], scene.domain.hi[1]
        ref = kh_reference.load()
        self.reference = ref if kh_reference.matches(scene, ref) else None

    def _reduce(self, v: np.ndarray) -> np.ndarray:
        if self.comm is None or self.comm.size == 1:
            return v
        from mpi4py import MPI

        out = np.empty_like(v)
        self.comm.Allreduce(v, out, op=MPI.SUM)
        return out

    def record(self, solver: Any) -> dict[str, float]:
        smp = solver.sample()
        L, ym = self.L, self.y_mid
        up = self._reduce(mode_sums(smp, ym + 0.5 * L, ym, self.hi + 1e-12, L))
        lo = self._reduce(mode_sums(smp, ym - 0.5 * L, self.lo - 1e-12, ym, L))
        above = self._reduce(np.array([volume_above(smp, ym + 0.75 * L)]))[0]
        m_up, m_lo = mode_amplitude(up), mode_amplitude(lo)
        return {"M": 0.5 * (m_up + m_lo), "M_upper": m_up, "M_lower": m_lo,
                "V_inner_above": float(above)}

    def finish(self, solver: Any, series: dict[str, list[float]]) -> dict[str, Any]:
        t = np.asarray(series.get("t", []))
        out: dict[str, Any] = {}
        for key in ("M", "M_upper", "M_lower"):
            M = np.asarray(series.get(key, []))
            out[f"growth_rate_{key}" if key != "M" else "growth_rate"] = growth_rate(t, M)
        M = np.asarray(series.get("M", []))
        out["M0"] = float(M[0]) if len(M) else float("nan")
        for tt in (1.0, 2.0, 3.0, 4.0):
            if len(t) and t[-1] >= tt - 1e-9:
                out[f"M_t{int(tt)}"] = float(np.interp(tt, t, M))
        out["rayleigh_rate"] = RAYLEIGH_RATE
        out.update(self._against_reference(t, series))
        return out

    def _against_reference(self, t: np.ndarray, series: dict[str, list[float]]) -> dict[str, Any]:
        """``M_error_upper``, ``M_error_lower`` and ``reference_growth_rate`` against the
        converged incompressible reference (:mod:`hybrid.diagnostics.kh_reference`), for a
        scene with the reference's parameters only; nothing otherwise."""
        if self.reference is None:
            return {}
        ref = self.reference
        out: dict[str, Any] = {"reference_growth_rate": ref.growth_rate}
        for which in ("upper", "lower"):
            M = np.asarray(series.get(f"M_{which}", []))
            err = ref.error(t, M, which) if len(M) == len(t) and len(t) else float("nan")
            if np.isfinite(err):
                out[f"M_error_{which}"] = err
        return out

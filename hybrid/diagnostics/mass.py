"""Mass bookkeeping per fluid: initial, final, net inflow and relative drift."""

from __future__ import annotations

from typing import Mapping


def mass_report(initial: Mapping[str, float], final: Mapping[str, float],
                inflow: Mapping[str, float] | None = None) -> dict:
    """``{"initial", "final", "inflow", "relative_error", "drift"}``, each per fluid.

    ``drift = (m_final - m_initial - inflow) / m_initial`` (signed; the mass that
    appeared or vanished other than through open boundaries, relative), and
    ``relative_error = |drift|``. A fluid with no initial mass reports the absolute
    value instead.
    """
    inflow = {k: 0.0 for k in initial} if inflow is None else dict(inflow)
    drift, rel = {}, {}
    for k, m0 in initial.items():
        d = final.get(k, 0.0) - m0 - inflow.get(k, 0.0)
        drift[k] = d / abs(m0) if m0 != 0 else d
        rel[k] = abs(drift[k])
    return {"initial": dict(initial), "final": dict(final), "inflow": inflow,
            "relative_error": rel, "drift": drift}

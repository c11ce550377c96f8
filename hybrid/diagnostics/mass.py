"""Mass bookkeeping per fluid: initial, final and relative drift."""

from __future__ import annotations

from typing import Mapping


def mass_report(initial: Mapping[str, float], final: Mapping[str, float]) -> dict:
    """``{"initial": {...}, "final": {...}, "relative_error": {...}}`` per fluid.

    The relative error is ``|m_final - m_initial| / m_initial`` (0 for a fluid that
    has no mass initially and none finally).
    """
    rel = {}
    for k, m0 in initial.items():
        m1 = final.get(k, 0.0)
        rel[k] = abs(m1 - m0) / abs(m0) if m0 != 0 else abs(m1)
    return {"initial": dict(initial), "final": dict(final), "relative_error": rel}

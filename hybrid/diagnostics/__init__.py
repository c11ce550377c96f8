"""Diagnostics: mass per fluid, KH mode amplitude, error norms, registered analyses."""

from __future__ import annotations

import importlib
import pkgutil

from hybrid.diagnostics.registry import ANALYSES, analysis, build

for _m in pkgutil.iter_modules(__path__):
    if _m.name != "registry":
        importlib.import_module(f"{__name__}.{_m.name}")

__all__ = ["ANALYSES", "analysis", "build"]

"""Named scenes. Every module in this package registers its scenes with ``@scene``."""

from __future__ import annotations

import importlib
import pkgutil

from hybrid.scenes.registry import SCENES, describe, get, make, parameters, parse_value, scene

for _m in pkgutil.iter_modules(__path__):
    if _m.name != "registry":
        importlib.import_module(f"{__name__}.{_m.name}")

__all__ = ["SCENES", "describe", "get", "make", "parameters", "parse_value", "scene"]

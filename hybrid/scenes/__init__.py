"""Named scenes. Every module in this package registers its scenes with ``@scene``."""

from __future__ import annotations

import importlib
import pkgutil

from hybrid.scenes.registry import (SCENE_FILES, SCENES, describe, get, load_file, make,
                                    parameters, parse_value, resolve, scene)

for _m in pkgutil.iter_modules(__path__):
    if _m.name != "registry":
        importlib.import_module(f"{__name__}.{_m.name}")

__all__ = ["SCENES", "SCENE_FILES", "describe", "get", "load_file", "make", "parameters",
           "parse_value", "resolve", "scene"]

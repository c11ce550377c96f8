"""Registry of named scenes: ``@scene`` registers a function ``(**params) -> Scene``.

Each scene function takes keyword arguments with type annotations and defaults; those
are the keys ``hybrid run NAME --set key=value`` accepts. The first docstring line is
what ``hybrid list`` prints.
"""

from __future__ import annotations

import inspect
from typing import Any, Callable

from hybrid.errors import ConfigError

SceneFunction = Callable[..., Any]
SCENES: dict[str, SceneFunction] = {}


def scene(name: str) -> Callable[[SceneFunction], SceneFunction]:
    """Register ``fn`` as the named scene ``name``."""

    def deco(fn: SceneFunction) -> SceneFunction:
        if name in SCENES:
            raise RuntimeError(f"scene {name!r} registered twice")
        SCENES[name] = fn
        fn.scene_name = name  # type: ignore[attr-defined]
        return fn

    return deco


def parameters(name: str) -> dict[str, inspect.Parameter]:
    """The ``--set`` keys of a scene with their defaults and annotations."""
    return dict(inspect.signature(get(name)).parameters)


def get(name: str) -> SceneFunction:
    if name not in SCENES:
        raise ConfigError(f"scene {name!r} is unknown; known scenes: {sorted(SCENES)}")
    return SCENES[name]


def describe(name: str) -> str:
    doc = inspect.getdoc(get(name)) or ""
    return doc.splitlines()[0] if doc else ""


_BOOL = {"true": True, "1": True, "yes": True, "false": False, "0": False, "no": False}


def parse_value(scene_name: str, key: str, text: str) -> Any:
    """Convert ``text`` to the type of parameter ``key`` (from annotation or default)."""
    params = parameters(scene_name)
    if key not in params:
        raise ConfigError(
            f"--set {key}={text}: scene {scene_name!r} has no parameter {key!r}; "
            f"allowed keys: {sorted(params)}"
        )
    p = params[key]
    kind = p.annotation if p.annotation is not inspect.Parameter.empty else type(p.default)
    if isinstance(kind, str):  # postponed annotations
        kind = {"int": int, "float": float, "str": str, "bool": bool}.get(kind, str)
    try:
        if kind is bool:
            if text.lower() not in _BOOL:
                raise ValueError
            return _BOOL[text.lower()]
        if kind is int:
            return int(text)
        if kind is float:
            return float(text)
        return kind(text)
    except (ValueError, TypeError):
        raise ConfigError(
            f"--set {key}={text}: {key!r} of scene {scene_name!r} takes a value of type "
            f"{getattr(kind, '__name__', kind)}, got {text!r}"
        ) from None


def make(name: str, overrides: dict[str, Any] | None = None) -> Any:
    """Build the named scene with ``overrides`` and record the parameters in it."""
    fn = get(name)
    params = parameters(name)
    values = {k: p.default for k, p in params.items()}
    for k, v in (overrides or {}).items():
        if k not in params:
            raise ConfigError(
                f"scene {name!r} has no parameter {k!r}; allowed keys: {sorted(params)}"
            )
        values[k] = v
    sc = fn(**values)
    return sc.replace(params=values)

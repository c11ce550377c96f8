"""Registry of named scenes: ``@scene`` registers a function ``(**params) -> Scene``.

Each scene function takes keyword arguments with type annotations and defaults; those
are the keys ``hybrid run NAME --set key=value`` accepts. The first docstring line is
what ``hybrid list`` prints.
"""

from __future__ import annotations

import hashlib
import inspect
from pathlib import Path
from typing import Any, Callable

from hybrid.errors import ConfigError

SceneFunction = Callable[..., Any]
SCENES: dict[str, SceneFunction] = {}
#: scene name -> the user's file that registered it (:func:`load_file`)
SCENE_FILES: dict[str, str] = {}


def scene(name: str) -> Callable[[SceneFunction], SceneFunction]:
    """Register ``fn`` as the named scene ``name``."""

    def deco(fn: SceneFunction) -> SceneFunction:
        if name in SCENES:
            raise RuntimeError(f"scene {name!r} registered twice")
        SCENES[name] = fn
        fn.scene_name = name  # type: ignore[attr-defined]
        return fn

    return deco


def load_file(path: str | Path) -> list[str]:
    """Run a user's scene file (a Python file whose functions carry ``@scene(name)``, as
    the package's own scenes do) and return the names it registered, in order.

    A file already loaded is not run again. A missing file, one that fails to import, or
    one that registers no scene is a :class:`ConfigError`.
    """
    import importlib.util
    import sys

    path = Path(path).resolve()
    known = [n for n, f in SCENE_FILES.items() if f == str(path)]
    if known:
        return known
    if path.suffix != ".py" or not path.is_file():
        raise ConfigError(f"scene file {str(path)!r}: no such Python file")
    module = f"hybrid_user_scene_{hashlib.sha256(str(path).encode()).hexdigest()[:12]}"
    spec = importlib.util.spec_from_file_location(module, path)
    before = set(SCENES)
    try:
        mod = importlib.util.module_from_spec(spec)
        sys.modules[module] = mod
        spec.loader.exec_module(mod)  # type: ignore[union-attr]
    except ConfigError:
        raise
    except Exception as exc:
        sys.modules.pop(module, None)
        for name in set(SCENES) - before:
            del SCENES[name]
        raise ConfigError(f"scene file {str(path)!r} fails to load: "
                          f"{type(exc).__name__}: {exc}") from exc
    names = [n for n in SCENES if n not in before]
    if not names:
        raise ConfigError(f"scene file {str(path)!r} registers no scene: decorate its scene "
                          f"function with @scene(\"name\") from hybrid.scenes")
    for n in names:
        SCENE_FILES[n] = str(path)
    return names


def resolve(target: str) -> str:
    """The scene name of ``target``: a registered name, or ``file.py`` / ``file.py:name``
    (the file is loaded; without ``:name`` it must register exactly one scene)."""
    file, _, name = target.partition(":") if ".py:" in target else (target, "", "")
    if not file.endswith(".py"):
        return target
    names = load_file(file)
    if name:
        if name not in names:
            raise ConfigError(f"scene file {file!r} has no scene {name!r}; it has {names}")
        return name
    if len(names) > 1:
        raise ConfigError(f"scene file {file!r} has several scenes {names}: name one, "
                          f"{file}:{names[0]}")
    return names[0]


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

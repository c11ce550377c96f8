"""Builder parameters: defaults, unknown keys and types, with errors naming the field."""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

from hybrid.errors import ConfigError

FIELD = "regions.mesh.params"


def resolve(builder: str, params: Mapping[str, Any], defaults: Mapping[str, Any]) -> dict:
    """Merge ``params`` over ``defaults``; reject keys the builder does not know."""
    unknown = sorted(set(params) - set(defaults))
    if unknown:
        raise ConfigError(
            f"{FIELD}[{unknown[0]!r}] is not a parameter of mesh builder {builder!r}; "
            f"allowed: {sorted(defaults)}"
        )
    return {**defaults, **dict(params)}


def positive_int(builder: str, key: str, value: Any) -> int:
    """``value`` as an int >= 1 (an integral float is accepted)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(builder, key, value, "an integer >= 1")
    if not math.isfinite(value) or value != int(value) or value < 1:
        _fail(builder, key, value, "an integer >= 1")
    return int(value)


def positive_float(builder: str, key: str, value: Any) -> float:
    """``value`` as a finite float > 0."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(builder, key, value, "a finite number > 0")
    if not math.isfinite(value) or value <= 0:
        _fail(builder, key, value, "a finite number > 0")
    return float(value)


def choice(builder: str, key: str, value: Any, allowed: Sequence[Any]) -> Any:
    """``value`` if it is one of ``allowed``."""
    if value not in allowed:
        _fail(builder, key, value, f"one of {list(allowed)}")
    return value


def point(builder: str, key: str, value: Any) -> tuple[float, float]:
    """``value`` as a finite 2-tuple of floats."""
    try:
        x, y = (float(v) for v in value)
    except (TypeError, ValueError):
        _fail(builder, key, value, "a pair of numbers (x, y)")
    if not (math.isfinite(x) and math.isfinite(y)):
        _fail(builder, key, value, "a pair of finite numbers (x, y)")
    return x, y


def cell_count(builder: str, key: str, value: Any, length: float, size: float,
               tol: float = 1e-9) -> int:
    """Number of cells of size ``size`` in ``length``; it must be an integer.

    ``key`` and ``value`` name the parameter that set ``size`` (for the message).
    """
    n = length / size
    if abs(n - round(n)) > tol * max(1.0, n) or round(n) < 1:
        _fail(
            builder,
            key,
            value,
            f"the cell size {size:.9g} must divide the length {length:.9g} into whole "
            f"cells (got {n:.9g} cells)",
        )
    return int(round(n))


def _fail(builder: str, key: str, value: Any, allowed: str) -> None:
    raise ConfigError(
        f"{FIELD}[{key!r}] = {value!r} is not allowed for mesh builder {builder!r}: {allowed}"
    )


def require(builder: str, key: str, value: Any, ok: bool, allowed: str) -> None:
    """Raise the builder's ConfigError for ``key`` unless ``ok``."""
    if not ok:
        _fail(builder, key, value, allowed)

"""``summary.json``: the results contract of the README, written atomically."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

REQUIRED = ("scene", "scene_hash", "mode", "n_particles", "n_cells", "steps", "t_end",
            "wall_s", "mass", "mass_drift", "stable", "failure")


def _clean(v: Any) -> Any:
    """JSON has no NaN/inf: write them as null."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {str(k): _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    if hasattr(v, "item") and callable(v.item):  # numpy scalar
        return _clean(v.item())
    return v


def write_json_atomic(path: Path, data: dict[str, Any]) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(_clean(data), indent=2, sort_keys=False, allow_nan=False))
    os.replace(tmp, path)


def write_summary(directory: Path, summary: dict[str, Any]) -> Path:
    """Check the contract's keys and write ``directory/summary.json``."""
    missing = [k for k in REQUIRED if k not in summary]
    if missing:
        raise KeyError(f"summary lacks required keys {missing}")
    path = Path(directory) / "summary.json"
    write_json_atomic(path, summary)
    return path

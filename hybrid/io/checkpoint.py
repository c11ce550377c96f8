"""Checkpoints: the full state of a run, written atomically, and restart from it.

A checkpoint is one file, ``DIR/checkpoint/state.npz``: every NumPy array and number of
the solver's state objects, and a JSON record (scene name and parameters, time, step,
the run loop's counters and the series so far). It is written to a temporary file and
renamed, so a run killed while writing leaves the previous checkpoint intact; a copy of
the record goes to ``meta.json`` for people.

The state objects of each mode are listed in :data:`PARTS` (attribute paths from the
solver); their arrays are restored in place, so arrays shared between objects stay
shared. Compiled kernels, PETSc objects and meshes are rebuilt from the scene. On
several ranks each rank writes and reads its own ``state.RANK.npz`` (for the SPH: its
particles, halo copies and halo send lists), and the record holds the number of ranks:
a run resumes on as many ranks as wrote it.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from hybrid.errors import ConfigError

PARTS: dict[str, tuple[str, ...]] = {
    "sph": ("", "particles", "integrator", "nl", "halo"),
    "vof": ("", "flow", "flow.pressure"),
    "coupled": ("", "exchange", "sph", "sph.particles", "sph.integrator", "sph.nl",
                "sph.halo", "outer.vof", "outer.vof.flow", "outer.vof.flow.pressure",
                "outer.state"),
}
SCALARS = (bool, int, float, np.integer, np.floating, np.bool_)


def _get(obj: Any, path: str) -> Any:
    for name in filter(None, path.split(".")):
        obj = getattr(obj, name, None)
        if obj is None:
            return None
    return obj


def capture(solver: Any) -> dict[str, np.ndarray]:
    """Copies of every array and number attribute of the solver's state objects."""
    out: dict[str, np.ndarray] = {}
    for path in PARTS[solver.mode]:
        obj = _get(solver, path)
        if obj is None:
            continue
        for name, val in vars(obj).items():
            if isinstance(val, np.ndarray) and val.dtype != object:
                out[f"{path}:{name}"] = val.copy()
            elif isinstance(val, SCALARS):
                out[f"{path}:{name}"] = np.asarray(val)
    return out


def restore(solver: Any, arrays: dict[str, np.ndarray]) -> None:
    """Put a :func:`capture` back (in place where the shapes agree)."""
    for key, val in arrays.items():
        path, name = key.split(":", 1)
        obj = _get(solver, path)
        if obj is None:
            raise ConfigError(f"--resume: the checkpoint holds {key!r}, but this solver has "
                              f"no part {path!r} (written by another version or mode?)")
        if not hasattr(obj, name):  # state created lazily during a run
            setattr(obj, name, val.copy() if val.ndim else val.item())
            continue
        cur = getattr(obj, name)
        if isinstance(cur, np.ndarray):
            if cur.shape == val.shape and cur.dtype == val.dtype:
                np.copyto(cur, val)
            else:
                setattr(obj, name, val.copy())
        elif val.ndim:  # an array where the fresh solver has none yet (None until first use)
            setattr(obj, name, val.copy())
        else:
            setattr(obj, name, type(cur)(val.item()) if isinstance(cur, SCALARS) else val.item())


def write(directory: Path, solver: Any, meta: dict[str, Any], rank: int = 0) -> Path:
    """Write this rank's checkpoint of ``solver`` with ``meta`` into
    ``directory/checkpoint/state.RANK.npz``."""
    d = Path(directory) / "checkpoint"
    d.mkdir(parents=True, exist_ok=True)
    tmp = d / f"state.{rank}.tmp.npz"
    record = json.dumps(meta)
    np.savez(tmp, __meta__=np.array(record), **capture(solver))
    os.replace(tmp, d / f"state.{rank}.npz")
    if rank == 0:
        (d / "meta.json").write_text(record)
    return d


def clear(directory: Path) -> None:
    """Remove the checkpoint files in ``directory`` (a fresh run starts clean)."""
    d = Path(directory) / "checkpoint"
    if d.is_dir():
        for f in d.iterdir():
            if f.name.startswith("state.") or f.name == "meta.json":
                f.unlink()


def read_meta(directory: Path) -> dict[str, Any]:
    """The record of the checkpoint in ``directory`` (scene name and parameters...)."""
    return read(directory)[0]


def read(directory: Path, rank: int = 0) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """``(meta, arrays)`` of this rank's checkpoint in ``directory`` (a results folder)."""
    path = Path(directory) / "checkpoint" / f"state.{rank}.npz"
    if not path.exists():
        raise ConfigError(f"--resume {directory}: no checkpoint there (expected {path})")
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files if k != "__meta__"}
        meta = json.loads(str(z["__meta__"]))
    return meta, arrays

"""``series.csv``: one row per recorded time, one column per quantity."""

from __future__ import annotations

import csv
from pathlib import Path


def write_series(path: Path, series: dict[str, list[float]]) -> Path:
    """Write columns ``series`` (equal lengths; ``t`` first when present) as CSV."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    keys = (["t"] if "t" in series else []) + [k for k in series if k != "t"]
    n = len(series[keys[0]]) if keys else 0
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(keys)
        for i in range(n):
            w.writerow([repr(float(series[k][i])) for k in keys])
    return path


def read_series(path: Path) -> dict[str, list[float]]:
    """Read a ``series.csv`` back into columns."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    keys = rows[0]
    return {k: [float(r[j]) for r in rows[1:]] for j, k in enumerate(keys)}

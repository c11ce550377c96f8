"""Particles as VTU (meshio), one file per output, readable by ParaView."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np


def write_particles(path: Path, x: np.ndarray, point_data: Mapping[str, np.ndarray]) -> Path:
    """Write points ``x`` (N, 2) as VTK vertex cells with ``point_data``.

    Vectors of shape (N, 2) are padded to 3 components, as ParaView expects.
    """
    import meshio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    n = len(x)
    pts = np.zeros((n, 3))
    pts[:, : x.shape[1]] = x
    data = {}
    for k, v in point_data.items():
        v = np.asarray(v)
        if v.ndim == 2 and v.shape[1] == 2:
            v = np.column_stack([v, np.zeros(n)])
        data[k] = v
    cells = [("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))]
    meshio.write(str(path), meshio.Mesh(pts, cells, point_data=data))
    return path

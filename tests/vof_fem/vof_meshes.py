"""Test meshes built with dolfinx alone (no gmsh), with left/right/bottom/top tags."""

from __future__ import annotations

import numpy as np
from mpi4py import MPI

GROUPS = {"left": 1, "right": 2, "bottom": 3, "top": 4}


def rectangle(n: int, cell: str = "quad", lo=(0.0, 0.0), hi=(1.0, 1.0), ny: int | None = None,
              comm=MPI.COMM_WORLD, diagonal: str = "right"):
    """(mesh, facet_tags, groups) of a rectangle with ``n x ny`` cells."""
    from dolfinx.mesh import (CellType, GhostMode, create_rectangle, locate_entities_boundary,
                              meshtags, DiagonalType)

    ct = CellType.quadrilateral if cell == "quad" else CellType.triangle
    kw = {} if cell == "quad" else {"diagonal": getattr(DiagonalType, diagonal)}
    mesh = create_rectangle(comm, [np.array(lo), np.array(hi)], [n, ny or n], ct,
                            ghost_mode=GhostMode.shared_facet, **kw)
    tdim = mesh.topology.dim
    mesh.topology.create_connectivity(tdim - 1, tdim)
    tol = 1e-12
    sides = {
        "left": lambda x: np.isclose(x[0], lo[0], atol=tol),
        "right": lambda x: np.isclose(x[0], hi[0], atol=tol),
        "bottom": lambda x: np.isclose(x[1], lo[1], atol=tol),
        "top": lambda x: np.isclose(x[1], hi[1], atol=tol),
    }
    idx, val = [], []
    for name, f in sides.items():
        fac = locate_entities_boundary(mesh, tdim - 1, f)
        idx.append(fac)
        val.append(np.full(len(fac), GROUPS[name], dtype=np.int32))
    idx = np.concatenate(idx)
    val = np.concatenate(val)
    idx, keep = np.unique(idx, return_index=True)
    tags = meshtags(mesh, tdim - 1, idx.astype(np.int32), val[keep])
    return mesh, tags, dict(GROUPS)

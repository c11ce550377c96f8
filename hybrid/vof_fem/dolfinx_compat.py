"""Every dolfinx-version-specific call of hybrid, in one place (written for 0.5.2).

The rest of the code calls these functions and never dolfinx's changing API directly,
so a move to dolfinx 0.9 (Debian 13) is this file. Each function says what changes.

Summary of the 0.5 -> 0.9 differences handled here
--------------------------------------------------
- ``gmshio.model_to_mesh`` takes ``partitioner=create_cell_partitioner(
  GhostMode.shared_facet)`` in 0.9 (the default ghost mode became ``none``).
- ``fem.FunctionSpace(mesh, ("DG", 0))`` -> ``fem.functionspace(mesh, ("DG", 0))``.
- ``u.vector`` -> ``u.x.petsc_vec``.
- ``SparsityPattern.assemble()`` -> ``.finalize()``; ``cpp.la.petsc.create_matrix``
  -> ``dolfinx.cpp.la.petsc.create_matrix`` (same) with the pattern finalised.
- The C++ mesh wrapped by the Python ``Mesh``: ``mesh._mesh`` -> ``mesh._cpp_object``.
- ``geometry.dofmap`` is an ``AdjacencyList`` here, a 2D ``ndarray`` in 0.9.
- ``geometry.BoundingBoxTree(mesh, dim)`` -> ``geometry.bb_tree(mesh, dim)``;
  ``compute_collisions`` -> ``compute_collisions_points``.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from mpi4py import MPI

import dolfinx
from dolfinx import cpp, fem, geometry
from dolfinx.io import gmshio

VERSION: tuple[int, ...] = tuple(int(v) for v in dolfinx.__version__.split(".")[:3])


# ---------------------------------------------------------------------------- mesh
def model_to_mesh(model: Any, comm: MPI.Comm, rank: int = 0, gdim: int = 2) -> tuple:
    """A distributed mesh with ghost mode ``shared_facet`` from the gmsh model on ``rank``.

    Returns
    -------
    (mesh, cell_tags, facet_tags)

    Notes
    -----
    0.5.2: ``shared_facet`` is the default. 0.9: pass
    ``partitioner=dolfinx.mesh.create_cell_partitioner(GhostMode.shared_facet)``.
    """
    return gmshio.model_to_mesh(model, comm, rank, gdim=gdim)


def cpp_mesh(mesh: Any) -> Any:
    """The C++ mesh behind a Python ``Mesh`` (0.9: ``mesh._cpp_object``)."""
    return mesh._mesh


def cell_geometry_dofs(mesh: Any) -> np.ndarray:
    """Geometry node indices of every local cell, shape (num_cells, nodes per cell).

    0.5.2: ``geometry.dofmap`` is an AdjacencyList; 0.9: already a 2D array.
    """
    dofmap = mesh.geometry.dofmap
    num_cells = len(dofmap.offsets) - 1
    return dofmap.array.reshape(num_cells, -1)


def entities_to_geometry(mesh: Any, dim: int, entities: np.ndarray,
                         orient: bool = False) -> np.ndarray:
    """Geometry node indices of mesh entities, shape (len(entities), nodes per entity).

    0.9: ``cpp.mesh.entities_to_geometry(mesh._cpp_object, dim, entities, orient)``.
    """
    ent = np.ascontiguousarray(entities, dtype=np.int32)
    return cpp.mesh.entities_to_geometry(cpp_mesh(mesh), dim, ent, orient)


def connectivity(mesh: Any, d0: int, d1: int) -> Any:
    """Topology connectivity ``d0 -> d1`` (created if missing); ``.links``, ``.array``."""
    mesh.topology.create_connectivity(d0, d1)
    return mesh.topology.connectivity(d0, d1)


def tag_entities(tags: Any, value: int) -> np.ndarray:
    """Local entity indices of ``tags`` with ``value`` (0.9: ``tags.find(value)``)."""
    return np.asarray(tags.indices[tags.values == value], dtype=np.int32)


# ------------------------------------------------------------------ function spaces
def dg0_space(mesh: Any) -> fem.FunctionSpace:
    """Cell-wise constant space (0.9: ``fem.functionspace(mesh, ("DG", 0))``)."""
    return fem.FunctionSpace(mesh, ("DG", 0))


def petsc_vector(u: fem.Function) -> Any:
    """The PETSc vector of a Function (0.9: ``u.x.petsc_vec``)."""
    return u.vector


def cell_to_dof(space: fem.FunctionSpace) -> np.ndarray:
    """DG-0 dof of every local cell (the dofmap may be renumbered).

    0.5.2: ``dofmap.list`` is an AdjacencyList with one dof per cell; 0.9: a 2D array
    (``dofmap.list[:, 0]``).
    """
    dofs = np.asarray(space.dofmap.list.array, dtype=np.int32)
    imap = space.mesh.topology.index_map(space.mesh.topology.dim)
    if len(dofs) != imap.size_local + imap.num_ghosts:
        raise ValueError("cell_to_dof: not a scalar DG-0 space")
    return dofs


# ----------------------------------------------------------------- linear algebra
def sparsity_pattern(comm: MPI.Comm, index_map: Any, rows: np.ndarray, cols: np.ndarray) -> Any:
    """A finalised square sparsity pattern on ``index_map`` with the (row, col) entries.

    Local indices (owned and ghost). 0.9: ``sp.finalize()`` instead of ``sp.assemble()``.
    """
    sp = cpp.la.SparsityPattern(comm, [index_map, index_map], [1, 1])
    rows = np.asarray(rows, dtype=np.int32)
    cols = np.asarray(cols, dtype=np.int32)
    order = np.argsort(rows, kind="stable")
    rows, cols = rows[order], cols[order]
    starts = np.flatnonzero(np.r_[True, rows[1:] != rows[:-1]])
    for a, b in zip(starts, np.r_[starts[1:], len(rows)]):
        sp.insert(rows[a:a + 1], np.unique(cols[a:b]))  # one row, its columns
    sp.assemble()
    return sp


def create_matrix(comm: MPI.Comm, pattern: Any) -> Any:
    """Preallocated PETSc matrix with the local-to-global map set (``setValuesLocal``)."""
    return cpp.la.petsc.create_matrix(comm, pattern)


# ------------------------------------------------------------------------ search
def bounding_box_tree(mesh: Any, dim: int) -> Any:
    """Bounding-box tree of all local entities of ``dim`` (0.9: ``geometry.bb_tree``)."""
    return geometry.BoundingBoxTree(mesh, dim)


def colliding_cells(mesh: Any, tree: Any, points: np.ndarray) -> Sequence[np.ndarray]:
    """Local cells containing each point (a list of arrays, empty if none).

    0.9: ``geometry.compute_collisions_points(tree, points)``.
    """
    pts = np.zeros((len(points), 3))
    pts[:, : np.shape(points)[1]] = points
    candidates = geometry.compute_collisions(tree, pts)
    hits = geometry.compute_colliding_cells(mesh, candidates, pts)
    return [hits.links(i) for i in range(len(pts))]

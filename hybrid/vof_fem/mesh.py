"""The VoF mesh: built by a ``meshes`` builder on rank 0, distributed by dolfinx.

:func:`load_mesh` turns a :class:`hybrid.scene.MeshSpec` into :class:`MeshData` (mesh,
cell and facet tags, physical group names). The helpers give geometric quantities of
tagged facets and of cells, on the local (owned by default) entities.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from mpi4py import MPI

from hybrid.errors import ConfigError
from hybrid.scene import MeshSpec
from hybrid.vof_fem import dolfinx_compat as compat

#: boundary-node order of each cell type's geometry dofs (dolfinx numbering)
_CYCLIC = {"triangle": [0, 1, 2], "quadrilateral": [0, 1, 3, 2]}


@dataclass
class MeshData:
    """A distributed VoF mesh with its tags.

    Attributes
    ----------
    mesh : dolfinx.mesh.Mesh
        Ghost mode ``shared_facet``.
    cell_tags, facet_tags : dolfinx MeshTags
        Physical group tags of cells and boundary facets.
    groups : dict
        Physical group name -> tag (tags distinct across dimensions).
    """

    mesh: Any
    cell_tags: Any
    facet_tags: Any
    groups: dict[str, int]

    @property
    def comm(self) -> MPI.Comm:
        return self.mesh.comm

    def tag(self, group: str) -> int:
        """The physical tag of ``group``; ConfigError naming the known groups otherwise."""
        if group not in self.groups:
            raise ConfigError(
                f"mesh group {group!r} does not exist; allowed: {sorted(self.groups)}"
            )
        return self.groups[group]


def load_mesh(spec: MeshSpec, comm: MPI.Comm = MPI.COMM_WORLD) -> MeshData:
    """Build ``spec`` with gmsh on rank 0 and distribute it over ``comm``.

    A bad builder name or parameter raises :class:`ConfigError` on every rank (another
    builder failure a RuntimeError on the other ranks).
    """
    from meshes import BUILDERS, gmsh_model, physical_groups

    if spec.builder not in BUILDERS:
        raise ConfigError(
            f"regions.mesh.builder = {spec.builder!r} is not allowed: one of {sorted(BUILDERS)}"
        )
    if comm.rank != 0:
        groups, error = comm.bcast(None, root=0)
        if error is not None:
            bad_input, message = error
            raise (ConfigError if bad_input else RuntimeError)(message)
        mesh, ct, ft = compat.model_to_mesh(None, comm, 0, gdim=2)
        return MeshData(mesh, ct, ft, groups)
    with gmsh_model("mesh") as model:
        try:
            BUILDERS[spec.builder](model, spec.params)
        except Exception as exc:  # every rank must leave, not wait in bcast
            message = f"mesh builder {spec.builder!r}: {exc}"
            comm.bcast((None, (isinstance(exc, ConfigError), message)), root=0)
            raise
        groups = {name: tag for name, (_, tag) in physical_groups(model).items()}
        comm.bcast((groups, None), root=0)
        mesh, ct, ft = compat.model_to_mesh(model, comm, 0, gdim=2)
    return MeshData(mesh, ct, ft, groups)


# ------------------------------------------------------------------------ facets
def group_facets(meshdata: MeshData, group: str, owned: bool = True) -> np.ndarray:
    """Sorted local indices of the facets tagged ``group`` (owned ones by default)."""
    facets = np.sort(compat.tag_entities(meshdata.facet_tags, meshdata.tag(group)))
    if owned:
        facets = facets[facets < meshdata.mesh.topology.index_map(1).size_local]
    return facets


def facet_vertices(meshdata: MeshData, facets: np.ndarray) -> np.ndarray:
    """End points of ``facets`` (local indices), shape (n, 2, gdim)."""
    mesh = meshdata.mesh
    gdim = mesh.geometry.dim
    if len(facets) == 0:
        return np.zeros((0, 2, gdim))
    nodes = compat.entities_to_geometry(mesh, 1, facets)
    return mesh.geometry.x[nodes][:, :, :gdim]


def facet_lengths(meshdata: MeshData, group: str, owned: bool = True) -> np.ndarray:
    """Lengths of the facets of ``group``, in :func:`group_facets` order."""
    v = facet_vertices(meshdata, group_facets(meshdata, group, owned))
    return np.linalg.norm(v[:, 1] - v[:, 0], axis=1)


def facet_midpoints(meshdata: MeshData, group: str, owned: bool = True) -> np.ndarray:
    """Midpoints of the facets of ``group``, in :func:`group_facets` order, (n, gdim)."""
    v = facet_vertices(meshdata, group_facets(meshdata, group, owned))
    return 0.5 * (v[:, 0] + v[:, 1])


def boundary_facet_cells(meshdata: MeshData, facets: np.ndarray) -> np.ndarray:
    """The one local cell adjacent to each boundary facet."""
    conn = compat.connectivity(meshdata.mesh, 1, meshdata.mesh.topology.dim)
    cells = np.empty(len(facets), dtype=np.int32)
    for i, f in enumerate(facets):
        links = conn.links(f)
        if len(links) != 1:
            raise ValueError(f"facet {f} is not a boundary facet ({len(links)} cells)")
        cells[i] = links[0]
    return cells


# ------------------------------------------------------------------------- cells
def owned_cells(meshdata: MeshData) -> np.ndarray:
    """Local indices of the cells this rank owns."""
    n = meshdata.mesh.topology.index_map(meshdata.mesh.topology.dim).size_local
    return np.arange(n, dtype=np.int32)


def cell_vertices(meshdata: MeshData, cells: np.ndarray | None = None) -> np.ndarray:
    """Vertices of ``cells`` (owned by default) in counter-/clockwise order, (n, k, gdim)."""
    mesh = meshdata.mesh
    cells = owned_cells(meshdata) if cells is None else np.asarray(cells)
    order = _CYCLIC[mesh.topology.cell_type.name]
    dofs = compat.cell_geometry_dofs(mesh)[cells][:, order]
    return mesh.geometry.x[dofs][:, :, : mesh.geometry.dim]


def cell_areas(meshdata: MeshData, cells: np.ndarray | None = None) -> np.ndarray:
    """Areas of ``cells`` (owned by default) by the shoelace formula."""
    v = cell_vertices(meshdata, cells)
    x, y = v[..., 0], v[..., 1]
    return 0.5 * np.abs(np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1))


def cell_centroids(meshdata: MeshData, cells: np.ndarray | None = None) -> np.ndarray:
    """Area centroids of ``cells`` (owned by default), (n, 2)."""
    v = cell_vertices(meshdata, cells)
    x, y = v[..., 0], v[..., 1]
    xn, yn = np.roll(x, -1, axis=1), np.roll(y, -1, axis=1)
    cross = x * yn - xn * y
    a = 0.5 * np.sum(cross, axis=1)
    cx = np.sum((x + xn) * cross, axis=1) / (6 * a)
    cy = np.sum((y + yn) * cross, axis=1) / (6 * a)
    return np.column_stack([cx, cy])

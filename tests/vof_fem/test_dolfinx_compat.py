"""The dolfinx 0.5 compatibility layer: dofs, matrices and point location, rank-agnostic."""

from __future__ import annotations

import numpy as np
import pytest
from mpi4py import MPI
from petsc4py import PETSc

from hybrid.scene import MeshSpec
from hybrid.vof_fem import dolfinx_compat as compat
from hybrid.vof_fem import mesh as vm

pytestmark = pytest.mark.mpi
COMM = MPI.COMM_WORLD


@pytest.fixture(scope="module")
def square():
    return vm.load_mesh(MeshSpec("unit_square", {"n": 8}), COMM)


def test_cell_to_dof_matches_the_dofmap(square):
    V = compat.dg0_space(square.mesh)
    dofs = compat.cell_to_dof(V)
    assert np.array_equal(dofs, [V.dofmap.cell_dofs(c)[0] for c in range(len(dofs))])
    assert compat.petsc_vector(__import__("dolfinx").fem.Function(V)).getSize() == 64


def test_graph_laplacian_is_rank_independent(square):
    """Face-neighbour graph Laplacian of the 8 x 8 cells, each face added once by the
    rank owning it: its Frobenius norm^2 is sum(deg^2) + 2 * (interior faces)."""
    m = square.mesh
    imap = m.topology.index_map(2)
    conn = compat.connectivity(m, 1, 2)
    n_local = imap.size_local + imap.num_ghosts
    pairs = [conn.links(f) for f in range(m.topology.index_map(1).size_local)
             if len(conn.links(f)) == 2]
    ab = np.array(pairs, dtype=np.int32).reshape(-1, 2)
    diag = np.arange(n_local, dtype=np.int32)
    rows = np.concatenate([diag, ab[:, 0], ab[:, 1]])
    cols = np.concatenate([diag, ab[:, 1], ab[:, 0]])
    A = compat.create_matrix(COMM, compat.sparsity_pattern(COMM, imap, rows, cols))
    for p in pairs:
        idx = p.astype(np.int32)
        A.setValuesLocal(idx, idx, np.array([[1.0, -1.0], [-1.0, 1.0]]), addv=PETSc.InsertMode.ADD)
    A.assemble()
    ones = A.createVecRight()
    ones.set(1.0)
    y = A.createVecLeft()
    A.mult(ones, y)
    assert y.norm() < 1e-13
    deg = np.full((8, 8), 4)
    deg[0, :] -= 1
    deg[-1, :] -= 1
    deg[:, 0] -= 1
    deg[:, -1] -= 1
    assert A.norm(PETSc.NormType.FROBENIUS) ** 2 == pytest.approx((deg**2).sum() + 2 * 112)


def test_colliding_cells_locates_centroids(square):
    cells = vm.owned_cells(square)
    c = vm.cell_centroids(square, cells)
    tree = compat.bounding_box_tree(square.mesh, 2)
    hits = compat.colliding_cells(square.mesh, tree, c)
    assert all(list(h) == [k] for h, k in zip(hits, cells))
    outside = compat.colliding_cells(square.mesh, tree, np.array([[2.0, 2.0]]))
    assert len(outside[0]) == 0

"""XDMF output of the VoF fields: the DG-0 Functions carry each cell's value (through
the dofmap, not the cell index), and the file holds the four fields."""

import numpy as np
import pytest
from mpi4py import MPI


@pytest.fixture(scope="module")
def solver():
    from vof_meshes import kh_solver

    _, s = kh_solver(4)
    rng = np.random.default_rng(MPI.COMM_WORLD.rank)
    n = s.fv.n_own
    s.alpha[:n] = rng.uniform(0.0, 1.0, n)
    s.p[:n] = rng.normal(size=n)
    s.u[:n] = rng.normal(size=(n, 2))
    return s


@pytest.mark.mpi
def test_functions_integrate_to_the_cell_sums(solver):
    """int alpha y dx and int u . x dx of the Functions equal sum_c alpha_c y_c V_c and
    sum_c u_c . x_c V_c (the exact integral of a DG-0 field times a linear function):
    a cell's value must sit at its own dof."""
    import ufl
    from dolfinx import fem

    from hybrid.vof_fem.output import DG0Fields

    f = DG0Fields(solver.mesh)
    f.fill(solver)
    fv, n = solver.fv, solver.fv.n_own
    x = ufl.SpatialCoordinate(solver.mesh)
    comm = solver.comm
    got_a = comm.allreduce(fem.assemble_scalar(fem.form(f.alpha * x[1] * ufl.dx)))
    got_u = comm.allreduce(fem.assemble_scalar(fem.form(ufl.dot(f.u, x) * ufl.dx)))
    want_a = comm.allreduce(float(np.sum(solver.alpha[:n] * fv.cy[:n] * fv.vol[:n])))
    want_u = comm.allreduce(float(np.sum((solver.u[:n, 0] * fv.cx[:n]
                                          + solver.u[:n, 1] * fv.cy[:n]) * fv.vol[:n])))
    assert got_a == pytest.approx(want_a, rel=1e-12)
    assert got_u == pytest.approx(want_u, rel=1e-12, abs=1e-14)


@pytest.mark.mpi
def test_write_xdmf_holds_the_four_fields(solver, tmp_path_factory):
    import h5py

    from hybrid.vof_fem.output import write_xdmf

    d = tmp_path_factory.mktemp("xdmf") if MPI.COMM_WORLD.rank == 0 else None
    d = MPI.COMM_WORLD.bcast(d)
    path = write_xdmf(solver, d / "fields", 3)
    assert path.name == "vof_00003.xdmf"
    MPI.COMM_WORLD.barrier()
    text = path.read_text()
    for name in ("alpha", "p", "rho", "u"):
        assert f'Name="{name}"' in text
    with h5py.File(path.with_suffix(".h5"), "r") as h5:
        names = set(h5["Function"])
        assert names == {"alpha", "p", "rho", "u"}
        alpha = np.concatenate([np.ravel(v) for v in h5["Function/alpha"].values()])
    want = np.sort(np.concatenate(MPI.COMM_WORLD.allgather(solver.alpha[: solver.fv.n_own])))
    np.testing.assert_array_equal(np.sort(alpha), want)

"""XDMF output of the VoF fields as DG-0 dolfinx Functions (ParaView reads it).

``alpha`` (fluid 0), ``p``, ``rho`` and ``u`` live in DG-0 spaces; the DG-0 dof of a
cell comes from the dofmap (it is not the cell index). One file per call,
``fields/vof_<index>.xdmf`` with its ``.h5``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


class DG0Fields:
    """DG-0 Functions of a solver, with the owned-cell -> dof map (built once)."""

    def __init__(self, mesh: Any) -> None:
        import ufl
        from dolfinx import fem

        from hybrid.vof_fem import dolfinx_compat as dc

        self.V = dc.dg0_space(mesh)
        self.W = fem.FunctionSpace(mesh, ufl.VectorElement("DG", mesh.ufl_cell(), 0))
        n_own = mesh.topology.index_map(mesh.topology.dim).size_local
        self.dof = dc.cell_to_dof(self.V)[:n_own]
        dmw = self.W.dofmap
        self.wdof = np.array([dmw.cell_dofs(c)[0] for c in range(n_own)], dtype=np.int64)
        self.alpha = fem.Function(self.V, name="alpha")
        self.p = fem.Function(self.V, name="p")
        self.rho = fem.Function(self.V, name="rho")
        self.u = fem.Function(self.W, name="u")

    def fill(self, solver: Any) -> None:
        n = solver.fv.n_own
        self.alpha.x.array[self.dof] = solver.alpha[:n]
        self.p.x.array[self.dof] = solver.p[:n]
        self.rho.x.array[self.dof] = solver.rho[:n]
        bs = 2
        arr = self.u.x.array.reshape(-1, bs)
        arr[self.wdof] = solver.u[:n]
        for f in (self.alpha, self.p, self.rho, self.u):
            f.x.scatter_forward()


def write_xdmf(solver: Any, directory: Path, index: int) -> Path:
    """Write the solver's fields to ``directory/vof_<index>.xdmf``; return the path."""
    from dolfinx.io import XDMFFile

    if solver._dg0 is None:
        solver._dg0 = DG0Fields(solver.mesh)
    f = solver._dg0
    f.fill(solver)
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"vof_{index:05d}.xdmf"
    with XDMFFile(solver.comm, str(path), "w") as xdmf:
        xdmf.write_mesh(solver.mesh)
        for fn in (f.alpha, f.p, f.rho, f.u):
            xdmf.write_function(fn, solver.t)
    return path

"""Geometric VoF on a dolfinx mesh with an implicit PETSc pressure system.

``build(scene, comm)`` loads the scene's mesh and returns a
:class:`~hybrid.vof_fem.solver.VoFSolver`. Importing this package imports neither
dolfinx nor PETSc (SPH-only runs never load them); :func:`build` does.
"""

from __future__ import annotations

from typing import Any


def build(scene: Any, comm: Any = None) -> Any:
    """The VoF solver of ``scene`` on ``comm`` (default ``MPI.COMM_WORLD``)."""
    from mpi4py import MPI

    from hybrid.errors import ConfigError
    from hybrid.vof_fem.mesh import load_mesh
    from hybrid.vof_fem.solver import VoFSolver

    comm = MPI.COMM_WORLD if comm is None else comm
    if scene.regions.mesh is None:
        raise ConfigError("regions.mesh = None is not allowed: the VoF solver needs a mesh")
    md = load_mesh(scene.regions.mesh, comm)
    return VoFSolver(scene, comm, md.mesh, md.facet_tags, md.groups)


__all__ = ["build"]

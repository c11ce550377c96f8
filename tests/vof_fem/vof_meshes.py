"""Test meshes built with dolfinx alone (no gmsh), with left/right/bottom/top tags,
and small scene factories for the VoF tests."""

from __future__ import annotations

import numpy as np
from mpi4py import MPI

GROUPS = {"left": 1, "right": 2, "bottom": 3, "top": 4}
SIDES = tuple(GROUPS)


def rectangle(n: int, cell: str = "quad", lo=(0.0, 0.0), hi=(1.0, 1.0), ny: int | None = None,
              comm=MPI.COMM_WORLD, diagonal: str = "right"):
    """(mesh, facet_tags, groups) of a rectangle with ``n x ny`` cells."""
    from dolfinx.mesh import (CellType, DiagonalType, GhostMode, create_rectangle,
                              locate_entities_boundary, meshtags)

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


def kh_solver(n: int, ratio: float = 1.0, comm=MPI.COMM_WORLD, cell: str = "quad"):
    """(scene, VoFSolver) of the lead's KH scene (mode vof) on a dolfinx mesh of the same
    box, ``n x 2n`` cells."""
    import hybrid.scenes as S
    from hybrid.vof_fem.solver import VoFSolver

    sc = S.make("kelvin_helmholtz", {"mode": "vof", "resolution": 3 * n,
                                     "density_ratio": ratio})
    mesh, tags, groups = rectangle(n, cell, lo=(0, -1), hi=(1, 1), ny=2 * n, comm=comm)
    return sc, VoFSolver(sc, comm, mesh, tags, groups)


def zero_velocity(x):
    return np.zeros((len(x), 2))


def layers_scene(n: int, dt: float, steps: int, g: float = 9.81):
    """Still water/air layers (density ratio 1000) under gravity with walls."""
    from hybrid.scene import (Domain, Fluid, Initial, MeshSpec, Physics, Regions,
                              Resolution, Scene, Time)

    rl, rh = 1.0, 1000.0

    def p0(x):
        y = x[:, 1]
        return np.where(y > 0.5, rl * g * (1 - y), rl * g * 0.5 + rh * g * (0.5 - y))

    sc = Scene(
        name="still_layers", domain=Domain((0, 0), (1, 1)),
        fluids=(Fluid("water", rh, 1500.0, 7.0, 1e-3), Fluid("air", rl, 340.0, 1.4, 1.8e-5)),
        initial=Initial(fluid=lambda x: np.where(x[:, 1] < 0.5, "water", "air"),
                        velocity=zero_velocity, pressure=p0),
        regions=Regions(mesh=MeshSpec("unit_square", {}), boundaries={k: "wall" for k in SIDES}),
        resolution=Resolution(dx=1 / n), time=Time(t_end=steps * dt, dt=dt),
        physics=Physics(gravity=(0, -g)))
    return sc, p0


def pulse_scene(n: int, c: float = 1.0, cfl: float = 0.25, t_end: float = 0.25,
                amp: float = 1e-4):
    """Gaussian pressure pulse in a periodic channel of 4 cells height."""
    from hybrid.scene import Domain, Fluid, Initial, MeshSpec, Regions, Resolution, Scene, Time

    return Scene(
        name="acoustic_pulse", domain=Domain((0, 0), (1, 4 / n), (True, True)),
        fluids=(Fluid("gas", 1.0, c, 1.0, 0.0),),
        initial=Initial(fluid="gas", velocity=zero_velocity,
                        pressure=lambda x: amp * np.exp(-((x[:, 0] - 0.5) ** 2) / 0.005)),
        regions=Regions(mesh=MeshSpec("periodic_box", {}),
                        boundaries={k: "periodic" for k in SIDES}),
        resolution=Resolution(dx=1 / n), time=Time(t_end=t_end, dt=cfl / n / c))


def channel_scene(gamma: float = 1.0):
    """Unit-square channel, fluid ``old`` moving at u = (1, 0), fluid ``in`` to be fed
    through the ``left`` (coupled) side; ``right`` Dirichlet, slip top and bottom."""
    import numpy as np

    from hybrid.scene import (Domain, Fluid, Initial, MeshSpec, Regions, Resolution, Scene,
                              Time)

    return Scene(name="channel", domain=Domain((0, 0), (1, 1)),
                 fluids=(Fluid("in", 1.0, 10.0, gamma), Fluid("old", 1.0, 10.0, gamma)),
                 initial=Initial(fluid="old",
                                 velocity=lambda x: np.tile([1.0, 0.0], (len(x), 1))),
                 regions=Regions(mesh=MeshSpec("unit_square", {}),
                                 boundaries={"left": "coupled", "right": "dirichlet",
                                             "bottom": "slip", "top": "slip"}),
                 resolution=Resolution(dx=1 / 16, h_over_dx=1.0),
                 time=Time(t_end=0.3, courant=0.5))

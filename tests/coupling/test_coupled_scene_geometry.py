"""Segments and ghosts of the named coupled Kelvin-Helmholtz scene (seed IV layout)."""

from __future__ import annotations

import numpy as np
import pytest
from mpi4py import MPI

import hybrid.scenes  # noqa: F401  (registers the named scenes)
from hybrid.coupling.ghosts import ghosts_for_scene
from hybrid.coupling.segments import build_segments
from hybrid.scenes.registry import get
from hybrid.vof_fem import mesh as vm

pytestmark = pytest.mark.mpi
COMM = MPI.COMM_WORLD


def test_kelvin_helmholtz_coupled_geometry():
    scene = get("kelvin_helmholtz")(resolution=60).validate()
    dx, H = scene.resolution.dx, scene.resolution.H
    md = vm.load_mesh(scene.regions.mesh, COMM)
    seg = build_segments(md, dx, scene.regions.sph, scene.regions.coupled)
    assert seg.total == 2 * 60  # both band edges, one segment per particle column
    assert COMM.allreduce(seg.area.sum()) == pytest.approx(2.0 * scene.domain.size[0])
    g = ghosts_for_scene(md, scene)
    assert len(g) == 2 * 3 * 60  # H / dx = 3 rows on each side
    # ghosts continue the particle lattice: every ghost is a lattice point of the domain
    k = (g.x - np.asarray(scene.domain.lo)) / dx - 0.5
    np.testing.assert_allclose(k, np.rint(k), atol=1e-9)
    # and the band is exactly (0, H] on the VoF side of each coupled curve
    assert g.distance.max() <= H and g.distance.min() > 0
    assert np.all(scene.regions.sph.signed_distance(g.x) > 0)
    assert COMM.allreduce(len(g.owned)) == len(g)


def test_an_sph_region_reaching_walls_has_ghosts_along_the_coupled_side_only():
    """An SPH box against three walls of a tank and coupled to the VoF along x = 0.5:
    the ghost band stops at the walls (their particles are the outside there), and the
    fluid at rest stays at rest with its mass."""
    import numpy as np

    from hybrid.run import run
    from hybrid.scene import (Box, Domain, Fluid, Initial, MeshSpec, Output, Regions,
                              Resolution, Scene, Time)

    sc = Scene(name="coupled_tank", domain=Domain((0.0, 0.0), (1.0, 1.0), (False, False)),
               fluids=(Fluid("water", 1.0, 10.0, 7.0, 0.01),),
               initial=Initial("water", lambda x: np.zeros_like(x)),
               regions=Regions(sph=Box((0.5, 0.0), (1.0, 1.0)),
                               mesh=MeshSpec("rectangle", {"x0": 0.0, "x1": 0.5, "y0": 0.0,
                                                           "y1": 1.0, "nx": 4, "ny": 8}),
                               coupled="right",
                               boundaries={"left": "wall", "bottom": "wall", "top": "wall",
                                           "right": "coupled"}),
               resolution=Resolution(dx=1.0 / 24), time=Time(t_end=0.2),
               output=Output(every=0.0, series_every=0.05))
    r = run(sc, out=None, quiet=True)
    assert r.summary["stable"]
    g = r.solver.ghost_x
    assert len(g) and g[:, 0].max() < 0.5 and g[:, 1].min() > 0.0 and g[:, 1].max() < 1.0
    assert np.abs(r.solver.sample().u).max() < 1e-12
    assert abs(r.summary["mass_drift"]["water"]) < 1e-12

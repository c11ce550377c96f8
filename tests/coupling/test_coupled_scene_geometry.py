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

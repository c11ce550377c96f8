"""The VoF solver's views for diagnostics: the sample covers the owned cells once (their
areas tile the box), fractions sum to one, the masses are the phase masses, the counts
global; a prescribed-flow scene builds no pressure equation."""

import numpy as np
import pytest
from mpi4py import MPI


@pytest.mark.mpi
def test_sample_mass_and_counts_of_the_kh_box():
    from vof_meshes import kh_solver

    comm = MPI.COMM_WORLD
    sc, s = kh_solver(8, ratio=2.0)
    smp = s.sample()
    n = s.fv.n_own
    assert len(smp.x) == n and smp.alpha.shape == (n, 2)
    assert comm.allreduce(float(smp.volume.sum())) == pytest.approx(2.0, rel=1e-13)
    np.testing.assert_allclose(smp.alpha.sum(axis=1), 1.0, rtol=0, atol=1e-15)
    assert np.all((smp.alpha >= 0.0) & (smp.alpha <= 1.0))
    assert s.counts() == {"n_particles": 0, "n_cells": 128,
                          "vof_mass_clipped": {"outer": 0.0, "inner": 0.0}}
    # the masses are the phase masses alpha_k rho_k V, summed over the ranks
    m = s.mass()
    rho_k = [f.rho0 for f in sc.fluids]
    for k, name in enumerate(s.fluid_names):
        want = comm.allreduce(float(np.sum(smp.alpha[:, k] * smp.volume))) * rho_k[k]
        assert m[name] == pytest.approx(want, rel=1e-3)  # the initial density is rho(p)
    # the sample is a copy
    smp.u[:] = 7.0
    assert not np.any(s.u[:n] == 7.0)


@pytest.mark.mpi
def test_prescribed_flow_builds_no_pressure_equation():
    from hybrid.scenes import make
    from hybrid.vof_fem import build

    s = build(make("single_vortex", {"n": 16}), MPI.COMM_WORLD)
    assert s.flow is None and s.prescribed is not None
    smp = s.sample()
    np.testing.assert_array_equal(smp.p, 0.0)
    # velocity = the prescribed field at the centroids, at t = 0
    np.testing.assert_allclose(smp.u, s.prescribed.velocity(smp.x) * s.prescribed.g(0.0),
                               rtol=1e-15)

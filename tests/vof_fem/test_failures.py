"""Failure paths: NaN, alpha out of bounds, KSP divergence (reason code), negative
density, density band; restore_last_good puts back the last good state."""

import numpy as np
import pytest
from mpi4py import MPI

from hybrid.errors import ConfigError, SolverFailure
from hybrid.vof_fem.solver import VoFSolver

COMM = MPI.COMM_SELF


def _kh(n=8):
    import hybrid.scenes as S
    from vof_meshes import rectangle

    sc = S.make("kelvin_helmholtz", {"mode": "vof", "resolution": 3 * n, "density_ratio": 2.0})
    mesh, tags, groups = rectangle(n, "quad", lo=(0, -1), hi=(1, 1), ny=2 * n, comm=COMM)
    return VoFSolver(sc, COMM, mesh, tags, groups)


def test_nan_velocity_stops_with_location_and_restores():
    s = _kh()
    s.advance(0.01)
    good_u, good_t, good_step = s.u.copy(), s.t, s.step_index
    s.u[3, 0] = np.nan
    with pytest.raises(SolverFailure, match=r"VoF step 2 \(from t = 0\.01\): pressure KSP "
                                            r"diverged with reason -9 \(DIVERGED_NANORINF\)"):
        s.advance(0.01)
    s.restore_last_good()
    assert s.t == good_t and s.step_index == good_step
    np.testing.assert_array_equal(s.u[:3], good_u[:3])
    assert np.isnan(s.u[3, 0])  # restored to the state before the failing step
    s.u[3] = good_u[3]
    s.advance(0.01)  # and it runs on


def test_nan_alpha_stops_with_cell_location():
    import hybrid.scenes as S
    from vof_meshes import rectangle

    sc = S.make("single_vortex", {"n": 16})
    mesh, tags, groups = rectangle(16, comm=COMM)
    s = VoFSolver(sc, COMM, mesh, tags, groups)
    s.alpha[5] = np.nan
    with pytest.raises(SolverFailure, match=r"VoF step 1, t = .*: alpha = nan in cell at \("):
        s.advance(s.stable_dt())


def test_alpha_out_of_bounds_stops():
    import hybrid.scenes as S
    from vof_meshes import rectangle

    sc = S.make("single_vortex", {"n": 16})
    mesh, tags, groups = rectangle(16, comm=COMM)
    s = VoFSolver(sc, COMM, mesh, tags, groups)
    s.alpha[0] = -0.5  # a corner cell among empty ones: nothing can fill it
    with pytest.raises(SolverFailure, match=r"alpha \(below 0\) = "):
        s.advance(s.stable_dt())
    s.restore_last_good()
    assert s.alpha[0] == -0.5 and s.step_index == 0


def test_ksp_divergence_reports_reason_code():
    from petsc4py import PETSc

    s = _kh()
    ksp = s.flow.pressure.ksp
    ksp.setTolerances(rtol=1e-30, atol=1e-300, max_it=1)
    with pytest.raises(SolverFailure, match=r"pressure KSP diverged with reason -3 "
                                            r"\(DIVERGED_MAX_IT\)"):
        s.advance(0.01)
    assert PETSc.KSP.ConvergedReason.DIVERGED_MAX_IT == -3


def test_negative_density_stops():
    s = _kh()
    s.flow.p[:] = -1e6  # far below the Tait law's limit -rho0 c^2 / gamma
    with pytest.raises(SolverFailure, match=r"density of (outer|inner) \(negative"):
        s.advance(0.01)


def test_density_band_stops():
    s = _kh()
    s.flow.p[:] = 50.0  # rho/rho0 = (1 + 50 * 7 / 100)^(1/7) = 1.2 ... within band
    s.advance(1e-4)
    s.flow.p[: s.fv.n_own] = 5e3  # (1 + 350)^(1/7) = 2.31 > 2
    with pytest.raises(SolverFailure, match=r"outside physics.density_band"):
        s.flow._eos()
        s.check()


def test_set_dirichlet_rejects_wrong_kind_and_shape():
    s = _kh()
    with pytest.raises(ConfigError, match="no Dirichlet/wall faces"):
        s.set_dirichlet("left", p=0.0)


def test_coupled_facet_of_wrong_length_is_rejected():
    from hybrid.scene import Domain, Fluid, Initial, MeshSpec, Regions, Resolution, Scene, Time
    from vof_meshes import SIDES, rectangle, zero_velocity

    sc = Scene(name="coupled_check", domain=Domain((0, 0), (1, 1)),
               fluids=(Fluid("w", 1.0, 10.0),),
               initial=Initial(fluid="w", velocity=zero_velocity),
               regions=Regions(mesh=MeshSpec("unit_square", {}),
                               boundaries={**{k: "wall" for k in SIDES}, "top": "coupled"}),
               resolution=Resolution(dx=1 / 24, h_over_dx=3.0), time=Time(t_end=1.0))
    mesh, tags, groups = rectangle(8, comm=COMM)  # facets 1/8 = 3 dx: accepted
    VoFSolver(sc, COMM, mesh, tags, groups)
    mesh, tags, groups = rectangle(10, comm=COMM)  # facets 1/10: rejected
    with pytest.raises(ConfigError, match=r"'top'.*\(coupled\): the facet at \(.*, 1\) is 0\.1 "
                                          r"long, not Δx"):
        VoFSolver(sc, COMM, mesh, tags, groups)

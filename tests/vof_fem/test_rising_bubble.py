"""The rising bubble of Hysing et al. (2009) in the VoF against their TP2D values, and the
viscous step at density ratio 1000."""

import json

import numpy as np

import pytest
from mpi4py import MPI

from hybrid.scenes import make
from hybrid.scenes.rising_bubble import REFERENCE

KEYS = ("circularity_min", "rise_velocity_max", "centroid_y_final")


def _run(tmp_path, **kw):
    from hybrid.run import run

    out = MPI.COMM_WORLD.bcast(str(tmp_path))
    run(make("rising_bubble", {"output_dt": 0.0, **kw}), out, comm=MPI.COMM_WORLD, quiet=True)
    return json.load(open(f"{out}/summary.json"))


@pytest.mark.parametrize("resolution, tol", [
    pytest.param(40, 0.015),
    pytest.param(80, 0.01, marks=pytest.mark.slow),
])
def test_case_1_against_tp2d(tmp_path, resolution, tol):
    """Measured at h = 1/40: circularity -0.24 %, rise velocity -0.64 %, centroid -0.07 %;
    at 1/80 -0.005 %, -0.04 %, -0.07 % (docs/validation/rising_bubble.md); the project's
    goal at h = 1/80 is 1 %."""
    s = _run(tmp_path, case=1, resolution=resolution)
    assert s["stable"]
    for k in KEYS:
        assert s[k] == pytest.approx(REFERENCE[1][k], rel=tol), k
    assert max(abs(v) for v in s["mass_drift"].values()) < 1e-12


CASE_2 = ("rise_velocity_max", "rise_velocity_second", "centroid_y_final")


@pytest.mark.parametrize("resolution, tols", [
    pytest.param(40, (0.025, 0.08, 0.03)),
    pytest.param(80, (0.012, 0.055, 0.02), marks=pytest.mark.slow),
])
def test_case_2_against_tp2d(tmp_path, resolution, tols):
    """Density ratio 1000: the two velocity peaks and the centroid, measured at h = 1/40
    -1.75 %, -7.1 %, -2.4 % and at 1/80 -0.77 %, -4.8 %, -1.5 % (the project's goal of
    2 % on the second peak is not met; docs/method/vof.md, "The cell's viscosity")."""
    s = _run(tmp_path, case=2, resolution=resolution)
    assert s["stable"]
    for k, tol in zip(CASE_2, tols):
        assert s[k] == pytest.approx(REFERENCE[2][k], rel=tol), k
    assert max(abs(v) for v in s["mass_drift"].values()) < 1e-12


def test_case_2_is_stable_where_the_fluids_viscosity_alone_would_not_bound_the_step(tmp_path):
    """Density ratio 1000, viscosity ratio 100: next to the interface the predictor's
    ``mu_f / rho_c`` is above the fluids' largest ``nu``; on the fluids' ``nu`` the run
    blew up within 4 steps (negative gas density)."""
    s = _run(tmp_path, case=2, resolution=40, t_end=0.02, series_dt=0.01)
    assert s["stable"], s["failure"]


def test_the_mixture_viscous_rate_is_the_predictors_stiffness():
    """Case 2 at t = 0: the largest ``sum_f mu_f L / (delta rho_c V)`` (harmonic face
    viscosity) lies above the fluids' ``nu`` bound and bounds the step."""
    from hybrid import vof_fem
    from hybrid.vof_fem import momentum as mo
    from hybrid.vof_fem.flow import VISCOUS_FACTOR, mixture_viscous_rate

    sc = make("rising_bubble", {"case": 2, "resolution": 40}).validate()
    S = vof_fem.build(sc, MPI.COMM_SELF)
    F, fv = S.flow, S.fv
    mu = F._mu()
    mu_f = np.empty(len(fv.fo))
    mo.face_harmonic(mu, fv.fo, fv.fn, fv.fw, mu_f)
    rate = mixture_viscous_rate(fv, mu_f, mu[fv.bc], F.bd.viscous, F.rho)
    nu_max = max(f.mu / f.rho0 for f in sc.fluids)
    assert rate > 4.0 * nu_max * 40**2  # a square cell's Laplacian on the fluids' nu
    assert S.stable_dt() <= VISCOUS_FACTOR / rate * (1 + 1e-12)

"""Balanced-force surface tension of the VoF on the static droplet (Laplace's law):
pressure jump, spurious currents and phase masses at density ratios 1 and 1000, the
capillary step, and 2 ranks against one (the droplet, and the liquid sheet's curvature
at its inlet and outlet)."""

import json

import numpy as np
import pytest
from mpi4py import MPI

from hybrid.scenes import make


def _run(tmp_path, **kw):
    from hybrid.run import run

    out = MPI.COMM_WORLD.bcast(str(tmp_path))
    run(make("static_droplet", {"mode": "vof", "series_dt": 0.01, **kw}),
        out, comm=MPI.COMM_WORLD, quiet=True)
    return json.load(open(f"{out}/summary.json"))


@pytest.mark.parametrize("resolution, ratio, t_end, dp_max, ca_max", [
    pytest.param(16, 1.0, 0.1, 2e-4, 1e-6),
    pytest.param(16, 1000.0, 0.05, 2e-4, 1e-6),
    pytest.param(32, 1.0, 0.5, 1e-4, 1e-6, marks=pytest.mark.slow),
    pytest.param(32, 1000.0, 0.5, 1e-4, 1e-6, marks=pytest.mark.slow),
])
def test_the_droplet_holds_laplace_and_stays_at_rest(tmp_path, resolution, ratio, t_end,
                                                     dp_max, ca_max):
    """La = 12000. Measured (docs/validation/static_droplet.md): D = 32 cells to t = 0.5,
    ratio 1: jump error 3.9e-7, Ca 2.8e-8; ratio 1000: 1.5e-6, 9.9e-8. The bounds are the
    project's goals (1 %, Ca 1e-6) or tighter; a mode that grows after t ~ 1.2 at ratio 1
    (Ca 5e-6 at t = 2, docs/method/vof.md) is outside these runs."""
    s = _run(tmp_path, resolution=resolution, density_ratio=ratio, t_end=t_end)
    assert s["stable"]
    assert s["dp_error"] < dp_max
    assert s["ca_max"] < ca_max
    assert max(abs(v) for v in s["mass_drift"].values()) < 1e-12


def test_the_capillary_step_bounds_the_vof_step():
    from hybrid import vof_fem
    from hybrid.scene import capillary_dt
    from hybrid.vof_fem.flow import CAPILLARY_FACTOR

    sc = make("static_droplet", {"resolution": 16}).validate()
    S = vof_fem.build(sc, MPI.COMM_WORLD)
    h = 1.0 / 40
    assert S.stable_dt() == pytest.approx(CAPILLARY_FACTOR * capillary_dt(1.0, h, 1.0),
                                          rel=1e-12)
    # no surface tension: no such limit (the step is the Courant one, much longer)
    S0 = vof_fem.build(sc.replace(physics=type(sc.physics)()), MPI.COMM_WORLD)
    assert S0.stable_dt() > 10 * S.stable_dt()


@pytest.mark.mpi
def test_two_ranks_equal_one_on_the_droplet():
    """40 steps of the droplet at ratio 1000 on the world communicator and on one rank:
    the pressure jump agrees to 1e-10, the largest velocity (the spurious current, 1e-5
    of the capillary velocity sqrt(sigma / (rho D)) = 1.6) to 1e-11 of that velocity."""
    from hybrid import vof_fem
    from hybrid.diagnostics.laplace import Laplace

    sc = make("static_droplet", {"resolution": 16, "density_ratio": 1000.0}).validate()
    out = []
    for comm in (MPI.COMM_WORLD, MPI.COMM_SELF):
        S = vof_fem.build(sc, comm)
        dt = S.stable_dt()
        for _ in range(40):
            S.advance(dt)
        out.append(Laplace(sc, comm).record(S))
    (a, b) = out
    assert a["dp"] == pytest.approx(b["dp"], rel=1e-10)
    u_sigma, mu, sigma = 1.58, sc.fluids[0].mu, sc.physics.surface_tension
    assert a["ca"] == pytest.approx(b["ca"], abs=1e-11 * u_sigma * mu / sigma)
    assert a["ca"] > 0


@pytest.mark.mpi
def test_two_ranks_fit_the_sheet_curvature_of_one():
    """4 VoF steps of the liquid sheet (periodic sides, inlet and outlet, the sheet
    thinner than a cell) on the world communicator and on one rank: the pressure solves
    differ by their tolerance (1e-10 of p), and the curvature of every cell, gathered
    by its centre, agrees to 1e-6 / h. The cells at the inlet and the outlet, whose
    stencils of two columns do not determine the circle, once followed that round-off
    to ``kappa h`` of 3e-4."""
    from hybrid import vof_fem

    sc = make("liquid_sheet", {"mode": "vof", "resolution": 24, "sigma": 1e-4,
                               "output_dt": 0.0}).validate()
    out = []
    for comm in (MPI.COMM_WORLD, MPI.COMM_SELF):
        S = vof_fem.build(sc, comm)
        for _ in range(4):
            S.advance(S.stable_dt())
        fv, n = S.fv, S.fv.n_own
        rows = np.column_stack([fv.cx[:n], fv.cy[:n], S.flow.curvature()[:n]])
        rows = np.concatenate(comm.allgather(rows))
        out.append(rows[np.lexsort((np.round(rows[:, 0], 9), np.round(rows[:, 1], 9)))])
    (a, b) = out
    np.testing.assert_array_equal(a[:, :2], b[:, :2])
    h = 3.0 / 24
    assert np.max(np.abs(b[:, 2])) * h > 1e-3  # the sheet has curvature
    assert np.max(np.abs(a[:, 2] - b[:, 2])) * h < 1e-6

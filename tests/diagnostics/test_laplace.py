"""Laplace's law analysis: the pressure jump between the liquid core and the gas far
from the interface, judged at the radius of the liquid's volume, and the capillary
number of the spurious currents."""

from types import SimpleNamespace

import numpy as np
import pytest

from hybrid.diagnostics.laplace import Laplace
from hybrid.solver import Sample

SIGMA, MU, R, H = 0.7, 0.1, 0.25, 1.0 / 64


def _scene():
    return SimpleNamespace(physics=SimpleNamespace(surface_tension=SIGMA),
                           fluids=(SimpleNamespace(mu=MU), SimpleNamespace(mu=0.01)),
                           domain=SimpleNamespace(lo=(0.0, 0.0), hi=(1.0, 1.0)),
                           resolution=SimpleNamespace(dx=H, cell=H),
                           regions=SimpleNamespace(mesh=None))


def _solver(dp: float, u_max: float):
    """Cells of ``H`` on the unit square; liquid (fraction 1) inside ``r = R``, the
    volume fraction of a cut cell from 8 x 8 sub-samples; pressure ``dp`` inside the
    interface, 0 outside; one point moving at ``u_max``."""
    g = (np.arange(64) + 0.5) * H
    x = np.array(np.meshgrid(g, g)).reshape(2, -1).T
    s = (np.arange(8) + 0.5) / 8 - 0.5
    sub = np.array(np.meshgrid(s, s)).reshape(2, -1).T * H
    a = np.mean(np.hypot(x[:, None, 0] + sub[None, :, 0] - 0.5,
                         x[:, None, 1] + sub[None, :, 1] - 0.5) < R, axis=1)
    p = np.where(np.hypot(x[:, 0] - 0.5, x[:, 1] - 0.5) < R, dp, 0.0)
    u = np.zeros_like(x)
    u[7, 1] = u_max
    sample = Sample(x=x, u=u, volume=np.full(len(x), H * H), alpha=np.column_stack([a, 1 - a]),
                    rho=np.ones(len(x)), p=p)
    return SimpleNamespace(sample=lambda: sample)


def test_the_exact_jump_has_no_error_and_the_currents_their_capillary_number():
    rec = Laplace(_scene(), None).record(_solver(SIGMA / R, 2e-3))
    assert rec["radius"] == pytest.approx(R, rel=1e-3)     # from the liquid's volume
    assert rec["dp_error"] < 2e-3                           # only the radius's sampling
    assert rec["ca"] == pytest.approx(2e-3 * MU / SIGMA, rel=1e-12)


def test_a_jump_five_percent_high_is_measured_so():
    rec = Laplace(_scene(), None).record(_solver(1.05 * SIGMA / R, 0.0))
    assert rec["dp_error"] == pytest.approx(0.05, abs=2e-3)
    assert rec["ca"] == 0.0


def test_finish_reports_the_largest_capillary_number_of_the_series():
    lap = Laplace(_scene(), None)
    out = lap.finish(_solver(SIGMA / R, 1e-3), {"ca": [5e-4, 3e-3]})
    assert out["ca_max"] == pytest.approx(3e-3)
    assert out["ca_final"] == pytest.approx(1e-3 * MU / SIGMA)

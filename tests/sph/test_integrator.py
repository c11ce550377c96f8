"""One two-stage step (neighbour reuse, fused EOS/updates) against a NumPy step built
from the dense reference rates."""

import numpy as np
import pytest

from hybrid.sph import build
from hybrid.sph.shifting import SHIFT_CAP
from helpers import box_scene, jitter
import reference as ref


def _ref_rates(s, sc, x, u, rho, dt):
    P = s.particles
    n = P.n
    fl = P.fluid[:n]
    p = ref.tait(rho, s.rho0_f[fl], s.c_f[fl], s.gamma_f[fl], s.p_b)
    V = P.m[:n] / rho
    ph = sc.physics
    terms = dict(viscous=s.terms.viscous, shifting=s.terms.shifting,
                 diffusion=s.terms.diffusion, tic=s.terms.tic, gravity=s.terms.gravity)
    return ref.rates_reference(x, u, rho, p, V, P.m[:n], fl, P.kind[:n], tuple(s.nl.box),
                               sc.resolution.kernel, s.kernel.H, s.kernel.h_sigma, s.mu_f,
                               s.c_f, ph.delta, ph.epsilon, ph.epsilon_rif, dt,
                               SHIFT_CAP * s.dx, ph.gravity, terms, s.shift_dt)


@pytest.mark.parametrize("fluids,mu", [(1, 0.0), (2, 0.02)])
def test_heun_step_matches_reference(fluids, mu):
    sc = box_scene(n=14, fluids=fluids, mu=mu)
    s = build(sc)
    jitter(s, 0.2, seed=11, drho=0.01)
    P = s.particles
    n = P.n
    x0, u0, rho0 = P.x[:n].copy(), P.u[:n].copy(), P.rho[:n].copy()
    dt = s.stable_dt()
    s.advance(dt)
    d1, a1, s1 = _ref_rates(s, sc, x0, u0, rho0, dt)
    xs = np.mod(x0 + dt * (u0 + s1), 1.0)
    us = u0 + dt * a1
    rs = rho0 + dt * d1
    d2, a2, s2 = _ref_rates(s, sc, xs, us, rs, dt)
    x1 = np.mod(x0 + 0.5 * dt * (u0 + s1 + us + s2), 1.0)
    u1 = u0 + 0.5 * dt * (a1 + a2)
    r1 = rho0 + 0.5 * dt * (d1 + d2)
    dx = P.x[:n] - x1
    dx -= np.round(dx)
    assert np.abs(dx).max() < 1e-13
    assert np.abs(P.u[:n] - u1).max() < 1e-11 * np.abs(u1).max()
    assert np.abs(P.rho[:n] - r1).max() < 1e-12
    # pressure and volume refreshed by the fused update
    fl = P.fluid[:n]
    assert np.allclose(P.p[:n], ref.tait(P.rho[:n], s.rho0_f[fl], s.c_f[fl], s.gamma_f[fl]),
                       rtol=1e-12, atol=1e-12)
    assert np.allclose(P.V[:n], P.m[:n] / P.rho[:n], rtol=1e-14)
    # the step limits are reported
    assert s.last_step["dt"] == dt and s.last_step["limit"].startswith("dt_")

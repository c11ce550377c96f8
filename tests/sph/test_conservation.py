"""Mass per fluid and momentum conservation."""

import numpy as np

from hybrid.sph import build
from hybrid.sph.particles import FLUID
from helpers import box_scene, jitter


def _momentum(s):
    P = s.particles
    fl = P.kind[: P.n] == FLUID
    m = P.m[: P.n][fl]
    u = P.u[: P.n][fl]
    return (m[:, None] * u).sum(axis=0), float(np.sum(m * np.hypot(u[:, 0], u[:, 1])))


def test_mass_per_fluid_constant():
    s = build(box_scene(n=24, fluids=2, mu=0.01))
    jitter(s, 0.1)
    m0 = s.mass()
    assert set(m0) == {"a", "b"} and all(v > 0 for v in m0.values())
    # fluid b occupies half the box at rho0 = 2: mass 2 * 0.5; fluid a: 1 * 0.5
    assert abs(m0["b"] - 1.0) < 1e-12 and abs(m0["a"] - 0.5) < 1e-12
    for _ in range(30):
        s.advance(s.stable_dt())
    m1 = s.mass()
    for k in m0:
        assert abs(m1[k] - m0[k]) <= 1e-14 * m0[k]


def test_momentum_conserved_in_periodic_box():
    """Two fluids, viscous, TIC on: with positive pressures everywhere (background
    pressure) the pressure and viscous sums are antisymmetric, so total momentum is
    conserved to round-off. Shifting is off: the ALE corrections of eqs. (1)-(2) are
    not momentum-conserving by construction."""
    s = build(box_scene(n=24, fluids=2, mu=0.02, shifting=False, p_b=50.0))
    jitter(s, 0.15, seed=7, drho=0.005)
    P = s.particles
    assert (P.p[: P.n] > 0).all()
    mom0, scale = _momentum(s)
    for _ in range(40):
        s.advance(s.stable_dt())
    mom1, _ = _momentum(s)
    assert np.all(np.abs(mom1 - mom0) <= 1e-10 * scale)
    # the flow did change: this is not a trivially static state
    assert np.abs(P.u[: P.n] - s.integrator.u0[: P.n]).max() > 1e-6

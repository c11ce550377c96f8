"""Mass flux across the coupled interface (seed eqs. (5)–(8)) and the phase densities
at the segments."""

import numpy as np
import pytest

from coupling.layouts import DX, interface, near_interface
from coupling.reference import predicted_mass_reference, prescribed_mass_reference
from hybrid.coupling.cells import all_lists
from hybrid.coupling.exchange import InterfaceExchange
from hybrid.coupling.mass_flux import (boundary_exchange, cuboid, overlap, predicted_mass,
                                       prescribed_mass, segment_densities)
from hybrid.eos import EosTable
from hybrid.eos import density


RNG = np.random.default_rng(7)


def test_prescribed_mass_matches_reference():
    S, F = 50, 2
    a = RNG.random((S, 1))
    alpha = np.hstack([a, 1 - a])
    rho = 1 + 0.1 * RNG.random((S, F))
    u = RNG.normal(size=(S, 2))
    ang = RNG.random(S) * 2 * np.pi
    n = np.column_stack([np.cos(ang), np.sin(ang)])
    area = 0.01 + 0.01 * RNG.random(S)
    out = prescribed_mass(alpha, rho, u, n, area, 1e-3, np.zeros((S, F)))
    assert np.allclose(out, prescribed_mass_reference(alpha, rho, u, n, area, 1e-3),
                       rtol=1e-14, atol=0)
    # outflow (u . n > 0) removes mass from the SPH
    assert np.all(np.sign(out[:, 0]) == -np.sign(np.einsum("sd,sd->s", u, n)))


def test_predicted_mass_matches_reference_and_contact_rule():
    N = 40
    x = RNG.random((N, 2))
    ut = RNG.normal(size=(N, 2))
    rho = 1 + 0.05 * RNG.random(N)
    a = 0.02 * np.ones(N)
    l = 0.02 * (0.5 + RNG.random(N))
    r_s, n_s, dt = np.array([0.5, 1.0]), np.array([0.0, 1.0]), 1e-3
    fast = np.array([predicted_mass(x[i], ut[i], rho[i], a[i], l[i], r_s, n_s, dt)
                     for i in range(N)])
    assert np.allclose(fast, predicted_mass_reference(x, ut, rho, a, l, r_s, n_s, dt),
                       rtol=1e-13, atol=0)
    # a particle in contact moving out loses exactly rho A u dt
    xi = np.array([0.5, 1.0 - 0.01])
    assert predicted_mass(xi, np.array([0.0, 2.0]), 1.0, 0.02, 0.02, r_s, n_s, dt) == \
        pytest.approx(-1.0 * 0.02 * 2.0 * dt, rel=1e-14)
    # a particle with a gap g moving in gains the gap plus the displacement
    xi = np.array([0.5, 1.0 - 0.03])
    assert predicted_mass(xi, np.array([0.0, -2.0]), 1.0, 0.02, 0.02, r_s, n_s, dt) == \
        pytest.approx(0.02 * (2.0 * dt + 0.02), rel=1e-12)


def test_cuboid_and_overlap():
    a, l = cuboid(1.0, 1.0, 0.0004, 0.02, 2.0)
    assert a == pytest.approx(0.02) and l == pytest.approx(0.02)
    a, l = cuboid(1.21, 1.0, 0.0004, 0.02, 2.0)  # compressed: smaller base
    assert a == pytest.approx(0.02 / 1.1) and a * l == pytest.approx(0.0004)
    r, t = np.array([0.0, 0.0]), np.array([1.0, 0.0])
    assert overlap(np.array([0.0, -0.3]), 0.02, r, t, 0.02) == pytest.approx(0.02)
    assert overlap(np.array([0.01, 0.0]), 0.02, r, t, 0.02) == pytest.approx(0.01)
    assert overlap(np.array([0.03, 0.0]), 0.02, r, t, 0.02) == 0.0


@pytest.mark.parametrize("curved", [False, True], ids=["straight", "curved"])
def test_boundary_exchange_near_equals_all(curved):
    """The mass-flux kernel gives the same bits with the near segment lists as with
    every segment."""
    r, n, t, area = interface(curved)
    rng = np.random.default_rng(1)
    N = 1500
    x = near_interface(rng, r, n, N)
    ut = rng.normal(0, 1.0, (N, 2))
    rho0 = np.array([1.0, 2.0])
    fluid = rng.integers(0, 2, N).astype(np.int64)
    rho = rho0[fluid] * (1 + 0.05 * rng.normal(size=N))
    vol = DX * DX * (0.2 + 0.8 * rng.random(N))
    ex = InterfaceExchange(r, n, t, area, rho0, DX, lambda p: np.ones(len(p), bool))
    cand = np.arange(N, dtype=np.int64)
    a_i = DX * (rho / rho0[fluid]) ** -0.5
    near = ex._segment_lists(x, 0.5 * a_i)
    every = all_lists(N, len(r))
    out = []
    for ptr, idx in (near, every):
        dm_star, share = np.zeros(N), np.zeros((len(r), 2))
        boundary_exchange(cand, x, ut, rho, vol, fluid, rho0, (r, n, t, area), 1e-3, 2.0,
                          ex.reach, ptr, idx, (dm_star, share))
        out.append((dm_star, share))
    assert np.array_equal(out[0][0], out[1][0]) and np.array_equal(out[0][1], out[1][1])
    assert np.count_nonzero(out[0][0]) > 50


# EOS parameters of two fluids for the kernel tests
RHO0_K = np.array([1.0, 2.0])
C_K = np.array([10.0, 14.0])
GAMMA_K = np.array([7.0, 7.15])
PB_K = 0.3
EOS_K = EosTable(RHO0_K, C_K, GAMMA_K, PB_K)


def test_segment_densities_equal_column_stack_of_eos():
    rng = np.random.default_rng(7)
    S = 300
    p_s = PB_K + 0.5 * rng.normal(size=S)
    for F in (1, 2):
        ref = np.column_stack([density(p_s, RHO0_K[k], C_K[k], GAMMA_K[k], PB_K) for k in range(F)])
        out = segment_densities(p_s, EosTable(RHO0_K[:F], C_K[:F], GAMMA_K[:F], PB_K),
                                np.empty((S, F)))
        assert np.array_equal(out, ref)
    # a strided column (the stepper's p_s is a column of the Shepard output)
    cols = rng.normal(size=(S, 5))
    cols[:, 0] = p_s
    out = segment_densities(cols[:, 0], EOS_K, np.empty((S, 2)))
    assert np.array_equal(out, np.column_stack([density(p_s, RHO0_K[k], C_K[k], GAMMA_K[k], PB_K)
                                                for k in range(2)]))

"""Mass flux across the coupled interface (seed eqs. (5)–(8), III.B)."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from hybrid.coupling.correction import redistribute
from hybrid.coupling.exchange import InterfaceExchange
from hybrid.coupling.mass_flux import (cuboid, overlap, predicted_mass,
                                       predicted_mass_reference, prescribed_mass,
                                       prescribed_mass_reference)
from hybrid.coupling.mass_flux import segment_densities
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


def channel(dx, nx, ny, fluid_of_x=None):
    X, Y = np.meshgrid((np.arange(nx) + 0.5) * dx, (np.arange(ny) + 0.5) * dx, indexing="ij")
    x = np.column_stack([X.ravel(), Y.ravel()])
    fl = np.zeros(len(x), np.int64) if fluid_of_x is None else fluid_of_x(x[:, 0])
    xs = (np.arange(nx) + 0.5) * dx
    Ly = ny * dx
    r = np.concatenate([np.column_stack([xs, np.zeros(nx)]), np.column_stack([xs, np.full(nx, Ly)])])
    n = np.concatenate([np.tile([0.0, -1.0], (nx, 1)), np.tile([0.0, 1.0], (nx, 1))])
    t = np.tile([1.0, 0.0], (2 * nx, 1))
    return x, fl, r, n, t, Ly


def advect(x, fl, r, n, t, Ly, Lx, dx, rho0, alpha_s, steps, U=1.0, cfl=0.05):
    """Kinematic test bed: particles move with the uniform flow; the exchange feeds the
    bottom boundary and drains the top one."""
    S, F = alpha_s.shape
    m = rho0[fl] * dx * dx
    ex = InterfaceExchange(r, n, t, np.full(S, dx), rho0, dx,
                           lambda p: (p[:, 1] >= 0) & (p[:, 1] <= Ly))
    dt = cfl * dx / U
    M0 = np.bincount(fl, weights=m, minlength=F)
    inflow = np.zeros(F)
    counts, worst = [], 0.0
    rho_s = np.tile(rho0, (S, 1))
    u_s = np.tile([0.0, U], (S, 1))
    for _ in range(steps):
        u = np.tile([0.0, U], (len(x), 1))
        xn = x + u * dt
        xn[:, 0] %= Lx
        res = ex.step(x, xn, u, rho0[fl], m, fl, np.ones(len(x), bool), alpha_s, rho_s, u_s, dt)
        inflow += res.prescribed
        keep = ~res.remove
        x = np.concatenate([xn[keep], res.new_x])
        m = np.concatenate([res.m[keep], res.new_m])
        fl = np.concatenate([fl[keep], res.new_fluid])
        counts.append(len(x))
        M = np.bincount(fl, weights=m, minlength=F) + ex.pending_mass()
        worst = max(worst, np.max(np.abs(M - M0 - inflow) / M0))
    return x, m, fl, np.array(counts), worst


def test_uniform_flow_through_two_boundaries_conserves_mass_and_lattice():
    dx, nx, ny = 0.02, 25, 50
    x, fl, r, n, t, Ly = channel(dx, nx, ny)
    rho0 = np.array([1.0])
    x, m, fl, counts, worst = advect(x, fl, r, n, t, Ly, nx * dx, dx, rho0,
                                     np.ones((2 * nx, 1)), 2000)
    assert worst < 1e-12  # mass balance SPH + pending = initial + prescribed inflow
    # particle count steady after the start-up: the lattice plus at most one partial row
    # (the inflow row growing while the outflow row shrinks), no drift
    late = counts[200:]
    assert late.min() >= nx * ny and late.max() <= nx * ny + nx
    half = len(late) // 2
    assert abs(late[half:].mean() / late[:half].mean() - 1) < 0.01
    d, _ = cKDTree(x).query(x, k=2)
    assert d[:, 1].min() > 0.5 * dx
    # mass per row equals the lattice's: uniform density
    rows, _ = np.histogram(x[:, 1], bins=ny, range=(0, Ly), weights=m)
    assert np.allclose(rows / (nx * dx * dx), 1.0, rtol=1e-9)
    assert m.max() <= dx * dx * (1 + 1e-12)


def test_two_fluids_across_a_flat_interface_conserve_each_fluid():
    dx, nx, ny = 0.02, 30, 30
    Lx = nx * dx
    side = lambda xx: (xx > 0.5 * Lx).astype(np.int64)  # noqa: E731
    x, fl, r, n, t, Ly = channel(dx, nx, ny, side)
    rho0 = np.array([1.0, 2.0])
    # segment volume fractions: sharp, with one mixed segment straddling the interface
    a1 = np.clip((r[:, 0] - 0.5 * Lx) / dx + 0.5, 0.0, 1.0)
    alpha_s = np.column_stack([1 - a1, a1])
    x, m, fl, counts, worst = advect(x, fl, r, n, t, Ly, Lx, dx, rho0, alpha_s, 1500)
    assert worst < 1e-12
    # the interface stays continuous: no particle of a fluid on the other side
    # further than dx from x = Lx/2
    assert np.all(x[fl == 0, 0] < 0.5 * Lx + dx)
    assert np.all(x[fl == 1, 0] > 0.5 * Lx - dx)


def test_redistribute_moves_increment_to_the_fluid_side():
    S = 9
    r = np.column_stack([np.arange(S) * 1.0, np.zeros(S)])
    t = np.tile([1.0, 0.0], (S, 1))
    a1 = np.array([0, 0, 0, 0, 0.2, 0.7, 1, 1, 1.0])
    alpha = np.column_stack([1 - a1, a1])
    imb = np.zeros((S, 2))
    imb[4, 1] = 0.3  # fluid 1 increment on a segment with alpha_1 = 0.2
    imb[5, 0] = 0.1  # fluid 0 increment on a segment with alpha_0 = 0.3
    before = imb.sum(axis=0)
    redistribute(imb, alpha, r, t, 3.0)
    assert imb[4, 1] == 0 and imb[5, 1] == pytest.approx(0.3)  # nearest with alpha_1 >= .5
    assert imb[5, 0] == 0 and imb[4, 0] == pytest.approx(0.1)
    assert np.allclose(imb.sum(axis=0), before, rtol=0, atol=1e-15)


def test_inflow_takes_the_donor_composition_outflow_the_sphs():
    """``alpha_in`` sets the fluids of the mass entering the SPH (bottom, ``u . n < 0``);
    the outflow (top) keeps the SPH's ``alpha_s``."""
    dx, nx, ny = 0.02, 6, 6
    x, fl, r, n, t, Ly = channel(dx, nx, ny)
    rho0 = np.array([1.0, 2.0])
    S = len(r)
    ex = InterfaceExchange(r, n, t, np.full(S, dx), rho0, dx,
                           lambda p: (p[:, 1] >= 0) & (p[:, 1] <= Ly))
    alpha_s = np.tile([1.0, 0.0], (S, 1))  # the SPH holds fluid 0 everywhere
    alpha_in = np.tile([0.25, 0.75], (S, 1))  # the outer domain's cells, mixed
    rho_s = np.tile(rho0, (S, 1))
    U, dt = 1.0, 1e-3
    u_s = np.tile([0.0, U], (S, 1))
    m = rho0[fl] * dx * dx
    u = np.tile([0.0, U], (len(x), 1))
    res = ex.step(x, x + u * dt, u, rho0[fl], m, fl, np.ones(len(x), bool), alpha_s, rho_s,
                  u_s, dt, alpha_in)
    bottom, top = slice(0, nx), slice(nx, 2 * nx)
    np.testing.assert_allclose(ex.dm[bottom], np.tile(alpha_in[0] * rho0 * dx * U * dt, (nx, 1)),
                               rtol=1e-14)
    np.testing.assert_allclose(ex.dm[top], np.tile(-alpha_s[0] * rho0 * dx * U * dt, (nx, 1)),
                               rtol=1e-14)
    assert res.prescribed == pytest.approx(ex.dm.sum(axis=0), rel=1e-14)


# EOS parameters of two fluids for the kernel tests
RHO0_K = np.array([1.0, 2.0])
C_K = np.array([10.0, 14.0])
GAMMA_K = np.array([7.0, 7.15])
PB_K = 0.3


def test_segment_densities_equal_column_stack_of_eos():
    rng = np.random.default_rng(7)
    S = 300
    p_s = PB_K + 0.5 * rng.normal(size=S)
    for F in (1, 2):
        ref = np.column_stack([density(p_s, RHO0_K[k], C_K[k], GAMMA_K[k], PB_K) for k in range(F)])
        out = segment_densities(p_s, RHO0_K[:F], C_K[:F], GAMMA_K[:F], PB_K, np.empty((S, F)))
        assert np.array_equal(out, ref)
    # a strided column (the stepper's p_s is a column of the Shepard output)
    cols = rng.normal(size=(S, 5))
    cols[:, 0] = p_s
    out = segment_densities(cols[:, 0], RHO0_K, C_K, GAMMA_K, PB_K, np.empty((S, 2)))
    assert np.array_equal(out, np.column_stack([density(p_s, RHO0_K[k], C_K[k], GAMMA_K[k], PB_K)
                                                for k in range(2)]))

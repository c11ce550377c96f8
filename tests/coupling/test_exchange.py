"""One exchange step (seed III.A–B) on a kinematic test bed: mass balance, the lattice
kept, each fluid conserved, the donor's composition for inflow."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from hybrid.coupling.exchange import InterfaceExchange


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

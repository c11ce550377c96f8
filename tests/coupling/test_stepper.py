"""Coupled stepping of a real SPH region against an analytic outer flow (seed III).

The outer domain is a :class:`FieldOuter` here, so these tests check the permeable
boundary itself: ghosts, Shepard segment states, mass exchange, creation and removal.
"""

import numpy as np
import pytest

from hybrid.coupling.outer import FieldOuter, uniform_outer
from hybrid.coupling.stepper import min_spacing
from hybrid.coupling.stepper import refresh_fluid_rows
from hybrid.coupling.testbed import disc_segments, field_stepper
from hybrid.eos import EosTable
from hybrid.eos import pressure as eos_pressure
from hybrid.scene import Box, Disc, Domain, Fluid, Initial, Regions, Resolution, Scene, Time
from hybrid.sph.particles import FLUID
from hybrid.sph.state import eos_pass_kind


def make_scene(region, dx, fluids, velocity, fluid="water", lo=(0.0, 0.0), hi=(1.0, 1.0)):
    return Scene(name="coupling-test", domain=Domain(lo, hi, (True, True)), fluids=fluids,
                 initial=Initial(fluid, velocity), regions=Regions(sph=region),
                 resolution=Resolution(dx=dx), time=Time(t_end=10.0))


def straight_segments(nx, dx, ys_and_normals):
    xs = (np.arange(nx) + 0.5) * dx
    r, n = [], []
    for y, ny in ys_and_normals:
        r.append(np.column_stack([xs, np.full(nx, y)]))
        n.append(np.tile([0.0, ny], (nx, 1)))
    r, n = np.concatenate(r), np.concatenate(n)
    return r, n, np.column_stack([n[:, 1], -n[:, 0]])


stepper = field_stepper


def run_channel(nx, steps, U=0.5):
    dx = 1.0 / nx
    scene = make_scene(Box((0.0, 0.25), (1.0, 0.75)), dx, (Fluid("water", 1.0, 10.0, 7.0, 0.01),),
                       lambda x: np.tile([0.0, U], (len(x), 1)))
    r, n, t = straight_segments(nx, dx, [(0.25, 1.0), (0.75, -1.0)])
    outer = uniform_outer(0.0, (0.0, U), (1.0,), m0=np.array([1.0]))
    st = stepper(scene, outer, r, n, t)
    m0 = sum(st.mass().values())
    counts, spacing, spacing_all = [], np.inf, np.inf
    for _ in range(steps):
        st.advance(st.stable_dt())
        P = st.sph.particles
        fl = P.kind[: P.n] == FLUID
        full = fl & (P.m[: P.n] >= 0.5 * dx * dx)
        counts.append(int(fl.sum()))
        spacing = min(spacing, min_spacing(P.x[: P.n][full]))
        spacing_all = min(spacing_all, min_spacing(P.x[: P.n][fl]))
    return st, m0, np.array(counts), (spacing, spacing_all), dx, U


@pytest.mark.parametrize("nx,steps", [(20, 600), pytest.param(40, 2000, marks=pytest.mark.slow)])
def test_uniform_flow_through_straight_interfaces(nx, steps):
    st, m0, counts, spacing, dx, U = run_channel(nx, steps)
    assert st.stats["created"] > nx and st.stats["removed"] > nx  # the flow went through
    drift = abs(sum(st.mass().values()) - m0) / m0
    assert drift <= 1e-10
    late = counts[len(counts) // 5:]
    half = len(late) // 2
    assert abs(late[half:].mean() / late[:half].mean() - 1) < 0.01
    assert late.max() - late.min() <= 2 * nx  # the rows being created
    # particles of at least half the nominal mass keep 0.5 dx apart; the thin boundary
    # particles being created or drained (cuboid height m / (rho dx) < dx / 2) come closer
    assert spacing[0] > 0.5 * dx
    assert spacing[1] > 0.2 * dx
    face = st.outer.interface
    assert np.allclose(face["u"][:, 1], U, rtol=0.01) and np.allclose(face["u"][:, 0], 0, atol=0.01 * U)
    assert np.max(np.abs(face["p"])) < 0.01 * 1.0 * U**2


disc_case = disc_segments


@pytest.mark.parametrize("steps", [400, pytest.param(2000, marks=pytest.mark.slow)])
def test_curved_interface_with_a_crossing_flow(steps):
    """An SPH disc in a uniform stream: particles enter and leave through a polygonal
    circle. 2000 steps are three flow-through times of the disc."""
    dx, U = 1.0 / 40, 1.0
    c, radius, r, n_in, t, facet = disc_case(16, dx)
    scene = make_scene(Disc(tuple(c), radius), dx, (Fluid("water", 1.0, 10.0, 7.0, 0.01),),
                       lambda x: np.tile([U, 0.0], (len(x), 1)))
    outer = uniform_outer(0.0, (U, 0.0), (1.0,), m0=np.array([1.0]))
    st = stepper(scene, outer, r, n_in, t, facet)
    m0 = sum(st.mass().values())
    counts, masses, spacing = [], [], np.inf
    for _ in range(steps):
        st.advance(st.stable_dt())
        P = st.sph.particles
        fl = P.kind[: P.n] == FLUID
        counts.append(int(np.count_nonzero(fl)))
        masses.append(float(P.m[: P.n][fl].sum()))
        spacing = min(spacing, min_spacing(P.x[: P.n][fl]))
    assert st.stats["created"] > 20 and st.stats["removed"] > 20
    # no particle closer than dx/2 to another, at any step: births that would crowd one
    # are not made and close pairs at the interface merge (particle_count.py; without the merge
    # particles of at least m0/2 came within 0.27 dx, docs/method/coupling.md)
    assert spacing >= 0.5 * dx * (1 - 1e-12)
    assert abs(sum(st.mass().values()) - m0) / m0 <= 1e-10
    assert np.allclose(st.outer.interface["u"][:, 0], U, rtol=0.01)
    assert np.allclose(st.outer.interface["u"][:, 1], 0.0, atol=0.01 * U)
    assert np.max(np.abs(st.outer.interface["p"])) < 0.01 * 1.0 * U**2
    if steps >= 2000:  # steady after the start-up (one flow-through)
        # mass and count of the two halves of the steady part (measured: 0.21 % and
        # 0.37 %; the count was 1.6-3.2 % apart while inflow filled only the front of a
        # column, correction.py rule 2; docs/validation/coupled_disc.md)
        a, b = np.mean(masses[700:1350]), np.mean(masses[1350:])
        assert abs(b / a - 1) < 0.01
        a, b = np.mean(counts[700:1350]), np.mean(counts[1350:])
        assert abs(b / a - 1) < 0.01


def two_fluid_strip(nx=40, U=0.5, x0=0.5):
    """Light fluid on ``x < x0``, heavy on the rest of the periodic channel, both moving
    with ``U`` along the two horizontal coupled boundaries (no normal flow)."""
    dx = 1.0 / nx
    fluids = (Fluid("light", 1.0, 10.0, 7.0, 0.01), Fluid("heavy", 2.0, 10.0, 7.0, 0.02))
    which = lambda x: np.where((x[:, 0] % 1.0) < x0, "light", "heavy")  # noqa: E731
    scene = make_scene(Box((0.0, 0.25), (1.0, 0.75)), dx, fluids,
                       lambda x: np.tile([U, 0.0], (len(x), 1)), fluid=which)
    r, n, t = straight_segments(nx, dx, [(0.25, 1.0), (0.75, -1.0)])

    def alpha(x, tt):
        heavy = (((x[:, 0] - U * tt) % 1.0) >= x0).astype(float)
        return np.column_stack([1 - heavy, heavy])

    outer = FieldOuter(p=lambda x, tt: np.zeros(len(x)),
                       u=lambda x, tt: np.tile([U, 0.0], (len(x), 1)), alpha=alpha,
                       n_fluids=2, m0=np.array([1.0, 1.0]))
    return stepper(scene, outer, r, n, t), dx, U, x0


def test_ghosts_keep_the_lattice_volume_when_their_fluid_changes():
    """A ghost whose outer cell changes fluid takes that fluid's density and mass
    ``rho dx^2``: its volume stays the lattice's ``dx^2`` (with the first fluid's mass it
    would be ``dx^2 rho_old / rho_new``, and the shifting and the Shepard sums would see
    a hole or a crowd where the outer interface meets the boundary)."""
    st, dx, U, x0 = two_fluid_strip(20)
    g = st.ghosts
    P = st.sph.particles
    fl0 = P.fluid[g].copy()
    while st.t * U < 2 * dx:  # the outer interface passes two ghost columns
        st.advance(st.stable_dt())
    assert np.count_nonzero(P.fluid[g] != fl0) > 0
    np.testing.assert_allclose(P.V[g], dx * dx, rtol=1e-12, atol=0)


def test_two_fluids_interface_perpendicular_to_the_boundary():
    """A vertical interface between two fluids advected along a horizontal coupled
    boundary: the SPH interface follows the outer one (offset below dx) and each
    fluid's mass is conserved."""
    st, dx, U, x0 = two_fluid_strip(40)
    m0 = st.mass()
    for _ in range(300):
        st.advance(st.stable_dt())
    m1 = st.mass()
    for k in m0:
        assert abs(m1[k] - m0[k]) / m0[k] <= 1e-10
    P = st.sph.particles
    sel = P.kind[: P.n] == FLUID
    x, fl = P.x[: P.n][sel], P.fluid[: P.n][sel]
    vol = (P.m[: P.n] / P.rho[: P.n])[sel]
    front = (x0 + U * st.t) % 1.0
    for y_b in (0.25, 0.75):  # the rows next to each coupled boundary
        near = np.abs(x[:, 1] - y_b) < 2 * dx
        h = near & (fl == 1)
        # centre and width of the heavy strip [front, front + 1/2): a volume-weighted
        # periodic mean, and the heavy share of the volume (thin boundary particles
        # being created count by their volume)
        ang = 2 * np.pi * (x[h, 0] - front - 0.25)
        w = vol[h]
        centre = np.arctan2((w * np.sin(ang)).sum(), (w * np.cos(ang)).sum()) / (2 * np.pi)
        width = vol[h].sum() / vol[near].sum()
        left, right = centre - 0.5 * width + 0.25, centre + 0.5 * width + 0.25
        assert abs(left - 0.0) < dx and abs(right - 0.5) < dx
    # edge by edge in the boundary rows: the midpoint between the last particle of one
    # fluid and the first of the other, against the outer interface. Measured 0.00 dx in
    # every row (it was 1.49 dx in the boundary row while ghosts that changed fluid kept
    # their first fluid's mass, hence a wrong volume m / rho; docs/method/coupling.md)
    worst = 0.0
    for y_row in (0.25 + 0.5 * dx, 0.25 + 1.5 * dx, 0.25 + 2.5 * dx,
                  0.75 - 0.5 * dx, 0.75 - 1.5 * dx, 0.75 - 2.5 * dx):
        row = np.abs(x[:, 1] - y_row) < 0.5 * dx
        o = np.argsort(x[row, 0])
        xr, fr = x[row, 0][o], fl[row][o]
        change = np.flatnonzero(fr != np.roll(fr, -1))
        assert len(change) == 2  # one strip of each fluid, no stray particle
        for i in change:
            j = (i + 1) % len(xr)
            xm = (0.5 * (xr[i] + xr[j] + (1.0 if j == 0 else 0.0))) % 1.0
            ref = front if fr[j] == 1 else (front + 0.5) % 1.0
            worst = max(worst, abs((xm - ref + 0.5) % 1.0 - 0.5))
    assert worst < 0.5 * dx
    # no normal flow, so no mass crosses the boundary and no particle comes or goes
    assert st.stats["created"] == 0 and st.stats["removed"] == 0


def test_transport_velocity_matches_reference_across_periodic_sides():
    from coupling.reference import transport_velocity_reference
    from hybrid.coupling.stepper import transport_velocity

    rng = np.random.default_rng(3)
    x_old = rng.random((500, 2)) * [1.0, 2.0]
    x = x_old + rng.normal(0, 0.01, (500, 2))
    x[::7] += [1.0, 0.0]  # wrapped across the periodic x side
    x[::11, 1] -= 2.0
    x = np.vstack([x, np.zeros((20, 2))])  # spare rows beyond n
    for period in ((1.0, 2.0), (1.0, 0.0), (0.0, 0.0)):
        fast = transport_velocity(x, x_old, 500, np.asarray(period), 1e-3, np.empty((500, 2)))
        assert np.array_equal(fast, transport_velocity_reference(x, x_old, period, 1e-3))
    assert np.abs(fast).max() > 100  # without wrap, the jumps are seen


def test_volumes_follow_the_exchanged_masses():
    """After each coupled step the fluid particles' stored volume is m / rho and their
    pressure the EOS one, also for those whose mass the exchange changed (the next
    step's first stage reads them)."""
    from hybrid.eos import pressure

    st, *_ = run_channel(20, 60)
    P = st.sph.particles
    f = np.flatnonzero(P.kind[: P.n] == FLUID)
    s = st.sph
    assert st.stats["created"] > 0
    np.testing.assert_array_equal(P.V[f], P.m[f] / P.rho[f])
    fl = P.fluid[f]
    np.testing.assert_allclose(P.p[f], pressure(P.rho[f], s.rho0_f[fl], s.c_f[fl], s.gamma_f[fl],
                                                s.p_b), rtol=0, atol=1e-12)


# EOS parameters of two fluids for the kernel tests
RHO0_K = np.array([1.0, 2.0])
C_K = np.array([10.0, 14.0])
GAMMA_K = np.array([7.0, 7.15])
PB_K = 0.3
EOS_K = EosTable(RHO0_K, C_K, GAMMA_K, PB_K)


def test_refresh_fluid_rows_equals_the_full_eos_pass():
    rng = np.random.default_rng(1)
    n, first = 400, 370
    fluid = rng.integers(0, 2, n).astype(np.int32)
    kind = rng.integers(0, 3, n).astype(np.int32)
    rho = RHO0_K[fluid] * (1 + 0.01 * rng.normal(size=n))
    m = rng.uniform(0.5, 1.5, n)
    p = eos_pressure(rho, RHO0_K[fluid], C_K[fluid], GAMMA_K[fluid], PB_K)  # the SPH's final EOS
    p[first:] = np.nan  # appended rows: no pressure yet
    V = np.full(n, np.nan)
    p_ref, V_ref = p.copy(), V.copy()
    eos_pass_kind(n, 0, rho, m, p_ref, V_ref, fluid, kind, EOS_K)
    refresh_fluid_rows(n, first, 0, rho, m, p, V, fluid, kind, EOS_K)
    assert np.array_equal(p, p_ref, equal_nan=True) and np.array_equal(V, V_ref, equal_nan=True)
    assert np.isfinite(p[first:][kind[first:] == 0]).all()

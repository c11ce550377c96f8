"""Conservative phase masses of the pressure-coupled VoF: kernels against references,
exact conservation per phase (serial and on 2 ranks), the boundary's prescribed mass."""

import numpy as np
import pytest
from mpi4py import MPI

import vof_reference as vref
from hybrid.vof_fem import phase_mass as pm
from hybrid.vof_fem.solver import VoFSolver

COMM = MPI.COMM_WORLD


def _kh(n, ratio=2.0, comm=COMM, cell="quad"):
    import hybrid.scenes as S
    from vof_meshes import rectangle

    sc = S.make("kelvin_helmholtz", {"mode": "vof", "resolution": 3 * n,
                                     "density_ratio": ratio})
    mesh, tags, groups = rectangle(n, cell, lo=(0, -1), hi=(1, 1), ny=2 * n, comm=comm)
    return VoFSolver(sc, comm, mesh, tags, groups)


def test_equilibrium_matches_bisection_reference():
    rng = np.random.default_rng(3)
    n = 200
    rho0, c, gamma, pb = np.array([1.0, 1000.0]), np.array([10.0, 15.0]), np.array([7.0, 1.4]), 0.5
    vol = rng.uniform(0.5, 2.0, n)
    a = rng.uniform(0.0, 1.0, n)
    a[:10], a[10:20] = 0.0, 1.0  # single-phase cells take the closed form
    s0 = rng.uniform(0.97, 1.03, n)
    s1 = rng.uniform(0.97, 1.03, n)
    m0, m1 = a * vol * rho0[0] * s0, (1 - a) * vol * rho0[1] * s1
    p, al = np.zeros(n), np.zeros(n)
    pm.equilibrium(m0, m1, vol, np.full(n, pb), rho0, c, gamma, pb, n, p, al)
    pr, ar = vref.equilibrium_reference(m0, m1, vol, rho0, c, gamma, pb)
    np.testing.assert_allclose(p, pr, rtol=1e-11, atol=1e-11)
    np.testing.assert_allclose(al, ar, rtol=0, atol=1e-12)
    # in mixed cells the phase volumes add up to the cell
    mix = slice(20, None)
    r = [rho0[k] * ((p[mix] - pb) * gamma[k] / (rho0[k] * c[k] ** 2) + 1) ** (1 / gamma[k])
         for k in range(2)]
    np.testing.assert_allclose(m0[mix] / r[0] + m1[mix] / r[1], vol[mix], rtol=1e-13)
    assert np.all(al[:10] == 0.0) and np.all(al[10:20] == 1.0)
    # in place (Flow._equilibrium: the guess array receives the pressure): the same bits
    guess = pb + 0.01 * rng.normal(size=n)
    p1, a1 = np.zeros(n), np.zeros(n)
    pm.equilibrium(m0, m1, vol, guess, rho0, c, gamma, pb, n, p1, a1)
    pm.equilibrium(m0, m1, vol, guess, rho0, c, gamma, pb, n, guess, al)
    assert np.array_equal(guess, p1) and np.array_equal(al, a1)


def test_mass_floor_matches_reference_and_conserves():
    s = _kh(8, comm=MPI.COMM_SELF)
    fv = s.fv
    rng = np.random.default_rng(5)
    m = rng.uniform(0.0, 1.0, fv.n_ext)
    m[rng.integers(0, fv.n_own, 20)] = -0.05
    fv.halo.update(m)  # periodic images hold their cells' values
    out = np.zeros(fv.n_own)
    pm.mass_floor(m, fv.nvert, fv.fo, fv.fn, fv.n_own, out)
    ref = vref.mass_floor_reference(m, fv.nvert, fv.fo, fv.fn, fv.n_own)
    np.testing.assert_allclose(out, ref, rtol=0, atol=1e-15)
    # periodic box: a face across the periodic seam is held by both cells' sides, so
    # the total is kept
    assert out.sum() == pytest.approx(m[: fv.n_own].sum(), rel=1e-14)
    assert out.min() > m[: fv.n_own].min()


@pytest.mark.mpi
def test_kh_phase_masses_conserved_to_round_off():
    """Density ratio 2, 160 steps: per-phase mass drift at round-off (measured 4e-16 and
    9e-16; 1e-8 per unit time with EOS-derived masses, 2.5e-13 when the floor stopped
    after 8 sweeps), alpha in [0, 1], clipping at round-off only."""
    s = _kh(16)
    m0 = s.mass()
    for _ in range(160):
        s.advance(0.01)
    m1 = s.mass()
    for k in m0:
        assert abs(m1[k] - m0[k]) / m0[k] < 1e-14
    n = s.fv.n_own
    assert s.alpha[:n].min() >= 0.0 and s.alpha[:n].max() <= 1.0
    # what the floor sweeps leave (below 1e-17 of the phase per step) is clipped and
    # counted: measured 1.0e-15 of fluid mass ~2 over the 160 steps
    assert COMM.allreduce(float(s.flow.mass_clipped.max()), op=MPI.MAX) < 160 * 2e-17


@pytest.mark.mpi
def test_prescribed_boundary_mass_is_what_the_domain_loses():
    """Open channel, u and alpha imposed on the left, fluid ``in`` entering: after 20
    steps (``in`` has travelled 0.2 of the channel, none left on the right) the domain
    holds exactly the ``in`` mass handed to it as the left boundary's mass."""
    from vof_meshes import channel_scene, rectangle

    sc = channel_scene(gamma=7.0)
    mesh, tags, groups = rectangle(16, "quad", comm=COMM)
    s = VoFSolver(sc, COMM, mesh, tags, groups)
    k = len(s.boundary_facets("left"))
    s.set_dirichlet("left", u=np.tile([1.0, 0.0], (k, 1)), alpha=np.ones(k))
    s.set_dirichlet("right", p=np.full(len(s.boundary_facets("right")), 0.0))
    dt, L = 0.01, 1.0 / 16
    handed = 0.0
    for _ in range(20):
        dm = np.zeros((k, 2))
        dm[:, 0] = -1.0 * L * dt  # rho u L dt of fluid "in" enters through each face
        s.set_boundary_mass("left", dm)
        handed += COMM.allreduce(float(-dm[:, 0].sum()))
        s.advance(dt)
    assert handed == pytest.approx(0.2, rel=1e-12)
    assert s.mass()["in"] == pytest.approx(handed, rel=1e-13)
    n = s.fv.n_own
    front = COMM.allreduce(float(np.max(np.where(s.alpha[:n] > 0.5, s.fv.cx[:n], 0.0))),
                           op=MPI.MAX)
    assert 0.15 < front < 0.3  # it is where the imposed flow has carried it


def test_transport_traces_only_faces_near_the_interface_with_the_same_bits():
    """The listed-face flux of the pressure-coupled transport equals ``face_fluxes`` of
    all faces with every end point traced (the reference path)."""
    from hybrid.vof_fem import advection as adv
    from hybrid.vof_fem import momentum as mo

    s = _kh(16, comm=MPI.COMM_SELF)
    for _ in range(3):
        s.advance(0.01)
    fv, fl, dt = s.fv, s.flow, 0.01
    nf = len(fv.fo)
    va, vb, vm = np.zeros((nf, 2)), np.zeros((nf, 2)), np.zeros((nf, 2))
    mo.vertex_velocity(s.u, fv.vol, fv.vptr, fv.vcells, fv.fva, va)
    mo.vertex_velocity(s.u, fv.vol, fv.vptr, fv.vcells, fv.fvb, vb)
    mo.face_interp_vector(s.u, fv.fo, fv.fn, fv.fw, vm)
    plic = s.recon(s.alpha).copy()
    ref = np.zeros(nf)
    adv.face_fluxes(adv.swept_mesh(fv), fv.fa - dt * va, fv.fb - dt * vb,
                    np.column_stack([fv.fmx, fv.fmy]) - dt * vm, fl.phi * dt, s.alpha, plic, ref)
    fl._transport(dt)
    near = np.count_nonzero(plic[:, 0] == 1)  # mixed cells exist: the list is not empty
    assert near > 0
    np.testing.assert_array_equal(s.flux, ref)


def _floor_reference(fl):
    """Flow._floor as it was before the gather of the last pass was reused."""
    from hybrid.vof_fem import flow_kernels as fk
    from hybrid.vof_fem.flow import FLOOR_DUST, FLOOR_SWEEPS

    fv = fl.fv
    n = fv.n_own
    for k in range(len(fl.fluids)):
        m = fl.mk[k]
        total = None
        buf = np.zeros(n)
        for _ in range(FLOOR_SWEEPS):
            neg = float(-buf[:fk.gather_negative(m, n, buf)].sum()) if n else 0.0
            if neg == 0.0:
                break
            if total is None:
                total = float(np.abs(m[:n]).sum())
            if neg <= FLOOR_DUST * total:
                break
            fv.halo.update(m)
            pm.mass_floor(m, fv.nvert, fv.fo, fv.fn, n, fl._mwork)
            m[:n] = fl._mwork
        q = fk.gather_negative(m, n, buf)
        if q:
            fl.mass_clipped[k] += -float(buf[:q].sum())
            fk.clip_negative(m, n)


def test_floor_equals_the_pass_it_replaced():
    """No negative mass, round-off dust only (clipped at once), and a deficit that the
    sweeps repair: masses and the clipped amount bit for bit as before."""
    from hybrid.run import build_solver
    from hybrid.scenes import make

    s = build_solver(make("kelvin_helmholtz", {"mode": "vof", "resolution": 24}))
    fl = s.flow
    n = s.fv.n_own
    rng = np.random.default_rng(4)
    base = fl.mk.copy()
    for case in range(3):
        mk = base.copy()
        if case == 1:
            mk[1, rng.choice(n, 7, replace=False)] = -1e-19
        elif case == 2:
            mk[0, rng.choice(n, 5, replace=False)] = -1e-3 * base[0].max()
            mk[1, rng.choice(n, 3, replace=False)] = -1e-20
        out = []
        for f in (fl._floor, lambda: _floor_reference(fl)):
            fl.mk[:] = mk
            fl.mass_clipped[:] = 0.0
            f()
            out.append((fl.mk.copy(), fl.mass_clipped.copy()))
        assert np.array_equal(out[0][0], out[1][0])
        assert np.array_equal(out[0][1], out[1][1])
        assert (out[0][1] > 0).any() == (case > 0)
        assert (out[0][0][:, :n] >= 0).all()

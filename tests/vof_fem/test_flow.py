"""Pressure-coupled solver: still layers, acoustic speed, Kelvin–Helmholtz, serial =
parallel (its kernels: ``test_momentum.py``, ``test_pressure.py``,
``test_flow_kernels.py``)."""

import numpy as np
import pytest
from mpi4py import MPI

from hybrid.vof_fem.solver import VoFSolver

COMM = MPI.COMM_WORLD


def _solver(scene, n, cell="quad", comm=COMM, **kw):
    from vof_meshes import rectangle

    mesh, tags, groups = rectangle(n, cell, comm=comm, **kw)
    return VoFSolver(scene, comm, mesh, tags, groups)


def _kh(n, ratio=1.0, comm=COMM, cell="quad"):
    """The lead's KH scene (mode vof) on a dolfinx mesh of the same box."""
    from vof_meshes import kh_solver

    return kh_solver(n, ratio, comm, cell)


@pytest.mark.mpi
@pytest.mark.parametrize("cell", ["quad", "tri"])
def test_still_layers_density_ratio_1000_stay_at_rest(cell):
    """Non-orthogonal triangles too (gravity enters along d / (d . n))."""
    from vof_meshes import layers_scene

    steps, dt = 1000, 1e-3
    sc, p0 = layers_scene(24, dt, steps)
    s = _solver(sc, 24, cell)
    for _ in range(steps):
        s.advance(dt)
    n = s.fv.n_own
    umax = COMM.allreduce(float(np.abs(s.u[:n]).max()), op=MPI.MAX)
    pe = p0(np.column_stack([s.fv.cx[:n], s.fv.cy[:n]]))
    err = COMM.allreduce(float(np.abs(s.p[:n] - pe).max()), op=MPI.MAX)
    pmax = COMM.allreduce(float(pe.max()), op=MPI.MAX)
    assert umax < 1e-6
    assert err / pmax < 1e-3


@pytest.mark.mpi
def test_acoustic_pulse_travels_at_the_sound_speed():
    from vof_meshes import pulse_scene

    n, c = 128, 1.0
    sc = pulse_scene(n, c)
    s = _solver(sc, n, lo=(0, 0), hi=(1, 4 / n), ny=4)
    dt = sc.time.dt
    for _ in range(int(round(sc.time.t_end / dt))):
        s.advance(dt)
    m = s.fv.n_own
    x, p, v = s.fv.cx[:m], s.p[:m], s.fv.vol[:m]
    w = np.where(x > 0.5, np.clip(p, 0, None) * v, 0.0)
    xc = COMM.allreduce(float(np.sum(w * x))) / COMM.allreduce(float(np.sum(w)))
    speed = (xc - 0.5) / s.t
    assert speed == pytest.approx(c, rel=0.01)


@pytest.mark.mpi
@pytest.mark.parametrize("ratio", [1.0, 2.0])
def test_kh_initial_mode_amplitude(ratio):
    from hybrid.diagnostics.kh_mode import KHMode

    sc, s = _kh(64, ratio)
    m0 = KHMode(sc, COMM).record(s)["M"]
    assert m0 == pytest.approx(0.00646, rel=0.03)


@pytest.mark.mpi
def test_kh_steps_match_serial():
    """A few pressure-coupled steps on all ranks give the serial fields (1e-10)."""
    sc, s = _kh(16, 2.0)
    for _ in range(5):
        s.advance(0.01)
    n = s.fv.n_own
    mine = np.column_stack([s.fv.cx[:n], s.fv.cy[:n], s.p[:n], s.u[:n], s.alpha[:n]])
    allv = np.concatenate(COMM.allgather(mine))
    _, ser = _kh(16, 2.0, comm=MPI.COMM_SELF)
    for _ in range(5):
        ser.advance(0.01)
    m = ser.fv.n_own
    ref = np.column_stack([ser.fv.cx[:m], ser.fv.cy[:m], ser.p[:m], ser.u[:m], ser.alpha[:m]])
    key = lambda a: np.lexsort((np.round(a[:, 0], 9), np.round(a[:, 1], 9)))
    np.testing.assert_allclose(allv[key(allv)], ref[key(ref)], rtol=0, atol=1e-10)


@pytest.mark.slow
def test_kh_growth_rate_l128_density_ratio_1():
    """``hybrid run kelvin_helmholtz --set mode=vof`` at L/128: rate within 10%."""
    import hybrid.scenes as S
    from hybrid.run import run

    sc = S.make("kelvin_helmholtz", {"mode": "vof", "resolution": 384, "t_end": 1.25,
                                     "output_dt": 10.0})
    res = run(sc, out=None, quiet=True)
    assert res.summary["stable"]
    assert res.summary["growth_rate"] == pytest.approx(3.5327, rel=0.10)
    assert res.summary["M0"] == pytest.approx(0.00646, rel=0.03)


@pytest.mark.mpi
def test_dirichlet_inflow_fills_channel_at_the_imposed_rate():
    """Coupling entry point: u and alpha imposed on the left, p on the right."""
    from vof_meshes import channel_scene

    sc = channel_scene(gamma=1.0)
    s = _solver(sc, 16)
    k = len(s.boundary_facets("left"))
    s.set_dirichlet("left", u=np.tile([1.0, 0.0], (k, 1)), alpha=np.ones(k))
    s.set_dirichlet("right", p=np.zeros(len(s.boundary_facets("right"))))
    while s.t < 0.3 - 1e-12:
        s.advance(min(s.stable_dt(), 0.3 - s.t))
    n = s.fv.n_own
    du = COMM.allreduce(float(np.abs(s.u[:n] - [1.0, 0.0]).max()) if n else 0.0, op=MPI.MAX)
    assert du < 1e-8
    assert s.volume() == pytest.approx(0.3, rel=1e-10)
    m = s.mass()
    assert m["in"] == pytest.approx(0.3, rel=1e-6) and m["old"] == pytest.approx(0.7, rel=1e-6)

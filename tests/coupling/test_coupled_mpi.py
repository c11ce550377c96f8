"""Coupled KH on 2 ranks against serial: the VoF distributed, the SPH replicated."""

import numpy as np
import pytest
from mpi4py import MPI

from hybrid.coupling import build
from hybrid.scenes import make

COMM = MPI.COMM_WORLD


def _vof_fields(st, comm):
    vof = st.outer.vof
    n = vof.fv.n_own
    mine = np.column_stack([vof.fv.cx[:n], vof.fv.cy[:n], vof.p[:n], vof.u[:n], vof.alpha[:n],
                            vof.flow.mk[:, :n].T])
    allv = np.concatenate(comm.allgather(mine))
    return allv[np.lexsort((np.round(allv[:, 0], 9), np.round(allv[:, 1], 9)))]


@pytest.mark.mpi
def test_coupled_kh_on_all_ranks_equals_serial():
    """30 steps at L/36 with the same dt: particles (every rank holds all of them), VoF
    fields gathered by centroid and the per-fluid masses agree with the serial run."""
    scene = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 36})
    par = build(scene, COMM)
    ser = build(scene, MPI.COMM_SELF)
    for _ in range(30):
        dt = ser.stable_dt()
        assert par.stable_dt() == pytest.approx(dt, rel=1e-12)
        par.advance(dt)
        ser.advance(dt)
    P, Q = par.sph.particles, ser.sph.particles
    assert P.n == Q.n
    for k in ("x", "u", "rho", "m"):
        np.testing.assert_allclose(getattr(P, k)[: P.n], getattr(Q, k)[: Q.n], rtol=0,
                                   atol=1e-10, err_msg=k)
    assert np.array_equal(P.fluid[: P.n], Q.fluid[: Q.n])
    a, b = _vof_fields(par, COMM), _vof_fields(ser, MPI.COMM_SELF)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-10)
    worst = max(np.abs(getattr(P, k)[: P.n] - getattr(Q, k)[: Q.n]).max()
                for k in ("x", "u", "rho", "m"))
    print(f"max particle difference {worst:.3e}, VoF {np.abs(a - b).max():.3e}")
    m_par, m_ser = par.mass(), ser.mass()
    for k in m_ser:
        assert m_par[k] == pytest.approx(m_ser[k], rel=1e-13)
    # the particles are reported once (rank 0 samples them, every rank its own cells)
    assert COMM.allreduce(len(par.sample().x)) == len(ser.sample().x)
    assert par.counts() == ser.counts()

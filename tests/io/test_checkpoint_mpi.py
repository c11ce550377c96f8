"""Checkpoints of a coupled run on 2 ranks: stopped and resumed on the same ranks, the
run ends where an uninterrupted one does (issue 7). Serial resumes are bitwise
(``test_checkpoint.py``); on 2 ranks the VoF pressure solve is not reproducible to the
last bit between two runs (Krylov reductions), so the check is to round-off."""

from pathlib import Path

import numpy as np
import pytest
from mpi4py import MPI

from hybrid.run import run
from hybrid.scenes import make
from hybrid.sph.gather import gather_rows

COMM = MPI.COMM_WORLD


def _particles(st):
    P = st.sph.particles
    n = P.n_own
    rows = np.column_stack([P.gid[:n], P.kind[:n], P.fluid[:n], P.x[:n], P.u[:n], P.rho[:n],
                            P.m[:n]])
    rows = gather_rows(COMM, rows, root=None)
    return rows[np.argsort(rows[:, 0], kind="stable")]


def _vof(st):
    vof = st.outer.vof
    n = vof.fv.n_own
    mine = np.column_stack([vof.fv.cx[:n], vof.fv.cy[:n], vof.p[:n], vof.u[:n],
                            vof.alpha[:n], vof.flow.mk[:, :n].T])
    allv = np.concatenate(COMM.allgather(mine))
    return allv[np.lexsort((np.round(allv[:, 0], 9), np.round(allv[:, 1], 9)))]


@pytest.mark.mpi
def test_coupled_resume_on_two_ranks_ends_in_the_uninterrupted_state(tmp_path):
    """Coupled KH at L/36, 32 steps, a checkpoint every 8, stopped after 13. Measured:
    particles within 1.5e-13 of the uninterrupted run, the same ids, kinds and fluids."""
    d = Path(COMM.bcast(str(tmp_path), root=0))
    scene = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 36, "t_end": 0.02})
    whole = run(scene, out=d / "whole", quiet=True, checkpoint_every=8)
    stopped = d / "stopped"
    run(scene, out=stopped, quiet=True, checkpoint_every=8, max_steps=13)
    assert (stopped / "checkpoint" / f"state.{COMM.rank}.npz").exists()
    resumed = run(scene, out=stopped, quiet=True, resume=True)
    assert resumed.solver.step_index == whole.solver.step_index > 13
    a, b = _particles(whole.solver), _particles(resumed.solver)
    assert a.shape == b.shape
    assert np.array_equal(a[:, :3], b[:, :3])  # ids, kinds, fluids
    assert np.max(np.abs(a[:, 3:] - b[:, 3:])) <= 1e-10
    va, vb = _vof(whole.solver), _vof(resumed.solver)
    assert np.max(np.abs(va - vb)) <= 1e-10
    assert whole.series.keys() == resumed.series.keys()
    for k in whole.series:
        np.testing.assert_allclose(resumed.series[k], whole.series[k], rtol=1e-9, atol=1e-12)
    assert max(abs(v) for v in resumed.summary["mass_drift"].values()) <= 1e-12

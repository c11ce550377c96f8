"""Coupled runs on 2 ranks against serial: the VoF distributed by dolfinx, the SPH band
cut into slabs (hybrid/coupling/decomposition.py)."""

import numpy as np
import pytest
from mpi4py import MPI

from hybrid.coupling import build
from coupling.layouts import oblique_channel
from hybrid.coupling.decomposition import coupled_slabs
from hybrid.scenes import make
from hybrid.sph.gather import gather_rows
from hybrid.sph.particles import FLUID

COMM = MPI.COMM_WORLD


def _vof_fields(st, comm):
    vof = st.outer.vof
    n = vof.fv.n_own
    mine = np.column_stack([vof.fv.cx[:n], vof.fv.cy[:n], vof.p[:n], vof.u[:n], vof.alpha[:n],
                            vof.flow.mk[:, :n].T])
    allv = np.concatenate(comm.allgather(mine))
    return allv[np.lexsort((np.round(allv[:, 0], 9), np.round(allv[:, 1], 9)))]


def _particles(st):
    """Every rank's owned particles ``[gid, kind, fluid, x, u, rho, m]`` in gid order."""
    P = st.sph.particles
    n = P.n_own
    rows = np.column_stack([P.gid[:n], P.kind[:n], P.fluid[:n], P.x[:n], P.u[:n], P.rho[:n],
                            P.m[:n]])
    if st.comm is not None:
        rows = gather_rows(st.comm, rows, root=None)
    return rows[np.argsort(rows[:, 0], kind="stable")]


def _step_both(par, ser, steps):
    """``steps`` steps of the decomposed and the serial stepper with the serial ``dt``
    (``"auto"``: each its own planned step, which only such a step may end early; they
    agree to 1e-12): the same step sizes, particles, kinds and fluids at every step;
    returns the largest difference of the particles' values."""
    worst = 0.0
    for _ in range(steps):
        dt = ser.stable_dt()
        dt_par = par.stable_dt()
        assert dt_par == pytest.approx(dt, rel=1e-12)
        par.advance(dt_par if par.substeps == "auto" else dt)
        ser.advance(dt)
        assert par.t == pytest.approx(ser.t, rel=1e-12)
        a, b = _particles(par), _particles(ser)
        assert np.array_equal(a[:, :3], b[:, :3])  # the same particles, kinds, fluids
        worst = max(worst, float(np.abs(a - b).max()))
    return worst


def _same_vof_and_masses(par, ser):
    """The VoF fields (by centroid) to 1e-10 and the masses to 1e-13 of the serial run;
    returns both VoF field arrays."""
    v_par, v_ser = _vof_fields(par, COMM), _vof_fields(ser, MPI.COMM_SELF)
    np.testing.assert_allclose(v_par, v_ser, rtol=0, atol=1e-10)
    m_par, m_ser = par.mass(), ser.mass()
    for k in m_ser:
        assert m_par[k] == pytest.approx(m_ser[k], rel=1e-13)
    return v_par, v_ser


@pytest.mark.mpi
def test_coupled_kh_decomposed_equals_serial():
    """30 steps at L/36 with the same dt: each rank steps about half of the particles,
    and the particles (by global id), the VoF fields (by centroid) and the masses agree
    with the serial run. Not bitwise: the VoF's pressure solve on 2 ranks differs in the
    last bits (its Krylov reductions), which the ghost states pass on; measured 1.3e-13
    after 40 steps."""
    scene = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 36, "substeps": "1"})
    par = build(scene, COMM)
    ser = build(scene, MPI.COMM_SELF)
    assert (par.sph.halo is not None) == (COMM.size > 1) and ser.sph.halo is None
    total = ser.sph.particles.n
    own = COMM.allgather(par.sph.particles.n_own)
    assert sum(own) == total
    assert max(abs(k - total / COMM.size) for k in own) <= 0.05 * total
    worst = _step_both(par, ser, 30)
    assert worst <= 1e-10
    # the halo is a strip along the cuts, not the band
    assert par.sph.particles.n_halo < 0.5 * par.sph.particles.n_own or COMM.size == 1
    v_par, v_ser = _same_vof_and_masses(par, ser)
    # each particle reported once (by its owner), each cell by its owner
    assert COMM.allreduce(len(par.sample().x)) == len(ser.sample().x)
    c_par, c_ser = par.counts(), ser.counts()
    # the VoF floor's clipped dust (1e-19) follows the partition; the sizes do not
    for c in (c_par, c_ser):
        assert max(c.pop("vof_mass_clipped").values()) < 1e-15
    assert c_par == c_ser
    if COMM.rank == 0:
        print(f"max particle difference {worst:.3e}, VoF {np.abs(v_par - v_ser).max():.3e}")


@pytest.mark.mpi
def test_multirate_kh_decomposed_equals_serial():
    """30 VoF steps of the multi-rate scheme (``substeps=auto``; VoF Courant 0.1, so
    about 8 SPH steps each): particles, VoF fields and masses agree with the serial
    run to 1e-10, and the SPH steps are the same."""
    scene = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 36, "courant": 0.1})
    assert scene.time.substeps == "auto"
    par = build(scene, COMM)
    ser = build(scene, MPI.COMM_SELF)
    worst = _step_both(par, ser, 30)
    assert par.sph_steps == ser.sph_steps >= 5 * 30
    assert worst <= 1e-10
    v_par, v_ser = _same_vof_and_masses(par, ser)
    if COMM.rank == 0:
        print(f"multi-rate: max particle difference {worst:.3e}, VoF "
              f"{np.abs(v_par - v_ser).max():.3e}")


@pytest.mark.mpi
def test_channel_with_creation_removal_and_merging_is_bitwise():
    """An oblique stream through the band: particles are created at the inflow side,
    removed at the outflow side, migrate across the cut and the periodic wrap, and
    light ones and close pairs merge; with an analytic outer flow everything is deterministic, and the
    2-rank run equals the serial one bit for bit at every step (by global id)."""
    U = (0.3, 0.5)
    par, ser = oblique_channel(COMM, 20, U), oblique_channel(None, 20, U)
    for st in (par, ser):  # the slabs' neighbour search (EDIT_NEIGHBOURS), also on 1 rank
        st.sph.edit_rows = False
    for step in range(300):
        dt = ser.stable_dt()
        assert par.stable_dt() == dt
        par.advance(dt)
        ser.advance(dt)
        a, b = _particles(par), _particles(ser)
        assert a.shape == b.shape and np.array_equal(a, b), step
    for k in ("created", "removed", "merged", "merged_close"):
        assert par.stats[k] == ser.stats[k]
    assert ser.stats["created"] > 40 and ser.stats["removed"] > 40 and ser.stats["merged"] >= 1
    assert ser.stats["merged_close"] >= 1  # close pairs at the interface merged too
    assert par.sph.migrated > 0 or COMM.size == 1
    assert COMM.allreduce(int(np.count_nonzero(par.sph.particles.kind[: par.sph.particles.n_own]
                                               == FLUID))) == ser.counts()["n_particles"]
    assert np.array_equal(par.exchange.pending, ser.exchange.pending)


@pytest.mark.mpi
def test_coupled_resume_on_the_same_ranks_is_bitwise(tmp_path):
    """A decomposed coupled run checkpointed, stopped and resumed on as many ranks ends
    where the uninterrupted one does, bit for bit (particles by global id, VoF fields,
    series). This needs the same mesh partition in both runs: SCOTCH runs with one
    thread (hybrid/__init__.py); with several, two runs got different partitions."""
    from pathlib import Path

    from hybrid.run import run

    d = Path(COMM.bcast(str(tmp_path), root=0))
    scene = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 36, "t_end": 0.012,
                                      "substeps": "1"})
    whole = run(scene, out=d / "whole", quiet=True, checkpoint_every=6)
    stopped = d / "stopped"
    run(scene, out=stopped, quiet=True, checkpoint_every=6, max_steps=9)
    resumed = run(scene, out=stopped, quiet=True, resume=True)
    assert resumed.solver.step_index == whole.solver.step_index > 9
    assert np.array_equal(_particles(whole.solver), _particles(resumed.solver))
    assert np.array_equal(_vof_fields(whole.solver, COMM), _vof_fields(resumed.solver, COMM))
    assert whole.series == resumed.series


@pytest.mark.mpi
def test_slab_band_layout_answers_collectively():
    """Slabs over the ranks: ownership by slab, failures raised on every rank from the
    lowest rank that has one, sums over ranks, particles named by global id."""
    from types import SimpleNamespace

    from hybrid.coupling.decomposition import SlabBand
    from hybrid.errors import SolverFailure

    scene = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 36})
    slabs = coupled_slabs(scene, COMM.size, 0.1)
    band = SlabBand(COMM, SimpleNamespace(slabs=slabs))
    x = np.column_stack([np.linspace(0.01, 0.99, 50), np.full(50, 0.5)])
    mine = band.owns(x)
    assert np.array_equal(mine, slabs.owner(x) == COMM.rank)
    assert COMM.allreduce(int(mine.sum())) == 50
    assert band.sum(np.array([COMM.rank + 1.0]))[0] == COMM.size * (COMM.size + 1) / 2
    P = SimpleNamespace(gid=np.array([7, 9, 11]))
    assert band.name(P, 1) == 9
    band.raise_first(None)
    last = COMM.size - 1
    exc = SolverFailure(f"rank {last} failed", 5, 0.25) if COMM.rank == last else None
    with pytest.raises(SolverFailure, match=f"rank {last} failed"):
        band.raise_first(exc)

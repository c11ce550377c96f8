"""The SPH solver on the ranks of ``COMM_WORLD`` against the serial one (``COMM_SELF``).

Under ``mpirun -n 2`` every rank runs the serial case on ``COMM_SELF`` and the
distributed case on ``COMM_WORLD``; the distributed particles are gathered and matched
to the serial ones by global id. Run serially, both sides are the serial solver.
"""

import json
from pathlib import Path

import numpy as np
import pytest
from mpi4py import MPI

from helpers import box_scene
from hybrid.scenes import make
from hybrid.sph import build
from hybrid.sph.gather import gather_rows

COMM = MPI.COMM_WORLD
KEYS = ("x", "u", "rho")


def gathered(solver) -> dict[str, np.ndarray]:
    """Owned fluid and wall particles of all ranks, in global-id order."""
    P = solver.particles
    n = P.n_own
    rows = np.column_stack([P.gid[:n], P.x[:n], P.u[:n], P.rho[:n], P.kind[:n]])
    comm = solver.comm if solver.halo is not None else MPI.COMM_SELF
    rows = gather_rows(comm, rows, root=None)
    rows = rows[np.argsort(rows[:, 0], kind="stable")]
    return {"gid": rows[:, 0].astype(np.int64), "x": rows[:, 1:3], "u": rows[:, 3:5],
            "rho": rows[:, 5], "kind": rows[:, 6].astype(np.int64)}


def run_both(scene, steps: int):
    """Advance the distributed and the serial solver ``steps`` steps each with its own
    stable step; returns both, their gathered states and the two dt sequences."""
    par = build(scene, COMM)
    ser = build(scene, MPI.COMM_SELF)
    dts = ([], [])
    for _ in range(steps):
        for s, d in zip((par, ser), dts):
            dt = s.stable_dt()
            d.append(dt)
            s.advance(dt)
    return par, ser, gathered(par), gathered(ser), dts


def max_diff(a, b) -> dict[str, float]:
    assert np.array_equal(a["gid"], b["gid"]) and np.array_equal(a["kind"], b["kind"])
    return {k: float(np.max(np.abs(a[k] - b[k]))) for k in KEYS}


@pytest.fixture(scope="module")
def kh():
    sc = make("kelvin_helmholtz", {"mode": "sph", "resolution": 36})
    return run_both(sc, 30)


@pytest.mark.mpi
def test_kelvin_helmholtz_two_ranks_equals_serial(kh):
    par, ser, a, b, dts = kh
    assert len(a["gid"]) == 2 * 36 * 36
    diff = max_diff(a, b)
    assert max(diff.values()) <= 1e-10, diff
    assert np.allclose(dts[0], dts[1], rtol=1e-12, atol=0)
    assert par.counts() == ser.counts()
    for k, v in ser.mass().items():
        assert par.mass()[k] == pytest.approx(v, rel=1e-13)
    if COMM.size > 1:
        # the halo was in use: both ranks hold copies of the other's particles
        assert par.particles.n_halo > 0 and par.particles.n_own < len(a["gid"])


@pytest.mark.mpi
def test_kelvin_helmholtz_two_ranks_is_bitwise(kh):
    """Neighbour rows are built in global-id order, so each particle's sums run in the
    serial order and the result is bitwise the serial one (step sizes too)."""
    _, _, a, b, dts = kh
    for k in KEYS:
        assert np.array_equal(a[k], b[k]), k
    assert dts[0] == dts[1]


@pytest.mark.mpi
def test_migrating_two_fluid_box_equals_serial():
    """A box whose flow crosses the cuts between the slabs and the periodic wrap:
    particles migrate and the state still equals the serial one."""
    sc = box_scene(n=30, fluids=2, mu=0.01, c=2.0)
    par, ser, a, b, _ = run_both(sc, 40)
    diff = max_diff(a, b)
    assert max(diff.values()) <= 1e-10, diff
    moved = COMM.allreduce(par.migrated)
    if COMM.size > 1:
        assert moved > 0


@pytest.mark.mpi
@pytest.mark.parametrize("periodic", [(True, False), (False, True), (False, False)])
def test_walls_equal_serial(periodic):
    """Adami walls across the slabs (walls parallel to the slab axis) and at the ends of
    a non-periodic slab axis, with gravity."""
    sc = box_scene(n=24, fluids=2, mu=0.01, gravity=(0.0, -1.0), periodic=periodic)
    par, ser, a, b, _ = run_both(sc, 30)
    assert np.any(a["kind"] == 2)
    diff = max_diff(a, b)
    assert max(diff.values()) <= 1e-10, diff


def shared_dir(tmp_path: Path) -> Path:
    """Rank 0's temporary folder on every rank."""
    return Path(COMM.bcast(str(tmp_path), root=0))


@pytest.mark.mpi
def test_resume_on_the_same_ranks_is_bitwise(tmp_path):
    from hybrid.run import run

    d = shared_dir(tmp_path)
    scene = make("kelvin_helmholtz", {"mode": "sph", "resolution": 36, "t_end": 0.04,
                                      "series_dt": 0.01})
    whole = run(scene, out=d / "whole", quiet=True)
    stopped = d / "stopped"
    run(scene, out=stopped, quiet=True, checkpoint_every=20, max_steps=30)
    assert (stopped / "checkpoint" / f"state.{COMM.rank}.npz").exists()
    resumed = run(scene, out=stopped, quiet=True, resume=True)
    assert resumed.solver.step_index == whole.solver.step_index
    a, b = gathered(whole.solver), gathered(resumed.solver)
    for k in ("gid",) + KEYS:
        assert np.array_equal(a[k], b[k]), k
    assert whole.series == resumed.series
    assert whole.summary["ranks"] == COMM.size


@pytest.mark.mpi
def test_resume_on_other_ranks_is_refused(tmp_path):
    from hybrid.errors import ConfigError
    from hybrid.io import checkpoint
    from hybrid.run import run

    d = shared_dir(tmp_path) / "c"
    scene = make("kelvin_helmholtz", {"mode": "sph", "resolution": 36, "t_end": 0.01})
    run(scene, out=d, quiet=True, checkpoint_every=2, max_steps=2)
    COMM.barrier()
    # as if written by one rank more (every rank's record says so)
    meta, arrays = checkpoint.read(d, COMM.rank)
    meta["ranks"] = COMM.size + 1
    np.savez(d / "checkpoint" / f"state.{COMM.rank}.npz",
             __meta__=np.array(json.dumps(meta)), **arrays)
    COMM.barrier()
    with pytest.raises(ConfigError, match="resume it on as many"):
        run(scene, out=d, quiet=True, resume=True)


@pytest.mark.mpi
def test_write_fields_gathers_one_file_in_id_order(tmp_path):
    import meshio

    d = shared_dir(tmp_path)
    sc = make("kelvin_helmholtz", {"mode": "sph", "resolution": 36})
    par = build(sc, COMM)
    par.write_fields(d / "par", 0)
    if COMM.rank == 0:
        ser = build(sc, MPI.COMM_SELF)
        ser.write_fields(d / "ser", 0)
        a = meshio.read(d / "par" / "particles_00000.vtu")
        b = meshio.read(d / "ser" / "particles_00000.vtu")
        assert np.array_equal(a.point_data["id"], np.arange(len(b.points)))
        assert np.array_equal(a.points, b.points)
        for k in ("u", "rho", "p", "m", "fluid", "kind"):
            assert np.array_equal(a.point_data[k], b.point_data[k]), k
    COMM.barrier()


@pytest.mark.mpi
def test_failure_is_raised_on_every_rank():
    """A particle pushed out of the density band on one rank stops all ranks with the
    same message, naming its global id."""
    from hybrid.errors import SolverFailure

    sc = make("kelvin_helmholtz", {"mode": "sph", "resolution": 36})
    s = build(sc, COMM)
    P = s.particles
    target = 1000
    mine = np.flatnonzero(P.gid[: P.n_own] == target)
    if len(mine):
        P.rho[mine[0]] *= 3.0
    s.refresh()
    with pytest.raises(SolverFailure, match=f"particle {target} ") as info:
        s.advance(s.stable_dt())
    msgs = COMM.allgather(str(info.value))
    assert len(set(msgs)) == 1


@pytest.mark.mpi
def test_surface_tension_two_ranks_is_bitwise():
    """The static droplet with surface tension (walls, migration): the normals of the
    halo rows are exchanged between the two passes (``Halo.swap_arrays``) and the
    state is bitwise the serial one."""
    sc = make("static_droplet", {"mode": "sph", "resolution": 16})
    par, ser, a, b, dts = run_both(sc, 40)
    assert par.surface_tension is not None
    assert np.count_nonzero(par.surface_tension.ok) > 0
    if COMM.size > 1:  # the droplet spans the cut: halo rows carry normals
        P = par.particles
        assert par.surface_tension.ok[P.n_own:P.n].any()
    for k in KEYS:
        assert np.array_equal(a[k], b[k]), k
    assert dts[0] == dts[1]

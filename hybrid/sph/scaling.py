r"""``hybrid bench scaling``: strong and weak scaling of the SPH solver from 1 to 2 ranks,
and the hardware floor of the weak figure.

Every configuration runs :func:`hybrid.sph.bench.bench` in fresh processes with one
Numba thread each (``NUMBA_NUM_THREADS=1``: the SPH kernels are ``prange``-threaded,
and on a 2-core machine 1 rank x 1 thread against 2 ranks x 1 thread is the fair
comparison); 2 ranks under ``mpirun -n 2``, 1 rank without MPI:

* strong: the KH box (``case="kh"``, ``N`` particles) on 1 and 2 ranks, speed-up
  ``t_1(N) / t_2(N)``;
* weak: ``N`` on 2 ranks against ``N/2`` on 1 rank, the cost per particle-step in
  core time, ``R t / (N steps)`` (flat means ratio 1: the same wall time per step with
  twice the particles on twice the ranks). Like with like: the 1-rank reference is the
  KH box made two periods wide (``case="kh_wide"``, ``[0, 2L] x [-L, L]``, a square of
  ``N/2`` particles), which has the count, shape and lattice of each rank's slab of the
  KH box ``L x 2L`` on two ranks (a square of ``N/2`` owned particles plus the halo);
* hardware floor (``concurrent_pair``): two *independent* 1-rank runs of the weak
  reference started together (no MPI, no data shared; a file barrier lines up their
  timed steps), against one alone. On a machine whose two cores share caches, memory
  bandwidth or a hypervisor's time slices, two busy processes are slower than one
  whatever our code does; ``weak_floor_ratio = t_pair / t_alone`` (the slower of the
  pair) is the best weak ratio 2 ranks can show there, and ``weak_over_floor`` the part
  left to the decomposition (halo, migration, waits at the synchronisation points).

Configurations are interleaved repeat by repeat (drift of the machine hits all
alike) and the best (least disturbed) repeat of each is kept, with the median; the
load average before each run is reported with it, since the machine may be shared.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np


def _env() -> dict[str, str]:
    """This environment without the MPI launcher's variables, one thread per rank."""
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("OMPI_", "PMIX_", "PMI_", "HYDRA_"))}
    env.update({"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
                "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"})
    return env


def _command(ranks: int, n_particles: int, steps: int, case: str,
             sync: str | None = None, peers: int = 1) -> list[str]:
    """The worker command line (under ``mpirun -n ranks`` when ``ranks > 1``)."""
    cmd = [sys.executable, "-m", "hybrid.sph.scaling", "--worker", "--case", case,
           "-n", str(n_particles), "--steps", str(steps)]
    if sync is not None:
        cmd += ["--sync", sync, "--peers", str(peers)]
    if ranks > 1:
        mpirun = shutil.which("mpirun") or "mpirun"
        cmd = [mpirun, "--oversubscribe", "-n", str(ranks), "-x", "NUMBA_NUM_THREADS",
               "-x", "OMP_NUM_THREADS"] + cmd
    return cmd


def _result(cmd: Sequence[str], done: subprocess.CompletedProcess) -> dict[str, Any]:
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({done.returncode}): {done.stderr[-2000:]}")
    line = [ln for ln in done.stdout.splitlines() if ln.startswith("{")][-1]
    return json.loads(line)


def run_ranks(ranks: int, n_particles: int, steps: int, case: str = "kh") -> dict[str, Any]:
    """One ``bench(case, n_particles, steps)`` on ``ranks`` ranks; its result."""
    cmd = _command(ranks, n_particles, steps, case)
    load = os.getloadavg()[0]
    done = subprocess.run(cmd, env=_env(), capture_output=True, text=True, timeout=3600)
    out = _result(cmd, done)
    out["load_before"] = load
    return out


def run_pair(n_particles: int, steps: int, case: str = "kh_wide",
             copies: int = 2) -> dict[str, Any]:
    """``copies`` independent 1-rank runs started together; their timed steps start at
    one file barrier. ``wall_s`` is the slowest copy's, ``wall_s_each`` all of them."""
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="hybrid-pair-") as sync:
        cmds = [_command(1, n_particles, steps, case, sync=sync, peers=copies)
                for _ in range(copies)]
        procs = [subprocess.Popen(c, env=_env(), stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True) for c in cmds]
        outs = []
        for c, p in zip(cmds, procs):
            so, se = p.communicate(timeout=3600)
            outs.append(_result(c, subprocess.CompletedProcess(c, p.returncode, so, se)))
    walls = [o["wall_s"] for o in outs]
    return {"ranks": 1, "copies": copies, "case": case, "n_particles": outs[0]["n_particles"],
            "steps": steps, "wall_s": max(walls), "wall_s_each": walls,
            "cpu_s_each": [o["cpu_s"] for o in outs],
            "particle_steps_per_s": outs[0]["n_particles"] * steps / max(walls),
            "load_before": load}


def _row(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """The best (fastest) of ``runs`` with every repeat's wall time and load."""
    r = min(runs, key=lambda r: r["wall_s"])
    walls = [q["wall_s"] for q in runs]
    out = {"case": r.get("case", "kh"), "ranks": r["ranks"], "n_particles": r["n_particles"],
           "steps": r["steps"], "wall_s": r["wall_s"], "wall_s_all": walls,
           "wall_s_median": float(np.median(walls)),
           "particle_steps_per_s": r["particle_steps_per_s"],
           "us_per_particle_step": 1e6 * r["wall_s"] / (r["n_particles"] * r["steps"]),
           "comm_fraction": r.get("comm_fraction", 0.0),
           "bytes_per_step": r.get("bytes_per_step", 0.0),
           "halo_particles": r.get("halo_particles", 0),
           "load_before": [q["load_before"] for q in runs]}
    if "wall_s_each" in r:
        out["wall_s_each"] = r["wall_s_each"]
    for k in ("time_split_per_rank_s", "comm_split_per_rank_s"):
        if k in r:
            out[k] = r[k]
    return out


def scaling(n_particles: int = 28800, steps: int = 50, repeats: int = 5) -> dict[str, Any]:
    """Strong (``N`` on 1 and 2 ranks), weak (``N/2`` on 1 like with like, ``N`` on 2)
    and the hardware floor (two independent ``N/2`` runs at once against one).

    The figures use each configuration's best repeat; the ``*_median`` ones the
    medians (less optimistic when short foreign jobs disturb some repeats)."""
    half = n_particles // 2
    runs: dict[str, list[dict[str, Any]]] = {"1_rank_N": [], "2_ranks_N": [],
                                             "1_rank_N_half": [], "concurrent_pair": []}
    for _ in range(repeats):
        runs["1_rank_N"].append(run_ranks(1, n_particles, steps, "kh"))
        runs["2_ranks_N"].append(run_ranks(2, n_particles, steps, "kh"))
        runs["1_rank_N_half"].append(run_ranks(1, half, steps, "kh_wide"))
        runs["concurrent_pair"].append(run_pair(half, steps, "kh_wide"))
    rows = {k: _row(v) for k, v in runs.items()}
    one, two, ref, pair = (rows[k] for k in ("1_rank_N", "2_ranks_N", "1_rank_N_half",
                                             "concurrent_pair"))
    # core time per particle-step: R x wall / (N steps)
    weak = 2 * two["us_per_particle_step"] / ref["us_per_particle_step"]
    floor = pair["us_per_particle_step"] / ref["us_per_particle_step"]

    def med(row: dict[str, Any]) -> float:  # core us per particle-step, median repeat
        return row["ranks"] * row["wall_s_median"] / (row["n_particles"] * row["steps"])

    return {
        "case": "kh",
        "weak_reference_case": "kh_wide",
        "threads_per_rank": 1,
        "runs": rows,
        "strong_speedup": one["wall_s"] / two["wall_s"],
        "weak_cost_ratio": weak,
        "weak_floor_ratio": floor,
        "weak_over_floor": weak / floor,
        "strong_speedup_median": one["wall_s_median"] / two["wall_s_median"],
        "weak_cost_ratio_median": med(two) / med(ref),
        "weak_floor_ratio_median": med(pair) / med(ref),
        "load_average_end": list(os.getloadavg()),
        "cpus": os.cpu_count(),
    }


def _barrier(sync: str, peers: int, timeout: float = 600.0) -> None:
    """File barrier: announce this process in ``sync`` and wait for ``peers`` of them."""
    d = Path(sync)
    (d / f"ready.{os.getpid()}").touch()
    t0 = time.monotonic()
    while len(list(d.glob("ready.*"))) < peers:
        if time.monotonic() - t0 > timeout:
            raise RuntimeError(f"scaling barrier {sync}: {peers} peers did not arrive")
        time.sleep(0.0005)


def _worker(argv: Sequence[str] | None = None) -> int:
    """``python -m hybrid.sph.scaling --worker``: one bench, its JSON on stdout (rank 0)."""
    from hybrid.runtime import configure

    configure()
    from hybrid.sph.bench import bench

    p = argparse.ArgumentParser(prog="python -m hybrid.sph.scaling")
    p.add_argument("--worker", action="store_true", required=True)
    p.add_argument("--case", default="kh")
    p.add_argument("-n", type=int, required=True)
    p.add_argument("--steps", type=int, required=True)
    p.add_argument("--sync", default=None)
    p.add_argument("--peers", type=int, default=1)
    a = p.parse_args(argv)
    comm = None
    if int(os.environ.get("OMPI_COMM_WORLD_SIZE", os.environ.get("PMI_SIZE", "1"))) > 1:
        from mpi4py import MPI

        comm = MPI.COMM_WORLD
    barrier = (lambda: _barrier(a.sync, a.peers)) if a.sync else None
    out = bench(a.n, a.steps, case=a.case, term_split_on=False, comm=comm, barrier=barrier)
    if comm is None or comm.rank == 0:
        print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(_worker())

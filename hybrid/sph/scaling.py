r"""``hybrid bench scaling``: strong and weak scaling of the SPH solver from 1 to 2 ranks.

Runs ``hybrid bench sph --case kh --json`` under ``mpirun -n R`` with one Numba thread
per rank (``NUMBA_NUM_THREADS=1``: the SPH kernels are ``prange``-threaded, and on a
2-core machine 1 rank x 1 thread against 2 ranks x 1 thread is the fair comparison):

* strong: the same ``N`` on 1 and 2 ranks, speed-up ``t_1(N) / t_2(N)``;
* weak: ``N/2`` on 1 rank and ``N`` on 2 ranks, the cost per particle-step in core
  time, ``R t / (N steps)``, of the two (flat means ratio 1: the same wall time per step
  with twice the particles on twice the ranks).

Each configuration is run ``repeats`` times and the best (least disturbed) run is kept;
the load average before each run is reported with it, since the machine may be shared.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from typing import Any


def _env() -> dict[str, str]:
    """This environment without the MPI launcher's variables, one thread per rank."""
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("OMPI_", "PMIX_", "PMI_", "HYDRA_"))}
    env.update({"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
                "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"})
    return env


def run_ranks(ranks: int, n_particles: int, steps: int) -> dict[str, Any]:
    """One ``hybrid bench sph --case kh`` on ``ranks`` ranks; its JSON result."""
    mpirun = shutil.which("mpirun") or "mpirun"
    cmd = [mpirun, "--oversubscribe", "-n", str(ranks), "-x", "NUMBA_NUM_THREADS",
           "-x", "OMP_NUM_THREADS", sys.executable, "-m", "hybrid.cli", "bench", "sph",
           "--case", "kh", "-n", str(n_particles), "--steps", str(steps), "--json"]
    load = os.getloadavg()[0]
    done = subprocess.run(cmd, env=_env(), capture_output=True, text=True, timeout=3600)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({done.returncode}): {done.stderr[-2000:]}")
    line = [ln for ln in done.stdout.splitlines() if ln.startswith("{")][-1]
    out = json.loads(line)
    out["load_before"] = load
    return out


def _best(ranks: int, n: int, steps: int, repeats: int) -> dict[str, Any]:
    runs = [run_ranks(ranks, n, steps) for _ in range(repeats)]
    best = min(runs, key=lambda r: r["wall_s"])
    best["wall_s_all"] = [r["wall_s"] for r in runs]
    best["load_before_all"] = [r["load_before"] for r in runs]
    return best


def _row(r: dict[str, Any]) -> dict[str, Any]:
    return {"ranks": r["ranks"], "n_particles": r["n_particles"], "steps": r["steps"],
            "wall_s": r["wall_s"], "wall_s_all": r["wall_s_all"],
            "particle_steps_per_s": r["particle_steps_per_s"],
            "us_per_particle_step": 1e6 * r["wall_s"] / (r["n_particles"] * r["steps"]),
            "comm_fraction": r.get("comm_fraction", 0.0),
            "bytes_per_step": r.get("bytes_per_step", 0.0),
            "halo_particles": r.get("halo_particles", 0),
            "load_before": r["load_before_all"]}


def scaling(n_particles: int = 28800, steps: int = 50, repeats: int = 3) -> dict[str, Any]:
    """Strong (``N`` on 1 and 2 ranks) and weak (``N/2`` on 1, ``N`` on 2) scaling."""
    one = _best(1, n_particles, steps, repeats)
    two = _best(2, n_particles, steps, repeats)
    half = _best(1, n_particles // 2, steps, repeats)
    rows = {"1_rank_N": _row(one), "2_ranks_N": _row(two), "1_rank_N_half": _row(half)}
    return {
        "case": "kh",
        "threads_per_rank": 1,
        "runs": rows,
        "strong_speedup": one["wall_s"] / two["wall_s"],
        # core time per particle-step: R x wall / (N steps)
        "weak_cost_ratio": (2 * rows["2_ranks_N"]["us_per_particle_step"]
                            / rows["1_rank_N_half"]["us_per_particle_step"]),
        "load_average_end": list(os.getloadavg()),
        "cpus": os.cpu_count(),
    }

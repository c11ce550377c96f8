"""Benchmark of the coupled Kelvin–Helmholtz case: cost split and speed-up over SPH-only."""

from __future__ import annotations

import time
from typing import Any


def bench(resolution: int = 120, steps: int = 100, comm: Any = None) -> dict[str, Any]:
    """Run ``steps`` coupled steps and as many SPH-only steps of the seed's KH case at
    ``L/dx = resolution``; report the split of a coupled step (SPH, coupling, VoF), the
    coupling overhead, and the cost per unit simulated time of both runs (the coupled
    run's ``dt`` is the SPH's, so the ratio of cost per step and of ``dt`` both enter).

    On a communicator of several ranks both runs are distributed (the coupled SPH band
    in slabs, :mod:`hybrid.coupling.decomposition`); wall times are rank 0's between
    barriers, the split is rank 0's, and ``rank_particles`` lists each rank's fluid
    particles at the end (the load).
    """
    import numba

    from hybrid.run import build_solver
    from hybrid.scenes import make
    from hybrid.sph.particles import FLUID

    ranks = 1 if comm is None else comm.size
    out: dict[str, Any] = {"resolution": resolution, "steps": steps,
                           "threads": numba.get_num_threads(), "ranks": ranks}
    per_time = {}
    for mode in ("coupled", "sph"):
        scene = make("kelvin_helmholtz", {"mode": mode, "resolution": resolution})
        solver = build_solver(scene, comm)
        solver.advance(solver.stable_dt())  # compile and warm up
        if mode == "coupled":
            for k in solver.timers:
                solver.timers[k] = 0.0
        sph = solver.sph if mode == "coupled" else solver
        builds0 = sph.nl.builds
        t_sim0 = solver.t
        if comm is not None:
            comm.Barrier()
        t0 = time.perf_counter()
        for _ in range(steps):
            solver.advance(solver.stable_dt())
        if comm is not None:
            comm.Barrier()
        wall = time.perf_counter() - t0
        per_time[mode] = wall / (solver.t - t_sim0)
        out[f"{mode}_wall_s"] = wall
        out[f"{mode}_s_per_step"] = wall / steps
        out[f"{mode}_n_particles"] = solver.counts()["n_particles"]
        # every particle the SPH sums run over (fluid and, coupled, the ghosts)
        P = sph.particles
        rows = int(P.n_own)
        own = int((P.kind[: P.n_own] == FLUID).sum())
        if comm is not None:
            rows = comm.allreduce(rows)
            out[f"{mode}_rank_particles"] = comm.allgather(own)
        out[f"{mode}_n_sph_rows"] = rows
        out[f"{mode}_neighbour_builds"] = int(sph.nl.builds - builds0)
        if mode == "coupled":
            tm = dict(solver.timers)
            total = sum(tm.values())
            out["coupled_split_s"] = tm
            out["coupling_overhead"] = tm["coupling"] / total
            # the rest of the wall time: the step-size reductions of both solvers
            out["coupled_other_s"] = wall - total
            out["created"] = int(solver.stats["created"])
            out["removed"] = int(solver.stats["removed"])
            out["n_cells"] = solver.counts()["n_cells"]
    out["coupled_wall_per_sim_time"] = per_time["coupled"]
    out["sph_wall_per_sim_time"] = per_time["sph"]
    out["speedup_coupled_over_sph"] = per_time["sph"] / per_time["coupled"]
    return out

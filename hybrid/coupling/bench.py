"""Benchmark of the coupled Kelvin–Helmholtz case: cost split and speed-up over SPH-only."""

from __future__ import annotations

import time
from typing import Any


def _timed(solver: Any, sph: Any, sph_steps: int, comm: Any) -> tuple[float, float, int]:
    """Advance ``solver`` by whole steps until its SPH has taken at least ``sph_steps``
    steps; ``(wall s, simulated time, SPH steps)`` of that stretch (rank 0's wall time
    between barriers on several ranks)."""
    n0, t0_sim = sph.step_index, solver.t
    if comm is not None:
        comm.Barrier()
    t0 = time.perf_counter()
    while sph.step_index - n0 < sph_steps:
        solver.advance(solver.stable_dt())
    if comm is not None:
        comm.Barrier()
    return time.perf_counter() - t0, solver.t - t0_sim, sph.step_index - n0


#: the timed steps of each run are taken in this many rounds, the runs in turn within
#: each round, so that a change of the machine's speed during the benchmark slows every
#: run alike instead of the one that happened to run then
ROUNDS = 4


def bench(resolution: int = 120, steps: int = 100, comm: Any = None,
          schemes: tuple[str, ...] = ("auto", "1"),
          band_half_width: float = 0.25) -> dict[str, Any]:
    """The seed's KH case at ``L/dx = resolution``: SPH-only and the coupled run with each
    of ``schemes`` (``Time.substeps``: ``"auto"`` multi-rate, ``"1"`` single-rate), each
    for at least ``steps`` SPH steps after one warm-up step, in this process, in
    :data:`ROUNDS` interleaved rounds; the coupled SPH band is
    ``y in L/2 ± band_half_width L`` (the seed's 0.25).

    Reports per scheme (keys ``coupled_*`` for the first, ``coupled_<scheme>_*`` for the
    others): wall time, SPH steps, VoF steps, the split of the wall time into SPH,
    coupling (ghosts, Shepard, exchange, merging, facet data) and VoF, the coupling plus
    VoF share, and the speed-up in wall time per unit simulated time over SPH-only.

    On a communicator of several ranks every run is distributed (the coupled SPH band in
    slabs, :mod:`hybrid.coupling.decomposition`); wall times are rank 0's between
    barriers, the split is rank 0's, and ``rank_particles`` lists each rank's fluid
    particles at the end (the load).
    """
    import numba

    from hybrid.run import build_solver
    from hybrid.scenes import make
    from hybrid.sph.particles import FLUID

    ranks = 1 if comm is None else comm.size
    out: dict[str, Any] = {"resolution": resolution, "steps": steps,
                           "threads": numba.get_num_threads(), "ranks": ranks,
                           "schemes": list(schemes), "band_half_width": band_half_width}
    runs = [("sph", "sph", None)] + [
        ("coupled" if k == 0 else f"coupled_{s}", "coupled", s) for k, s in enumerate(schemes)]
    built = []
    for key, mode, sub in runs:
        params: dict[str, Any] = {"mode": mode, "resolution": resolution}
        if sub is not None:
            params["substeps"] = sub
            params["band_half_width"] = band_half_width
        solver = build_solver(make("kelvin_helmholtz", params), comm)
        solver.advance(solver.stable_dt())  # compile and warm up
        coupled = mode == "coupled"
        sph = solver.sph if coupled else solver
        if coupled:
            for k in solver.timers:
                solver.timers[k] = 0.0
        built.append((key, solver, sph, coupled, sph.nl.builds, solver.step_index))
    timed = {key: [0.0, 0.0, 0] for key, *_ in built}
    for r in range(ROUNDS):
        share = steps * (r + 1) // ROUNDS - steps * r // ROUNDS
        for key, solver, sph, *_ in built:
            wall, sim, n_sph = _timed(solver, sph, share, comm)
            timed[key] = [timed[key][0] + wall, timed[key][1] + sim, timed[key][2] + n_sph]
    per_time = {}
    for key, solver, sph, coupled, builds0, outer0 in built:
        wall, sim, n_sph = timed[key]
        per_time[key] = wall / sim
        out[f"{key}_wall_s"] = wall
        out[f"{key}_sph_steps"] = n_sph
        out[f"{key}_s_per_sph_step"] = wall / n_sph
        out[f"{key}_n_particles"] = solver.counts()["n_particles"]
        # every particle the SPH sums run over (fluid and, coupled, the ghosts)
        P = sph.particles
        rows = int(P.n_own)
        own = int((P.kind[: P.n_own] == FLUID).sum())
        if comm is not None:
            rows = comm.allreduce(rows)
            out[f"{key}_rank_particles"] = comm.allgather(own)
        out[f"{key}_n_sph_rows"] = rows
        out[f"{key}_neighbour_builds"] = int(sph.nl.builds - builds0)
        if coupled:
            tm = dict(solver.timers)
            total = sum(tm.values())
            out[f"{key}_vof_steps"] = solver.step_index - outer0
            out[f"{key}_split_s"] = tm
            out[f"{key}_coupling_overhead"] = tm["coupling"] / total
            out[f"{key}_coupling_and_vof_share"] = (tm["coupling"] + tm["outer"]) / wall
            # the rest of the wall time: the step-size reductions of both solvers
            out[f"{key}_other_s"] = wall - total
            out[f"{key}_created"] = int(solver.stats["created"])
            out[f"{key}_removed"] = int(solver.stats["removed"])
            out["n_cells"] = solver.counts()["n_cells"]
    for key in per_time:
        out[f"{key}_wall_per_sim_time"] = per_time[key]
        if key != "sph":
            out[f"speedup_{key}_over_sph"] = per_time["sph"] / per_time[key]
    return out

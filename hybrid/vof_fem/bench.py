"""``hybrid bench vof``: throughput and time split of the VoF solver (a flat dict).

``bench(n, steps, case)`` builds the scene through the normal path (gmsh mesh,
dolfinx distribution), runs two warm-up steps (Numba and PETSc set-up), then ``steps``
timed steps, and returns cell-steps per second with the split into reconstruction,
advection, momentum, assembly and KSP solve (with iterations).

Cases: ``"kh"`` the pressure-coupled two-fluid Kelvin–Helmholtz box with ``n x 2n``
cells (density ratio 2, viscous); ``"vortex"`` the prescribed-velocity single vortex on
``n x n`` quadrilaterals (advection only).
"""

from __future__ import annotations

import time
from typing import Any

CASES = ("kh", "vortex")


def bench(n: int = 128, steps: int = 20, case: str = "kh", comm: Any = None) -> dict:
    """Run the benchmark; the same dict on every rank."""
    from mpi4py import MPI

    import hybrid.scenes as S
    from hybrid.errors import ConfigError
    from hybrid.vof_fem import build

    comm = MPI.COMM_WORLD if comm is None else comm
    if case not in CASES:
        raise ConfigError(f"case = {case!r} is not allowed: one of {CASES}")
    if n < 4 or steps < 1:
        raise ConfigError(f"n = {n!r}, steps = {steps!r}: need n >= 4 and steps >= 1")
    if case == "kh":
        scene = S.make("kelvin_helmholtz", {"mode": "vof", "resolution": 3 * n,
                                            "density_ratio": 2.0})
    else:
        scene = S.make("single_vortex", {"n": n})
    t0 = time.perf_counter()
    solver = build(scene, comm)
    setup = time.perf_counter() - t0
    dt = solver.stable_dt()
    for _ in range(2):
        solver.advance(dt)
    for k in solver.timers:
        solver.timers[k] = 0.0
    its0 = solver.ksp_iterations
    mixed = 0
    comm.Barrier()
    t0 = time.perf_counter()
    for _ in range(steps):
        solver.advance(dt)
        mixed += solver.recon.n_mixed
    comm.Barrier()
    wall = comm.allreduce(time.perf_counter() - t0, op=MPI.MAX)
    # per-part time averaged over ranks (the sum stays below the slowest rank's wall)
    split = {k: comm.allreduce(v) / comm.size for k, v in solver.timers.items()}
    n_cells = solver.counts()["n_cells"]
    its = solver.ksp_iterations - its0
    out = {
        "case": case,
        "n": n,
        "n_cells": n_cells,
        "steps": steps,
        "ranks": comm.size,
        "setup_s": comm.allreduce(setup, op=MPI.MAX),
        "wall_s": wall,
        "s_per_step": wall / steps,
        "cell_steps_per_s": n_cells * steps / wall,
        **{f"{k}_s": v for k, v in split.items()},
        "other_s": max(0.0, wall - sum(split.values())),
        "ksp_iterations": its,
        "ksp_iterations_per_step": its / steps,
        "mixed_cells_per_step": comm.allreduce(mixed) / steps,
        "dt": dt,
    }
    return out


def main() -> None:  # pragma: no cover - thin CLI for quick checks
    import argparse
    import json

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, default=128)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--case", default="kh", choices=CASES)
    a = ap.parse_args()
    out = bench(a.n, a.steps, a.case)
    from mpi4py import MPI

    if MPI.COMM_WORLD.rank == 0:
        print(json.dumps(out, indent=2))


if __name__ == "__main__":  # pragma: no cover
    main()

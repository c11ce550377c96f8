"""``run(scene) -> Result``: build the solver the scene asks for and drive its time loop.

The loop is the same for every mode: pick ``dt`` (fixed, or the solver's stable step,
shortened to land on output times and ``t_end``), advance, record the scene's analyses
at series times, write fields at output times, and stop cleanly on a
:class:`~hybrid.errors.SolverFailure` after restoring and writing the last good state.
Results follow the output contract of the README: ``summary.json``, ``series.csv``,
``fields/``, ``figures/``.
"""

from __future__ import annotations

import math
import subprocess
import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hybrid import __version__
from hybrid.errors import ConfigError, SolverFailure
from hybrid.runtime import configure
from hybrid.scene import Scene


@dataclass
class Result:
    """What a run produced: the summary (as written), the series, the output folder."""

    summary: dict[str, Any]
    series: dict[str, list[float]] = field(default_factory=dict)
    out: Path | None = None
    solver: Any = None


def build_solver(scene: Scene, comm: Any = None) -> Any:
    """The solver for ``scene.mode``; only that mode's modules are imported, after the
    process-wide settings of :func:`hybrid.runtime.configure`."""
    configure()
    mode = scene.mode
    if mode == "sph":
        from hybrid.sph import build
    elif mode == "vof":
        from hybrid.vof_fem import build
    else:
        from hybrid.coupling import build
    return build(scene, comm)


def code_version() -> str:
    """Package version plus the git commit of the checkout, when there is one."""
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True, cwd=Path(__file__).parent, timeout=5)
        sha = rev.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        sha = ""
    return f"{__version__}+{sha}" if sha else __version__


def health(sample: Any, rho0: np.ndarray, comm: Any) -> dict[str, float]:
    """Largest density deviation ``|rho / rho_ref - 1|`` (``rho_ref = sum alpha_k rho0_k``)
    and the bounds of the volume fractions, reduced over ranks."""
    if len(sample.rho):
        ref = sample.alpha @ rho0
        dev = float(np.max(np.abs(sample.rho / ref - 1.0)))
        a_lo, a_hi = float(sample.alpha.min()), float(sample.alpha.max())
    else:
        dev, a_lo, a_hi = 0.0, np.inf, -np.inf
    if comm is not None and comm.size > 1:
        from mpi4py import MPI

        dev = comm.allreduce(dev, op=MPI.MAX)
        a_lo = comm.allreduce(a_lo, op=MPI.MIN)
        a_hi = comm.allreduce(a_hi, op=MPI.MAX)
    return {"rho_dev": dev, "alpha_lo": a_lo, "alpha_hi": a_hi}


def _jsonable(d: dict[str, Any]) -> Any:
    """``d`` as it comes back from JSON (tuples become lists)."""
    import json

    return json.loads(json.dumps(d))


def _default_comm(comm: Any) -> Any:
    if comm is not None:
        return comm
    try:
        from mpi4py import MPI
    except ImportError:  # pragma: no cover - mpi4py is part of the stack
        return None
    return MPI.COMM_WORLD


def run(scene: Scene, out: Path | str | None = None, comm: Any = None,
        quiet: bool = False, max_steps: int | None = None,
        checkpoint_every: int | None = None, resume: bool = False) -> Result:
    """Validate ``scene``, run it to ``t_end`` and write the results to ``out``.

    The process-wide settings of :func:`hybrid.runtime.configure` are made first.

    Parameters
    ----------
    scene : the scene; validated first (``ConfigError`` before anything runs).
    out : results folder; None writes nothing (tests).
    comm : MPI communicator (default ``COMM_WORLD``).
    quiet : no progress bar.
    max_steps : stop after this many steps (smoke tests and benchmarks).
    checkpoint_every : write the full state to ``out/checkpoint`` every this many steps
        (a resumed run keeps the schedule of the checkpoint unless given another; a run
        resumed from a scheduled checkpoint ends bitwise as the uninterrupted run with
        the same schedule, serially)
        (atomically; :mod:`hybrid.io.checkpoint`).
    resume : continue from the checkpoint in ``out`` instead of the initial condition.
    """
    configure()
    from hybrid import diagnostics
    from hybrid.diagnostics.mass import mass_report
    from hybrid.io.progress import Progress

    scene.validate()
    comm = _default_comm(comm)
    rank = 0 if comm is None else comm.rank
    out = Path(out) if out is not None else None
    wall0 = _time.perf_counter()

    solver = build_solver(scene, comm)
    analyses = diagnostics.build(scene, comm)
    series: dict[str, list[float]] = {"t": []}

    rho0 = np.array([f.rho0 for f in scene.fluids])

    def record() -> None:
        series["t"].append(solver.t)
        for k, v in health(solver.sample(), rho0, comm).items():
            series.setdefault(k, []).append(v)
        for a in analyses:
            for k, v in a.record(solver).items():
                series.setdefault(k, []).append(float(v))

    t_end = scene.time.t_end
    out_every = scene.output.every
    ser_every = scene.output.series_every
    fields_on = out is not None and scene.output.fields
    field_index = 0

    def write_fields(sub: str | None = None) -> None:
        nonlocal field_index
        d = out / "fields" / sub if sub else out / "fields"  # type: ignore[operator]
        solver.write_fields(d, field_index)
        field_index += 1

    from hybrid.io import checkpoint

    if checkpoint_every is not None and (out is None or checkpoint_every < 1):
        raise ConfigError(f"--checkpoint-every {checkpoint_every!r}: needs a results folder "
                          "and a positive number of steps")
    wall_before = 0.0
    if resume:
        if out is None:
            raise ConfigError("--resume needs the results folder of the run")
        meta, arrays = checkpoint.read(out, rank)
        size = 1 if comm is None else comm.size
        if meta.get("ranks", 1) != size:
            raise ConfigError(f"--resume {out}: the checkpoint was written by "
                              f"{meta.get('ranks', 1)} ranks; resume it on as many, not on "
                              f"{size}")
        if meta["scene"] != scene.name or meta["params"] != _jsonable(dict(scene.params)):
            raise ConfigError(f"--resume {out}: the checkpoint is of scene {meta['scene']!r} "
                              f"with {meta['params']}, not of {scene.name!r} with "
                              f"{dict(scene.params)}")
        for a in analyses:  # analyses that keep a reference to t = 0 take it first
            a.record(solver)
        checkpoint.restore(solver, arrays)
        series = {k: list(v) for k, v in meta["series"].items()}
        field_index, next_out, next_ser = meta["field_index"], meta["next_out"], meta["next_ser"]
        mass0, dt_min, dt_max = meta["mass0"], meta["dt_min"], meta["dt_max"]
        wall_before = meta["wall_s"]
        if checkpoint_every is None:  # the resumed run keeps the schedule it was run with
            checkpoint_every = meta.get("checkpoint_every")
    else:
        if out is not None and checkpoint_every and rank == 0:
            checkpoint.clear(out)  # a fresh run never resumes an older run's state
        mass0 = solver.mass()
        record()
        if fields_on:
            write_fields()
        next_out = out_every if out_every > 0 else math.inf
        next_ser = ser_every if ser_every > 0 else math.inf
        dt_min, dt_max = math.inf, 0.0
    last_checkpoint: str | None = None

    def save_checkpoint() -> None:
        nonlocal last_checkpoint
        meta = {"scene": scene.name, "params": dict(scene.params), "t": solver.t,
                "step": solver.step_index, "series": series, "field_index": field_index,
                "next_out": next_out, "next_ser": next_ser, "mass0": mass0,
                "dt_min": dt_min, "dt_max": dt_max,
                "wall_s": wall_before + _time.perf_counter() - wall0,
                "code_version": code_version(), "ranks": 1 if comm is None else comm.size,
                "checkpoint_every": checkpoint_every}
        if hasattr(solver, "on_checkpoint"):  # e.g. the VoF's AMG: set up afresh next
            solver.on_checkpoint()
        d = checkpoint.write(out, solver, meta, rank)  # type: ignore[arg-type]
        last_checkpoint = f"{d} (step {solver.step_index}, t = {solver.t:.6g})"

    failure: str | None = None
    progress = Progress(t_end, f"{scene.name} [{scene.mode}]", enabled=not quiet and rank == 0)
    progress.update(solver.t)
    eps = 1e-12 * t_end
    try:
        while solver.t < t_end - eps:
            if max_steps is not None and solver.step_index >= max_steps:
                break
            dt = scene.time.dt if scene.time.dt is not None else solver.stable_dt()
            target = min(t_end, next_out, next_ser)
            if solver.t + dt > target - eps:
                dt = target - solver.t
            elif solver.t + 2 * dt > target:  # avoid a sliver step before the target
                dt = 0.5 * (target - solver.t)
            dt_min, dt_max = min(dt_min, dt), max(dt_max, dt)
            solver.advance(dt)
            progress.update(solver.t, dt=dt, step=solver.step_index)
            if solver.t >= next_ser - eps:
                record()
                next_ser += ser_every
            if solver.t >= next_out - eps:
                if fields_on:
                    write_fields()
                next_out += out_every
            if checkpoint_every and solver.step_index % checkpoint_every == 0:
                save_checkpoint()
    except SolverFailure as exc:
        failure = str(exc)
        if last_checkpoint is not None:
            failure += f"; last good checkpoint: {last_checkpoint}"
        solver.restore_last_good()
        if out is not None:
            write_fields("last_good")
    finally:
        progress.close()
    if failure is None and (not series["t"] or series["t"][-1] < solver.t - eps):
        record()
    if failure is None and fields_on and out_every <= 0:
        write_fields()

    summary: dict[str, Any] = {
        "scene": scene.name,
        "scene_hash": scene.hash(),
        "code_version": code_version(),
        "mode": scene.mode,
        "params": dict(scene.params),
        **solver.counts(),
        "ranks": 1 if comm is None else comm.size,
        "steps": solver.step_index,
        "t_end": solver.t,
        "dt_min": dt_min if dt_min < math.inf else None,
        "dt_max": dt_max if dt_max > 0 else None,
        "wall_s": None,
        "mass": mass_report(mass0, solver.mass(),
                            solver.net_inflow() if hasattr(solver, "net_inflow") else None),
        "stable": failure is None,
        "failure": failure,
    }
    summary["mass_drift"] = summary["mass"]["drift"]
    summary["rho_dev_max"] = max(series["rho_dev"]) if series["rho_dev"] else None
    summary["alpha_bounds"] = [min(series["alpha_lo"]), max(series["alpha_hi"])]
    for a in analyses:
        summary.update(a.finish(solver, series))
    summary["wall_s"] = wall_before + _time.perf_counter() - wall0
    if out is not None and rank == 0:
        from hybrid.io.figures import plot_series
        from hybrid.io.series import write_series
        from hybrid.io.summary import write_summary

        write_summary(out, summary)
        write_series(out / "series.csv", series)
        if scene.output.figures:
            plot_series(out / "figures", series, f"{scene.name} [{scene.mode}]")
    return Result(summary=summary, series=series, out=out, solver=solver)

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
from hybrid.scenes.registry import SCENE_FILES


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
        from hybrid.coupling.open_boundary import open_sides

        if open_sides(scene):
            from hybrid.coupling.open_boundary import build
        else:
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


def step_size(t: float, dt: float, target: float, eps: float) -> float:
    """``dt`` shortened to land on ``target`` (the next output or series time, or
    ``t_end``): the rest when the step would reach it (within ``eps``), half the rest
    when two steps would pass it (no sliver step before the target)."""
    if t + dt > target - eps:
        return target - t
    if t + 2 * dt > target:
        return 0.5 * (target - t)
    return dt


@dataclass
class _Loop:
    """What the time loop carries from step to step (a checkpoint saves it): the
    series, the next output and series times, the written field index, the initial
    mass, the extreme steps, the wall time of earlier runs of a resumed run, the
    checkpoint schedule and the last checkpoint written."""

    series: dict[str, list[float]]
    next_out: float = math.inf
    next_ser: float = math.inf
    field_index: int = 0
    mass0: Any = None
    dt_min: float = math.inf
    dt_max: float = 0.0
    wall_before: float = 0.0
    checkpoint_every: int | None = None
    last_checkpoint: str | None = None


class _Driver:
    """One run of a built solver, phase by phase (see :func:`run`)."""

    def __init__(self, scene: Scene, solver: Any, comm: Any, out: Path | None,
                 wall0: float) -> None:
        from hybrid import diagnostics

        self.scene, self.solver, self.comm, self.out, self.wall0 = scene, solver, comm, out, wall0
        self.rank = 0 if comm is None else comm.rank
        self.analyses = diagnostics.build(scene, comm)
        self.rho0 = np.array([f.rho0 for f in scene.fluids])
        self.fields_on = out is not None and scene.output.fields
        self.state = _Loop(series={"t": []})

    # ------------------------------------------------------------- recording
    def record(self) -> None:
        """Append the time, the health values and the scene's analyses to the series."""
        series, solver = self.state.series, self.solver
        series["t"].append(solver.t)
        for k, v in health(solver.sample(), self.rho0, self.comm).items():
            series.setdefault(k, []).append(v)
        for a in self.analyses:
            for k, v in a.record(solver).items():
                series.setdefault(k, []).append(float(v))

    def write_fields(self, sub: str | None = None) -> None:
        """Write the fields under ``out/fields`` (or ``out/fields/sub``), next index."""
        d = self.out / "fields" / sub if sub else self.out / "fields"  # type: ignore[operator]
        self.solver.write_fields(d, self.state.field_index)
        self.state.field_index += 1

    def save_checkpoint(self) -> None:
        """Write the full state and the loop's to ``out/checkpoint``."""
        from hybrid.io import checkpoint

        st, solver, comm = self.state, self.solver, self.comm
        meta = {"scene": self.scene.name, "scene_file": SCENE_FILES.get(self.scene.name),
                "params": dict(self.scene.params), "scene_hash": self.scene.hash(),
                "t": solver.t,
                "step": solver.step_index, "series": st.series,
                "field_index": st.field_index, "next_out": st.next_out,
                "next_ser": st.next_ser, "mass0": st.mass0,
                "dt_min": st.dt_min, "dt_max": st.dt_max,
                "wall_s": st.wall_before + _time.perf_counter() - self.wall0,
                "code_version": code_version(), "ranks": 1 if comm is None else comm.size,
                "checkpoint_every": st.checkpoint_every}
        solver.on_checkpoint()
        d = checkpoint.write(self.out, solver, meta, self.rank)  # type: ignore[arg-type]
        st.last_checkpoint = f"{d} (step {solver.step_index}, t = {solver.t:.6g})"

    # --------------------------------------------------------------- phases
    def start(self, checkpoint_every: int | None) -> None:
        """A fresh run: record and write the initial state, first output times."""
        from hybrid.io import checkpoint

        st, out = self.state, self.out
        if out is not None and checkpoint_every and self.rank == 0:
            checkpoint.clear(out)  # a fresh run never resumes an older run's state
        st.checkpoint_every = checkpoint_every
        st.mass0 = self.solver.mass()
        self.record()
        if self.fields_on:
            self.write_fields()
        every, ser_every = self.scene.output.every, self.scene.output.series_every
        st.next_out = every if every > 0 else math.inf
        st.next_ser = ser_every if ser_every > 0 else math.inf

    def resume(self, checkpoint_every: int | None) -> None:
        """Continue from the checkpoint in ``out``: the solver's state and the loop's (a
        run resumed without a schedule keeps the checkpoint's)."""
        from hybrid.io import checkpoint

        scene, out, comm, st = self.scene, self.out, self.comm, self.state
        if out is None:
            raise ConfigError("--resume needs the results folder of the run")
        meta, arrays = checkpoint.read(out, self.rank)
        size = 1 if comm is None else comm.size
        if meta.get("ranks", 1) != size:
            raise ConfigError(f"--resume {out}: the checkpoint was written by "
                              f"{meta.get('ranks', 1)} ranks; resume it on as many, not on "
                              f"{size}")
        if meta["scene"] != scene.name or meta["params"] != _jsonable(dict(scene.params)):
            raise ConfigError(f"--resume {out}: the checkpoint is of scene {meta['scene']!r} "
                              f"with {meta['params']}, not of {scene.name!r} with "
                              f"{dict(scene.params)}")
        now = scene.hash()
        if meta.get("scene_hash", now) != now:
            raise ConfigError(f"--resume {out}: the checkpoint is of another definition of "
                              f"scene {scene.name!r} (hash {meta['scene_hash']}, now {now}): "
                              "its code changed since; start the run afresh")
        for a in self.analyses:  # analyses that keep a reference to t = 0 take it first
            a.record(self.solver)
        checkpoint.restore(self.solver, arrays)
        st.series = {k: list(v) for k, v in meta["series"].items()}
        st.field_index, st.next_out, st.next_ser = (meta["field_index"], meta["next_out"],
                                                    meta["next_ser"])
        st.mass0, st.dt_min, st.dt_max = meta["mass0"], meta["dt_min"], meta["dt_max"]
        st.wall_before = meta["wall_s"]
        st.checkpoint_every = (meta.get("checkpoint_every") if checkpoint_every is None
                               else checkpoint_every)

    def loop(self, quiet: bool, max_steps: int | None) -> str | None:
        """Advance to ``t_end`` (or ``max_steps``): step size, advance, series and
        fields at their times, checkpoints on schedule. On a :class:`SolverFailure`
        the last good state is restored and written; returns the failure's message
        (naming the last checkpoint), or None."""
        from hybrid.io.progress import Progress

        scene, solver, st = self.scene, self.solver, self.state
        t_end = scene.time.t_end
        every, ser_every = scene.output.every, scene.output.series_every
        failure: str | None = None
        progress = Progress(t_end, f"{scene.name} [{scene.mode}]",
                            enabled=not quiet and self.rank == 0)
        progress.update(solver.t)
        eps = 1e-12 * t_end
        try:
            while solver.t < t_end - eps:
                if max_steps is not None and solver.step_index >= max_steps:
                    break
                dt = scene.time.dt if scene.time.dt is not None else solver.stable_dt()
                dt = step_size(solver.t, dt, min(t_end, st.next_out, st.next_ser), eps)
                t_before = solver.t
                solver.advance(dt)
                dt = solver.t - t_before  # a planned step may end early
                st.dt_min, st.dt_max = min(st.dt_min, dt), max(st.dt_max, dt)
                progress.update(solver.t, dt=dt, step=solver.step_index)
                if solver.t >= st.next_ser - eps:
                    self.record()
                    st.next_ser += ser_every
                if solver.t >= st.next_out - eps:
                    if self.fields_on:
                        self.write_fields()
                    st.next_out += every
                if st.checkpoint_every and solver.step_index % st.checkpoint_every == 0:
                    self.save_checkpoint()
        except SolverFailure as exc:
            failure = str(exc)
            if st.last_checkpoint is not None:
                failure += f"; last good checkpoint: {st.last_checkpoint}"
            solver.restore_last_good()
            if self.out is not None:
                self.write_fields("last_good")
        finally:
            progress.close()
        if failure is None:  # the final state in the series and, once, in the fields
            series = st.series
            if not series["t"] or series["t"][-1] < solver.t - eps:
                self.record()
            if self.fields_on and every <= 0:
                self.write_fields()
        return failure

    def summary(self, failure: str | None) -> dict[str, Any]:
        """``summary.json``: the scene, the counts, steps, mass, health, the analyses."""
        from hybrid.diagnostics.mass import mass_report

        scene, solver, comm, st = self.scene, self.solver, self.comm, self.state
        series = st.series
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
            "dt_min": st.dt_min if st.dt_min < math.inf else None,
            "dt_max": st.dt_max if st.dt_max > 0 else None,
            "wall_s": None,
            "mass": mass_report(st.mass0, solver.mass(),
                                solver.net_inflow()),
            "stable": failure is None,
            "failure": failure,
        }
        summary["mass_drift"] = summary["mass"]["drift"]
        summary["rho_dev_max"] = max(series["rho_dev"]) if series["rho_dev"] else None
        summary["alpha_bounds"] = [min(series["alpha_lo"]), max(series["alpha_hi"])]
        for a in self.analyses:
            summary.update(a.finish(solver, series))
        summary["wall_s"] = st.wall_before + _time.perf_counter() - self.wall0
        return summary

    def write_results(self, summary: dict[str, Any]) -> None:
        """``summary.json``, ``series.csv`` and the figures (rank 0)."""
        from hybrid.io.figures import plot_series
        from hybrid.io.series import write_series
        from hybrid.io.summary import write_summary

        out, scene = self.out, self.scene
        write_summary(out, summary)
        write_series(out / "series.csv", self.state.series)
        if scene.output.figures:
            plot_series(out / "figures", self.state.series, f"{scene.name} [{scene.mode}]")


def run(scene: Scene, out: Path | str | None = None, comm: Any = None,
        quiet: bool = False, max_steps: int | None = None,
        checkpoint_every: int | None = None, resume: bool = False) -> Result:
    """Validate ``scene``, run it to ``t_end`` and write the results to ``out``.

    The process-wide settings of :func:`hybrid.runtime.configure` are made first. Then,
    in order: the solver and the scene's analyses are built; a fresh run records and
    writes its initial state (:meth:`_Driver.start`), a resumed one takes its state from
    the checkpoint (:meth:`_Driver.resume`); the time loop runs (:meth:`_Driver.loop`);
    the summary is made and written with the series (:meth:`_Driver.summary`).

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
    scene.validate()
    comm = _default_comm(comm)
    out = Path(out) if out is not None else None
    wall0 = _time.perf_counter()

    solver = build_solver(scene, comm)
    driver = _Driver(scene, solver, comm, out, wall0)
    if checkpoint_every is not None and (out is None or checkpoint_every < 1):
        raise ConfigError(f"--checkpoint-every {checkpoint_every!r}: needs a results folder "
                          "and a positive number of steps")
    if resume:
        driver.resume(checkpoint_every)
    else:
        driver.start(checkpoint_every)
    failure = driver.loop(quiet, max_steps)
    summary = driver.summary(failure)
    if out is not None and driver.rank == 0:
        driver.write_results(summary)
    return Result(summary=summary, series=driver.state.series, out=out, solver=solver)

"""``docs/benchmarks.md``: one current table per solver, written by ``make bench``.

``python -m hybrid.io.bench_page`` runs the benchmarks of :mod:`hybrid.bench` in fresh
processes (``hybrid bench sph|vof|coupled --json``; the VoF's advection-only case through
``python -m hybrid.vof_fem.bench``) and whole validation runs (``hybrid run``), each
with the same thread settings, and writes the
page: per solver the command, the machine (CPU model, cores), the thread count and the
load before each run, and one table. Timings on a machine shared with other jobs are
lower bounds; the page records the load so a reader can tell. ``--pending`` writes the
page without running anything (commands, no numbers).

Options: ``--threads N`` (``NUMBA_NUM_THREADS`` and ``OMP_NUM_THREADS`` of every run;
default all cores), ``--out PATH``, ``--solvers sph vof coupled runs``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from hybrid.coupling.bench import ROUNDS
from hybrid.io.provenance import ROOT, code_version, cpu_model

DEFAULT_PATH = ROOT / "docs" / "benchmarks.md"
HYBRID = [sys.executable, "-m", "hybrid.cli"]

#: per solver: (row label, command line after ``hybrid`` or a module run)
RUNS: dict[str, list[tuple[str, list[str]]]] = {
    "sph": [("Taylor–Green box, one fluid, inviscid", ["bench", "sph", "--json"]),
            ("Kelvin–Helmholtz box, two fluids, viscous",
             ["bench", "sph", "--case", "kh", "--json"])],
    "vof": [("Kelvin–Helmholtz box, pressure-coupled, density ratio 2",
             ["bench", "vof", "--json"]),
            ("single vortex, prescribed velocity (advection only)",
             ["-m", "hybrid.vof_fem.bench", "--case", "vortex"])],
    "coupled": [("Kelvin–Helmholtz, coupled against SPH-only, L/dx = 120",
                 ["bench", "coupled", "-n", "120", "--steps", "400", "--json"]),
                ("Kelvin–Helmholtz, coupled against SPH-only, L/dx = 240",
                 ["bench", "coupled", "-n", "240", "--steps", "200", "--json"]),
                ("Kelvin–Helmholtz, coupled against SPH-only, L/dx = 600 (the seed's)",
                 ["bench", "coupled", "-n", "600", "--steps", "60", "--json"])],
}
#: whole runs of validation cases, as a user starts them (``hybrid run``, default output)
RUN_CASES = [(f"rising bubble, case {c}, VoF, h = 1/{n}",
              ["run", "rising_bubble", "--set", f"case={c}", "--set", f"resolution={n}",
               "--quiet"]) for c in (1, 2) for n in (40, 80)] + [
    ("rising bubble, case 1, SPH, dx = 1/40",
     ["run", "rising_bubble", "--set", "mode=sph", "--set", "case=1", "--set", "resolution=40",
      "--quiet"])]
RUNS["runs"] = RUN_CASES
TITLES = {"sph": "SPH", "vof": "VoF", "coupled": "Coupled", "runs": "Whole runs"}


def _argv(cmd: list[str]) -> list[str]:
    return [sys.executable, *cmd] if cmd[0] == "-m" else [*HYBRID, *cmd]


def _shown(cmd: list[str]) -> str:
    return "python " + " ".join(cmd) if cmd[0] == "-m" else "hybrid " + " ".join(cmd)


def run_one(cmd: list[str], threads: int) -> tuple[dict[str, Any], float]:
    """Run one benchmark in a fresh process; its JSON result and the load before it. A
    whole run (``hybrid run ...``) writes into a temporary folder; its result is the
    run's ``summary.json``."""
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads), OMP_NUM_THREADS=str(threads))
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        argv = _argv(cmd) + (["--out", tmp] if cmd[0] == "run" else [])
        out = subprocess.run(argv, capture_output=True, text=True, env=env, cwd=ROOT)
        if out.returncode != 0:
            raise RuntimeError(f"{_shown(cmd)} failed:\n{out.stderr}")
        if cmd[0] == "run":
            return json.loads((Path(tmp) / "summary.json").read_text()), load
    text = out.stdout.strip()
    return json.loads(text[text.index("{"):]), load


def _f(v: Any, spec: str) -> str:
    return format(v, spec) if isinstance(v, (int, float)) else str(v)


def sph_row(label: str, r: dict[str, Any]) -> dict[str, str]:
    split = r.get("time_split_s", {})
    total = sum(split.values()) or 1.0
    parts = ", ".join(f"{k} {v / total:.0%}" for k, v in split.items() if v > 0)
    return {"case": label, "particles": _f(r["n_particles"], ",d"),
            "steps": str(r["steps"]), "wall s": _f(r["wall_s"], ".3f"),
            "particle-steps/s": _f(r["particle_steps_per_s"] / 1e6, ".2f") + " M",
            "per CPU-s": _f(r["particle_steps_per_cpu_s"] / 1e6, ".2f") + " M",
            "threads": str(r.get("threads")), "split of a step": parts}


def vof_row(label: str, r: dict[str, Any]) -> dict[str, str]:
    keys = ("reconstruction", "advection", "momentum", "assembly", "solve", "other")
    wall = r["wall_s"] or 1.0
    parts = ", ".join(f"{k} {r[k + '_s'] / wall:.0%}" for k in keys
                      if r.get(k + "_s", 0) > 0)
    return {"case": label, "cells": _f(r["n_cells"], ",d"), "ranks": str(r["ranks"]),
            "steps": str(r["steps"]), "ms/step": _f(1e3 * r["s_per_step"], ".2f"),
            "cell-steps/s": _f(r["cell_steps_per_s"], ".3g"),
            "KSP its/step": _f(r["ksp_iterations_per_step"], ".2f"),
            "mixed cells": _f(r["mixed_cells_per_step"], ".0f"), "split of a step": parts}


def coupled_row(label: str, r: dict[str, Any]) -> dict[str, str]:
    """Multi-rate (the first scheme) and single-rate side by side, per SPH step."""
    keys = ["coupled"] + [f"coupled_{s}" for s in r["schemes"][1:]]
    names = " / ".join(r["schemes"])
    first = keys[0]
    sp = r[f"{first}_split_s"]
    n = r[f"{first}_sph_steps"]
    split = " / ".join(_f(1e3 * v / n, ".2f") for v in sp.values())
    return {"case": label, "SPH rows (coupled / SPH-only)":
            f"{r['coupled_n_sph_rows']:,} / {r['sph_n_sph_rows']:,}",
            "VoF cells": _f(r["n_cells"], ",d"),
            "SPH steps per VoF step": _f(n / max(r[f"{first}_vof_steps"], 1), ".1f"),
            f"coupled ms per SPH step ({names})":
                " / ".join(_f(1e3 * r[f"{k}_s_per_sph_step"], ".2f") for k in keys),
            "SPH-only ms/step": _f(1e3 * r["sph_s_per_sph_step"], ".2f"),
            f"split {' / '.join(sp)} per SPH step, {r['schemes'][0]} (ms)": split,
            f"coupling + VoF share ({names})":
                " / ".join(_f(r[f"{k}_coupling_and_vof_share"], ".1%") for k in keys),
            f"speed-up per simulated time ({names})":
                " / ".join(_f(r[f"speedup_{k}_over_sph"], ".2f") + "x" for k in keys),
            "threads": str(r.get("threads"))}


def run_row(label: str, r: dict[str, Any]) -> dict[str, str]:
    """A whole run: its steps and wall time, and the largest error of its summary against
    the scene's reference values (the rising bubble's TP2D), if it has them."""
    from hybrid.scenes.rising_bubble import REFERENCE

    ref = REFERENCE.get(r.get("params", {}).get("case")) if r.get("scene") == "rising_bubble" \
        else None
    errs = {k: (r[k] - v) / v for k, v in (ref or {}).items()
            if not k.startswith("t_") and isinstance(r.get(k), (int, float))}
    worst = max(errs, key=lambda k: abs(errs[k])) if errs else None
    return {"case": label, "steps": f"{r['steps']:,}", "wall s": _f(r["wall_s"], ".0f"),
            "ms/step": _f(1e3 * r["wall_s"] / max(r["steps"], 1), ".1f"),
            "stable": str(r.get("stable")),
            "largest error against the reference": (f"{errs[worst]:+.2%} ({worst})"
                                                    if worst else "")}


ROWS = {"sph": sph_row, "vof": vof_row, "coupled": coupled_row, "runs": run_row}

WHAT = {
    "sph": ("Particle-steps per second of the fused SPH step, 50 timed steps after two "
            "warm-up steps (`hybrid.sph.bench.bench`); per CPU-s: process CPU time of all "
            "threads. The split is the share of the step's timers (rate loop, neighbour "
            "search, updates, walls)."),
    "vof": ("20 timed steps after two warm-up steps (`hybrid.vof_fem.bench.bench`), one "
            "rank; the split is the share of the wall time per part."),
    "coupled": ("SPH-only, the multi-rate coupled run (`substeps=auto`) and the single-rate "
                "one (`substeps=1`) of the same case at the same `dx`, in one process, each "
                "for at least the given number of SPH steps after a warm-up step, in "
                f"{ROUNDS} interleaved rounds so that a change of the machine's speed "
                "slows each run alike (`hybrid.coupling.bench.bench`): the split of the "
                "wall time per SPH step, "
                "the share of the coupling and the VoF in it, and the speed-up in wall time "
                "per unit simulated time of each coupled run over the SPH-only one."),
    "runs": ("Validation cases run to their end as a user runs them, one after the other "
             "(`hybrid run`, the scene's default output, in a temporary folder): the steps, "
             "the wall time from the run's summary, and the largest relative error of the "
             "summary's values against the case's reference (time keys aside; "
             "[the validation pages](validation/README.md) have them all)."),
}


def _table(rows: list[dict[str, str]]) -> list[str]:
    keys = list(rows[0])
    return ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys),
            *("| " + " | ".join(r[k] for k in keys) + " |" for r in rows), ""]


def write(results: dict[str, list[tuple[str, list[str], dict | None, float | None]]],
          threads: int | None, path: Path = DEFAULT_PATH) -> Path:
    """Write the page from ``results[solver] = [(label, cmd, result, load), ...]``
    (``result`` None: not run, the command only)."""
    ran = any(res is not None for rows in results.values() for _, _, res, _ in rows)
    lines = ["# Benchmarks", "",
             "*Generated by `make bench` (`python -m hybrid.io.bench_page`); do not edit.*", "",
             f"Machine: {cpu_model()}, {os.cpu_count()} logical cores. "
             + (f"Threads: `NUMBA_NUM_THREADS={threads}`, `OMP_NUM_THREADS={threads}` for "
                f"every run. Code `{code_version()}`." if ran else
                "Not run yet: `make bench` runs the commands below and writes the tables."),
             "",
             "A timing is only as good as the machine was quiet: the 1-minute load before "
             "each run is given with it; with other jobs on the cores the figures are lower "
             "bounds.", ""]
    for solver, rows in results.items():
        lines += [f"## {TITLES[solver]}", "", WHAT[solver], "", "```sh",
                  *(_shown(cmd) for _, cmd, _, _ in rows), "```", ""]
        done = [(label, res, load) for label, _, res, load in rows if res is not None]
        if done:
            lines += _table([{**ROWS[solver](label, res), "load before": f"{load:.2f}"}
                             for label, res, load in done])
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines))
    return path


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--threads", type=int, default=os.cpu_count())
    p.add_argument("--solvers", nargs="+", choices=list(RUNS), default=list(RUNS))
    p.add_argument("--out", type=Path, default=DEFAULT_PATH)
    p.add_argument("--pending", action="store_true", help="write the commands, run nothing")
    args = p.parse_args(argv)
    results = {}
    for solver in args.solvers:
        results[solver] = []
        for label, cmd in RUNS[solver]:
            if args.pending:
                results[solver].append((label, cmd, None, None))
                continue
            print(f"[bench] {_shown(cmd)}", flush=True)
            res, load = run_one(cmd, args.threads)
            results[solver].append((label, cmd, res, load))
    path = write(results, None if args.pending else args.threads, args.out)
    print(f"[bench] wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

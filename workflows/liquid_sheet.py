"""A planar liquid sheet atomizing in a gas co-flow: coupled, VoF-only and SPH-only.

The scene ``liquid_sheet`` (:mod:`hybrid.scenes.liquid_sheet`): a sheet at density
ratio 100 with surface tension enters through a VoF inlet, breaks up in the SPH band
of the coupled run and leaves through a VoF outlet. The same case runs VoF-only at the
same cells and SPH-only on the whole channel. Each run is a ``hybrid run`` in its own
process (under ``mpirun -n RANKS`` with ``--ranks``), with a progress bar on a terminal,
a checkpoint every ``--checkpoint-every`` steps (a rerun resumes an unfinished run and
reuses a finished one) and its fields for ParaView in ``OUT/MODE/fields``.

Writes to ``OUT``:

* ``sheet_snapshots.png``: the liquid at four times, one row per run (both domains of
  the coupled run in one picture, the band's edges dashed);
* ``breakup_length.png``: the intact length and the fragment count against time;
* ``fragments.png``: the fragments' equivalent diameters over the second half of each
  run (every written output there);
* ``liquid_sheet.md``: the table of cost, breakup, fragments and mass balance per run.

Usage::

    python workflows/liquid_sheet.py --out results/liquid_sheet
    python workflows/liquid_sheet.py --resolution 48 --t-end 0.3 --modes coupled --ranks 2
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

MODES = ("coupled", "vof", "sph")
LABEL = {"coupled": "coupled (SPH band, VoF up- and downstream)",
         "vof": "VoF only", "sph": "SPH only"}
COLOUR = {"coupled": "#1f77b4", "vof": "#2ca02c", "sph": "#d62728"}


def parse(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="results/liquid_sheet")
    p.add_argument("--resolution", type=int, default=48,
                   help="particles per unit length (a multiple of 12; VoF cells 3 dx)")
    p.add_argument("--t-end", type=float, default=0.8)
    p.add_argument("--modes", nargs="+", default=list(MODES), choices=MODES)
    p.add_argument("--ranks", type=int, default=1, help="MPI ranks per run (mpirun -n)")
    p.add_argument("--checkpoint-every", type=int, default=1000,
                   help="steps between checkpoints (VoF steps in a coupled run)")
    p.add_argument("--output-dt", type=float, default=0.05, help="fields written every")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument("--force", action="store_true", help="rerun finished runs")
    p.add_argument("--page", action="store_true",
                   help="write docs/showcase/liquid_sheet.md and its figures from the runs")
    return p.parse_args(argv)


# ---------------------------------------------------------------- the runs
def command(args: argparse.Namespace, mode: str, folder: Path) -> list[str]:
    """The ``hybrid run`` of one mode (a resume when ``folder`` holds a checkpoint of
    this very scene; a fresh run otherwise, which clears an older checkpoint)."""
    cmd = [sys.executable, "-m", "hybrid.cli", "run", "--checkpoint-every",
           str(args.checkpoint_every)]
    if resumable(folder, args, mode):  # the scene and its parameters are the checkpoint's
        cmd += ["--resume", str(folder)]
    else:
        cmd += ["liquid_sheet"]
        for k, v in scene_params(args, mode).items():
            cmd += ["--set", f"{k}={v}"]
        cmd += ["--out", str(folder)]
    if args.quiet:
        cmd.append("--quiet")
    if args.ranks > 1:
        cmd = [shutil.which("mpirun") or "mpirun", "--oversubscribe", "-n", str(args.ranks),
               "-x", "NUMBA_NUM_THREADS=1", "-x", "OMP_NUM_THREADS=1"] + cmd
    return cmd


def scene_params(args: argparse.Namespace, mode: str) -> dict:
    """The ``--set`` parameters of one mode's run."""
    return {"mode": mode, "resolution": args.resolution, "t_end": args.t_end,
            "output_dt": args.output_dt}


def resumable(folder: Path, args: argparse.Namespace, mode: str) -> bool:
    """``folder`` holds a checkpoint of the scene these parameters make (its scene hash:
    parameters and callables' code, so a checkpoint of older code starts afresh)."""
    from hybrid.scenes import make

    f = folder / "checkpoint" / "meta.json"
    if not f.exists():
        return False
    return json.loads(f.read_text()).get("scene_hash") == make(
        "liquid_sheet", scene_params(args, mode)).hash()


def finished(folder: Path, args: argparse.Namespace, mode: str) -> bool:
    """``folder`` holds a finished run of this very scene: its summary's scene hash is
    that of the scene these parameters make (parameters and callables' code)."""
    from hybrid.scenes import make

    f = folder / "summary.json"
    if not f.exists():
        return False
    return json.loads(f.read_text()).get("scene_hash") == make(
        "liquid_sheet", scene_params(args, mode)).hash()


def run_mode(args: argparse.Namespace, mode: str) -> Path:
    folder = Path(args.out) / mode
    if finished(folder, args, mode) and not args.force:
        print(f"[sheet] {mode}: finished run in {folder}, reused", flush=True)
        return folder
    if args.force and folder.exists():
        shutil.rmtree(folder)
    cmd = command(args, mode, folder)
    print(f"[sheet] {mode}: {' '.join(cmd)}", flush=True)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    done = subprocess.run(cmd, env=env)
    # 1: the run stopped unstable, its results stand; anything else, or no summary, fails
    if done.returncode not in (0, 1) or not (folder / "summary.json").exists():
        raise SystemExit(f"[sheet] {mode}: hybrid run failed (exit code {done.returncode}, "
                         f"{'a' if (folder / 'summary.json').exists() else 'no'} summary in "
                         f"{folder})")
    return folder


# ---------------------------------------------------------------- reading back
def rasters(folder: Path, dx: float, output_dt: float) -> list[tuple[float, object]]:
    """``(t, Raster)`` of every written output of a run (output ``k`` at ``k output_dt``:
    the run steps onto its output times)."""
    from hybrid.diagnostics.sheet import liquid_raster
    from hybrid.io.fields import output_indices, read_sample
    from hybrid.scenes.liquid_sheet import LENGTH, WIDTH

    out = []
    for k in output_indices(folder / "fields"):
        s = read_sample(folder / "fields", k)
        out.append((k * output_dt, liquid_raster(s.x, s.alpha[:, 0], s.volume, dx,
                                                 (0.0, 0.0), (LENGTH, WIDTH))))
    return out


# ---------------------------------------------------------------- figures and table
def pyplot():
    """matplotlib's pyplot on the file-only backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def snapshots(runs: dict, path: Path, t_end: float) -> None:
    plt = pyplot()

    from hybrid.scenes.liquid_sheet import BAND, LENGTH, WIDTH

    want = np.linspace(0.25, 1.0, 4) * t_end
    fig, axes = plt.subplots(len(runs), 4, figsize=(16, 2.3 * len(runs) + 0.6),
                             squeeze=False)
    for row, (mode, r) in enumerate(runs.items()):
        times = np.array([t for t, _ in r["rasters"]])
        for col, tw in enumerate(want):
            ax = axes[row, col]
            t, ras = r["rasters"][int(np.nanargmin(np.abs(times - tw)))]
            ax.imshow(ras.chi, origin="lower", extent=(0, LENGTH, 0, WIDTH), cmap="Blues",
                      vmin=0, vmax=1, interpolation="nearest")
            if mode == "coupled":
                for xb in BAND:
                    ax.axvline(xb, color="k", ls="--", lw=0.8)
            ax.set_title(f"{mode}, t = {t:.2f}", fontsize=10)
            ax.set_xticks([0, 0.5, 1, 1.5, 2])
            ax.set_yticks([0, 0.5, 1])
    fig.suptitle("liquid fraction (dark: liquid); coupled: SPH between the dashed lines")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def breakup_figure(runs: dict, path: Path) -> None:
    plt = pyplot()

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 3.8))
    for mode, r in runs.items():
        s = r["series"]
        a.plot(s["t"], s["breakup_length"], color=COLOUR[mode], label=LABEL[mode])
        b.plot(s["t"], s["fragments"], color=COLOUR[mode], label=LABEL[mode])
    a.set_xlabel("t")
    a.set_ylabel("breakup length (intact sheet from the inlet)")
    b.set_xlabel("t")
    b.set_ylabel("fragments")
    a.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def late_diameters(r: dict, t_end: float) -> np.ndarray:
    """The fragments' diameters in every output of the second half of the run."""
    from hybrid.diagnostics.sheet import breakup

    d = [breakup(ras).diameters for t, ras in r["rasters"] if t >= 0.5 * t_end]
    return np.concatenate(d) if d else np.zeros(0)


def fragments_figure(runs: dict, path: Path, t_end: float, dx: float) -> None:
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(6.5, 4))
    top = max([float(r["late"].max(initial=0.0)) for r in runs.values()] + [dx])
    bins = np.linspace(0.0, 1.05 * top, 25)
    for mode, r in runs.items():
        d = r["late"]
        ax.hist(d, bins=bins, histtype="step", lw=1.6, color=COLOUR[mode],
                label=f"{LABEL[mode]} ({len(d)})")
    ax.axvline(3 * dx, color="grey", ls=":", lw=1)
    ax.text(3 * dx, ax.get_ylim()[1] * 0.95, " VoF cell", color="grey", fontsize=8, va="top")
    ax.set_xlabel("fragment diameter 2 sqrt(A / pi)")
    ax.set_ylabel(f"count over the outputs at t >= {0.5 * t_end:g}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def table(runs: dict, args: argparse.Namespace) -> str:
    lines = [f"Liquid sheet, dx = 1/{args.resolution} (VoF cells 3 dx), t_end = {args.t_end}, "
             f"{args.ranks} rank(s) per run.", "",
             "| run | reached t | particles / cells | steps (SPH) | wall s | breakup length, "
             "mean over t >= t_end/2 | fragments at the end | fragments, median d | mass "
             "balance liquid / gas | net inflow liquid / gas |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for mode, r in runs.items():
        s = r["summary"]
        d = r["late"]
        rel = s["mass"]["relative_error"]
        inflow = s["mass"].get("inflow", {})
        steps = f"{s['steps']}" + (f" ({s['sph_steps']})" if "sph_steps" in s else "")
        lines.append(
            f"| {mode} | {s['t_end']:.3g}{'' if s['stable'] else ' (failed)'} | "
            f"{s.get('n_particles', 0):,} / {s.get('n_cells', 0):,} | {steps} | "
            f"{s['wall_s']:.0f} | {s.get('breakup_length_mean', float('nan')):.3f} | "
            f"{s.get('fragments_final', 0)} | "
            f"{(np.median(d) if d.size else float('nan')):.4f} | "
            f"{rel['liquid']:.1e} / {rel['gas']:.1e} | "
            f"{inflow.get('liquid', float('nan')):.4f} / {inflow.get('gas', float('nan')):.4f} |")
    return "\n".join(lines) + "\n"


PAGE = Path(__file__).resolve().parents[1] / "docs" / "showcase"
FIGURES = ("sheet_snapshots.png", "breakup_length.png", "fragments.png")


def setup_text(args: argparse.Namespace) -> str:
    """The case in words, its numbers taken from the scene."""
    from hybrid.scenes import make
    from hybrid.scenes.liquid_sheet import (BAND, FLAP, FREQUENCY, HALF, PULSE, U_GAS,
                                            U_LIQUID)

    sc = make("liquid_sheet", {"resolution": args.resolution})
    liq, gas = sc.fluids
    sigma, du = sc.physics.surface_tension, U_GAS - U_LIQUID
    we = gas.rho0 * du**2 * 2 * HALF / sigma
    re_l = liq.rho0 * U_LIQUID * 2 * HALF / liq.mu
    re_g = gas.rho0 * du * 2 * HALF / gas.mu
    return (
        f"A liquid sheet of thickness `2h = {2 * HALF:g}` enters a channel `[0, 2] x [0, 1]` "
        f"(periodic in `y`) through a VoF inlet at `U_l = {U_LIQUID:g}` between gas streams "
        f"of `U_g = {U_GAS:g}`; its centre line is a wave of amplitude `{FLAP:g} h` and "
        f"frequency `f = {FREQUENCY:g}` carried by the liquid, whose speed pulses by "
        f"`{PULSE:g} U_l` in the same phase (`hybrid/scenes/liquid_sheet.py`); an outlet "
        f"at `x = 2` holds the pressure. Density ratio `{liq.rho0 / gas.rho0:g}`, surface "
        f"tension `{sigma:g}`; gas Weber number `rho_g (U_g - U_l)^2 2h / sigma = {we:.3g}`, "
        f"Reynolds numbers `{re_l:.0f}` (liquid, `U_l 2h`) and `{re_g:.0f}` (gas, "
        f"`U_g - U_l`). Speeds of sound {liq.c:.3g} and {gas.c:.3g} "
        f"(`hybrid.eos.sound_speeds`). The coupled run puts SPH in `x in [{BAND[0]:g}, "
        f"{BAND[1]:g}]` and VoF cells of `3 dx` up- and downstream; the VoF-only run covers "
        f"the channel with the same cells; the SPH-only run fills it with particles, its "
        f"inlet and outlet the permeable boundaries of the coupling against the "
        f"prescribed states.")


def write_page(args: argparse.Namespace, text: str) -> Path:
    """``docs/showcase/liquid_sheet.md`` with the figures of ``args.out``."""
    PAGE.mkdir(parents=True, exist_ok=True)
    out = Path(args.out)
    for f in FIGURES:
        shutil.copy(out / f, PAGE / f"liquid_sheet_{f}")
    cmd = (f"python workflows/liquid_sheet.py --out {args.out} --resolution "
           f"{args.resolution} --t-end {args.t_end:g} --ranks {args.ranks} --page")
    page = "\n".join([
        "# A liquid sheet atomizing in a gas co-flow (coupled, VoF-only, SPH-only)", "",
        f"*Written by `{cmd}`; do not edit.*", "",
        setup_text(args), "",
        "The liquid of both methods is put on one grid of spacing `dx` "
        "(`hybrid.diagnostics.sheet`): a VoF cell's fraction, or the Shepard average "
        "of the particles' colour. Its connected regions (scipy) are the intact sheet "
        "(the region touching the inlet; the breakup length is how far it reaches) and "
        "the fragments (equivalent diameter `2 sqrt(A / pi)` of the area inside the "
        "level 1/2). The mass balance is each fluid's storage minus its net inflow "
        "through the inlet and the outlet, over its initial mass.", "",
        text, "",
        "Reading the figures: the VoF's cells of `3 dx` hold the sheet in about one and a "
        "half cells, so where the sheet is stretched thin the VoF's fraction drops below "
        "1/2 and the sheet looks cut: in the VoF-only run near the inlet, in the coupled "
        "run right after the band, where the intact length then stays at the band's end. "
        "Inside the band the coupled run's sheet gathers into bulges and thins between "
        "them as the SPH-only run's does, and single drops break off the bulges in both; "
        "the SPH-only sheet tears through near the end of the run. Each "
        "run's wall time is on the 2 cores with the default threads, one run after the "
        "other. The viscosity is what lets the SPH-based runs go this far: at a tenth of it "
        "(liquid Reynolds number 1000) their velocities at the torn sheet grow to ten "
        "times the gas's and they stop between `t = 0.45` and `0.7` ([the coupling's "
        "method page](../method/coupling.md#the-pressure-term-of-a-coupled-liquidgas-flow)).",
        "",
        "![The liquid at four times](liquid_sheet_sheet_snapshots.png)", "",
        "![Breakup length and fragment count](liquid_sheet_breakup_length.png)", "",
        "![Fragment diameters](liquid_sheet_fragments.png)", ""])
    (PAGE / "liquid_sheet.md").write_text(page)
    return PAGE / "liquid_sheet.md"


def main(argv: list[str] | None = None) -> int:
    from hybrid.io.series import read_series

    args = parse(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    runs = {}
    dx = 1.0 / args.resolution
    for mode in args.modes:
        folder = run_mode(args, mode)
        summary = json.loads((folder / "summary.json").read_text())
        runs[mode] = {"summary": summary, "series": read_series(folder / "series.csv"),
                      "rasters": rasters(folder, dx, args.output_dt)}
        runs[mode]["late"] = late_diameters(runs[mode], args.t_end)
        print(f"[sheet] {mode}: stable={summary['stable']}, {summary['wall_s']:.0f} s", flush=True)
    snapshots(runs, out / "sheet_snapshots.png", args.t_end)
    breakup_figure(runs, out / "breakup_length.png")
    fragments_figure(runs, out / "fragments.png", args.t_end, dx)
    text = table(runs, args)
    (out / "liquid_sheet.md").write_text(text)
    print(text)
    print(f"wrote {out}/sheet_snapshots.png, breakup_length.png, fragments.png, liquid_sheet.md")
    if args.page:
        print(f"wrote {write_page(args, text)}")
    return 0 if all(r["summary"]["stable"] for r in runs.values()) else 1


if __name__ == "__main__":
    sys.exit(main())

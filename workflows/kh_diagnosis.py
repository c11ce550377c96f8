"""Why the SPH converges (or not) on the seed's Kelvin–Helmholtz case: one change at a time.

Each variant is the SPH-only KH run at one resolution with one ingredient changed
against the default scene, measured against the converged incompressible reference
(:mod:`hybrid.diagnostics.kh_reference`): the initial field (the seed's, with its
irrotational part, or its divergence-free projection), the Mach number, the shifting
strength, density diffusion, tensile-instability control, the time step and the kernel.

Writes ``kh_diagnosis.md`` (error of each interface, growth rate, M at t = 1 and 1.5
against the reference, wall time), ``kh_diagnosis.csv`` and ``kh_diagnosis.png``
(``M(t)`` of every variant over the reference, and the error bars). Runs are cached.

Usage::

    python workflows/kh_diagnosis.py --out results/kh_diagnosis --resolution 60
"""

from __future__ import annotations

# ---------------------------------------------------------------- parameters
import argparse
import csv
import dataclasses
import sys
from pathlib import Path

import numpy as np

from hybrid.diagnostics import kh_reference
from hybrid.io.cache import run_cached
from hybrid.scenes import make

#: name -> (scene keys, physics changes)
VARIANTS: dict[str, tuple[dict, dict]] = {
    "default": ({}, {}),
    "seed initial field": ({"initial": "seed"}, {}),
    "solenoidal initial field": ({"initial": "solenoidal"}, {}),
    "shifting step adaptive (the seed's literal dt)": ({}, {"shifting_step": "adaptive"}),
    "shifting step adaptive, epsilon 0.1": ({}, {"shifting_step": "adaptive",
                                                 "epsilon": 0.1}),
    "epsilon 0.05 (a flow-speed shift at Ma 0.1)": ({}, {"epsilon": 0.05}),
    "Ma = 0.05": ({"ma": 0.05}, {}),
    "shifting off": ({}, {"shifting": False}),
    "density diffusion off": ({}, {"density_diffusion": False}),
    "TIC off": ({}, {"tic": False}),
    "half time step": ({"cfl": 0.125}, {}),
    "Wendland C2 kernel": ({"kernel": "wendland_c2"}, {}),
}


def parse(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="results/kh_diagnosis")
    p.add_argument("--resolution", type=int, default=60)
    p.add_argument("--t-end", type=float, default=4.0)
    p.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    p.add_argument("--force", action="store_true")
    return p.parse_args(argv)


# ---------------------------------------------------------------- runs
def scene_of(name: str, args: argparse.Namespace):
    keys, physics = VARIANTS[name]
    sc = make("kelvin_helmholtz", {"mode": "sph", "resolution": args.resolution,
                                   "t_end": args.t_end, "output_dt": 0.0, **keys})
    if physics:
        sc = sc.replace(physics=dataclasses.replace(sc.physics, **physics))
    return sc


def runs(args: argparse.Namespace) -> list[dict]:
    out = []
    for name in args.variants:
        s, series, _ = run_cached(scene_of(name, args), Path(args.out) / "runs", args.force)
        out.append({"variant": name, "summary": s, "series": series})
    return out


# ---------------------------------------------------------------- report
def write_outputs(args: argparse.Namespace, rows: list[dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ref = kh_reference.load()
    out = Path(args.out)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.6), dpi=130,
                                 gridspec_kw={"width_ratios": [3, 2]})
    ax.semilogy(ref.t, ref.M_upper, "k-", lw=3, alpha=0.35, label="reference")
    table = ["| variant | error upper | error lower | growth | M(1)/M_ref | M(1.5)/M_ref | "
             "stable | wall s |", "|---|---|---|---|---|---|---|---|"]
    csv_rows = [["variant", "error_upper", "error_lower", "growth_rate", "M1_ratio",
                 "M15_ratio", "stable", "wall_s"]]
    names, errs = [], []
    for r in rows:
        s, se = r["summary"], r["series"]
        t, M = np.asarray(se["t"]), np.asarray(se["M_upper"])
        ax.semilogy(t, M, lw=1.3, label=r["variant"])
        ratios = [float(np.interp(tt, t, M) / np.interp(tt, ref.t, ref.M_upper))
                  if t[-1] >= tt - 1e-9 else float("nan") for tt in (1.0, 1.5)]
        eu, el = s.get("M_error_upper", np.nan), s.get("M_error_lower", np.nan)
        table.append(f"| {r['variant']} | {100 * eu:.2f} % | {100 * el:.2f} % | "
                     f"{s['growth_rate']:.3f} | {ratios[0]:.3f} | {ratios[1]:.3f} | "
                     f"{s['stable']} | {s['wall_s']:.0f} |")
        csv_rows.append([r["variant"], eu, el, s["growth_rate"], ratios[0], ratios[1],
                         s["stable"], s["wall_s"]])
        names.append(r["variant"])
        errs.append(100 * np.nanmax([eu, el]))
    ax.set_xlabel("t")
    ax.set_ylabel("M, upper interface")
    ax.set_title(f"SPH, dx = L/{args.resolution}: one change at a time")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    bx.barh(names[::-1], errs[::-1], color="tab:blue")
    bx.set_xlabel("error against the reference [%] (larger interface)")
    bx.grid(alpha=0.3, axis="x")
    fig.tight_layout()
    fig.savefig(out / "kh_diagnosis.png")
    plt.close(fig)
    table += ["", f"Reference growth rate {ref.growth_rate:.4f}; error = RMS of M - M_ref "
              "over t in [0.5, t_end] / max M_ref."]
    (out / "kh_diagnosis.md").write_text("\n".join(table) + "\n")
    with open(out / "kh_diagnosis.csv", "w", newline="") as fh:
        csv.writer(fh).writerows(csv_rows)
    print("\n".join(table))


# ---------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    write_outputs(args, runs(args))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The coupled Kelvin–Helmholtz run against the width of its SPH band.

The seed's band ``y in [L/4, 3L/4]`` is narrower than the roll-up's mixing zone at
``t = 4`` (``y ≈ 0.22–0.8 L`` in SPH-only). This workflow runs SPH-only and the coupled
case with one SPH band per ``--band-half-width`` (the band ``y in L/2 ± W L``) at one
resolution, all from the reference's initial field, and measures each against the
converged incompressible reference (:mod:`hybrid.diagnostics.kh_reference`):

- ``kh_band.png``: the fluid at ``t_end`` (band edges dashed), ``M_upper / M_ref`` over
  time, and the inner fluid's volume above ``y = 3L/4`` (``V_inner_above``, the sheet);
- ``kh_band.md`` and ``kh_band.csv``: error of each interface, growth fit, the sheet's
  volume at ``t_end``, steps and wall time per run.

Usage::

    python workflows/kh_band.py --out results/kh_band --resolution 60
    python workflows/kh_band.py --resolution 120 --band-half-width 0.25 0.3 0.35
"""

from __future__ import annotations

# ---------------------------------------------------------------- parameters
import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from hybrid.diagnostics import kh_reference
from hybrid.io.figures import periodic_fluid_distribution
from hybrid.run import run
from hybrid.scenes import make

SEED_BAND = 0.25


def parse(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="results/kh_band")
    p.add_argument("--resolution", type=int, default=60,
                   help="L/dx; (1/2 - W) L/dx must be a multiple of --cell-over-dx")
    p.add_argument("--band-half-width", type=float, nargs="+", default=[SEED_BAND, 0.3],
                   metavar="W", help="coupled SPH bands y in L/2 ± W L (default 0.25 0.3)")
    p.add_argument("--cell-over-dx", type=int, default=3)
    p.add_argument("--t-end", type=float, default=4.0)
    p.add_argument("--quiet", action="store_true")
    return p.parse_args(argv)


# ---------------------------------------------------------------- runs
def runs(args: argparse.Namespace) -> dict[str, tuple[float | None, object]]:
    """``label -> (band half-width or None, Result)``: SPH-only, then one coupled run per
    band."""
    out = Path(args.out)
    base = {"resolution": args.resolution, "t_end": args.t_end, "initial": "solenoidal",
            "output_dt": 0.0, "cell_over_dx": args.cell_over_dx}
    todo = [("SPH-only", None, make("kelvin_helmholtz", {**base, "mode": "sph"}))]
    for w in args.band_half_width:
        todo.append((f"coupled, band L/2 ± {w:g} L", w,
                     make("kelvin_helmholtz", {**base, "mode": "coupled",
                                               "band_half_width": w})))
    results = {}
    for i, (label, w, sc) in enumerate(todo):
        print(f"[kh_band] {label}: dx = L/{args.resolution}, t_end = {args.t_end}", flush=True)
        results[label] = (w, run(sc, out=out / f"run{i}", quiet=args.quiet))
    return results


# ---------------------------------------------------------------- analysis
def rows_of(results: dict) -> list[dict]:
    rows = []
    for label, (w, r) in results.items():
        s, se = r.summary, r.series
        rows.append({
            "run": label, "band_half_width": "" if w is None else w,
            "error_upper": s.get("M_error_upper", float("nan")),
            "error_lower": s.get("M_error_lower", float("nan")),
            "growth_upper": s.get("growth_rate_M_upper", float("nan")),
            "V_inner_above": float(se["V_inner_above"][-1]) if se.get("V_inner_above")
            else float("nan"),
            "steps": s["steps"], "wall_s": s["wall_s"], "stable": s["stable"],
        })
    return rows


def write_outputs(args: argparse.Namespace, results: dict) -> list[dict]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    ref = kh_reference.load()
    n = len(results)
    fig = plt.figure(figsize=(3.2 * n + 7.5, 4.4), dpi=130)
    grid = fig.add_gridspec(1, n + 2, width_ratios=[1] * n + [1.3, 1.3])
    for i, (label, (w, r)) in enumerate(results.items()):
        ax = fig.add_subplot(grid[0, i])
        periodic_fluid_distribution(ax, r.solver.sample(), f"{label}\nt = {r.solver.t:.2f}")
        for edge in ((0.5 - w, 0.5 + w) if w is not None else ()):
            ax.axhline(edge, color="k", lw=0.8, ls="--")
        ax.set_xlabel("x / L")
        ax.title.set_fontsize(8)
    am = fig.add_subplot(grid[0, n])
    av = fig.add_subplot(grid[0, n + 1])
    for label, (w, r) in results.items():
        t = np.asarray(r.series["t"])
        am.plot(t, np.asarray(r.series["M_upper"]) / np.interp(t, ref.t, ref.M_upper),
                lw=1.4, label=label)
        av.plot(t, r.series["V_inner_above"], lw=1.4, label=label)
    am.set_xlabel("t")
    am.set_ylabel("M_upper / M_ref")
    am.set_title("upper interface against the reference", fontsize=9)
    av.set_xlabel("t")
    av.set_ylabel("inner fluid above y = 3L/4 [L²]")
    av.set_title("the band-edge sheet", fontsize=9)
    for a in (am, av):
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle(f"Kelvin–Helmholtz, dx = L/{args.resolution}, VoF cells "
                 f"{args.cell_over_dx} dx: the SPH band's width")
    fig.tight_layout()
    fig.savefig(out / "kh_band.png")
    plt.close(fig)
    rows = rows_of(results)
    with open(out / "kh_band.csv", "w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=list(rows[0]))
        wr.writeheader()
        wr.writerows(rows)
    sph = rows[0]["error_upper"]
    md = [f"Kelvin–Helmholtz at dx = L/{args.resolution} (VoF cells {args.cell_over_dx} dx), "
          f"the reference's initial field, to t = {args.t_end:g}.", "",
          "| run | error upper | / SPH-only | error lower | growth upper | inner above 3L/4 "
          "[L²] | steps | wall s |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['run']} | {100 * r['error_upper']:.2f} % | "
                  f"{r['error_upper'] / sph:.2f} | {100 * r['error_lower']:.2f} % | "
                  f"{r['growth_upper']:.3f} | {r['V_inner_above']:.4f} | {r['steps']} | "
                  f"{r['wall_s']:.0f} |")
    (out / "kh_band.md").write_text("\n".join(md) + "\n")
    print("\n".join(md))
    return rows


# ---------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    results = runs(args)
    write_outputs(args, results)
    return 0 if all(r.summary["stable"] for _, r in results.values()) else 1


if __name__ == "__main__":
    sys.exit(main())

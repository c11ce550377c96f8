"""Run time against error: a resolution ladder per method, one curve per method.

Cases with a reference:

- ``taylor_green`` (SPH): relative error of the decay rate against ``8 pi^2 / Re``;
- ``single_vortex`` (VoF): shape error ``E1`` against the exact final state;
- ``kelvin_helmholtz`` (SPH, VoF, coupled): relative error of the linear growth rate
  against the inviscid Rayleigh value 3.5327, and the RMS difference of ``M(t)`` against
  the finest run of the same method.

Writes ``time_vs_error.png`` (log-log error against wall time), ``time_vs_error.csv``
and ``.md`` (the table with observed orders). Runs are cached by scene hash and code
version: a rerun skips what is there (and says so); ``--force`` reruns.

Usage::

    python workflows/time_vs_error.py --out results/time_vs_error
    python workflows/time_vs_error.py --quick          # small ladder (the slow test)
"""

from __future__ import annotations

# ---------------------------------------------------------------- parameters
import argparse
import sys
from pathlib import Path

import numpy as np

from hybrid.diagnostics.kh_mode import RAYLEIGH_RATE
from hybrid.io.cache import run_cached
from hybrid.scenes import make

LADDERS = {
    "full": {"taylor_green": [25, 50, 100], "single_vortex": [32, 64, 128],
             "kh": [24, 48, 96]},
    "quick": {"taylor_green": [12, 24], "single_vortex": [16, 32], "kh": [12, 24]},
}
KH_T_END = {"full": 1.6, "quick": 0.6}
TG_T_END = {"full": 1.0, "quick": 0.2}


def parse(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="results/time_vs_error")
    p.add_argument("--quick", action="store_true", help="small ladder, short runs")
    p.add_argument("--force", action="store_true", help="rerun cached results")
    p.add_argument("--cases", nargs="+", default=["taylor_green", "single_vortex", "kh_sph",
                                                   "kh_vof", "kh_coupled"])
    return p.parse_args(argv)


# ---------------------------------------------------------------- runs
def ladder(args: argparse.Namespace) -> list[dict]:
    size = "quick" if args.quick else "full"
    cache = Path(args.out) / "runs"
    rows = []

    def add(method: str, h: float, summary: dict, error: float, cached: bool) -> None:
        rows.append({"method": method, "h": h, "wall_s": summary["wall_s"], "error": error,
                     "stable": summary["stable"], "steps": summary["steps"],
                     "n": summary["n_particles"] + summary["n_cells"], "cached": cached})

    if "taylor_green" in args.cases:
        for nx in LADDERS[size]["taylor_green"]:
            sc = make("taylor_green", {"nx": nx, "t_end": TG_T_END[size]})
            s, _, cached = run_cached(sc, cache, args.force)
            add("taylor_green (SPH)", 1.0 / nx, s, abs(s["decay_rate_error"]), cached)
    if "single_vortex" in args.cases:
        for n in LADDERS[size]["single_vortex"]:
            sc = make("single_vortex", {"n": n})
            s, _, cached = run_cached(sc, cache, args.force)
            add("single_vortex (VoF)", 1.0 / n, s, s["E1"], cached)
    for mode in ("sph", "vof", "coupled"):
        if f"kh_{mode}" not in args.cases:
            continue
        runs = []
        for res in LADDERS[size]["kh"]:
            sc = make("kelvin_helmholtz", {"mode": mode, "resolution": res,
                                           "t_end": KH_T_END[size], "output_dt": 0.0})
            s, series, cached = run_cached(sc, cache, args.force)
            runs.append((res, s, series, cached))
        for res, s, _, cached in runs:
            gr = s.get("growth_rate")
            err = abs(gr - RAYLEIGH_RATE) / RAYLEIGH_RATE if gr is not None else np.nan
            add(f"KH growth rate ({mode})", 1.0 / res, s, err, cached)
        ref = runs[-1][2]
        for res, s, series, cached in runs[:-1]:
            m = np.interp(ref["t"], series["t"], series["M"])
            err = float(np.sqrt(np.mean((m - np.asarray(ref["M"])) ** 2) / np.mean(np.square(ref["M"]))))
            add(f"KH M(t) vs finest ({mode})", 1.0 / res, s, err, cached)
    return rows


# ---------------------------------------------------------------- analysis
def observed_orders(rows: list[dict]) -> dict[str, float]:
    """Least-squares slope of ``log error`` against ``log h`` per method."""
    out = {}
    for method in dict.fromkeys(r["method"] for r in rows):
        pts = [(r["h"], r["error"]) for r in rows if r["method"] == method
               and r["error"] is not None and np.isfinite(r["error"]) and r["error"] > 0]
        if len(pts) >= 2:
            h, e = np.log(np.array(pts)).T
            out[method] = float(np.polyfit(h, e, 1)[0])
    return out


def write_outputs(args: argparse.Namespace, rows: list[dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(args.out)
    orders = observed_orders(rows)
    fig, ax = plt.subplots(figsize=(7, 5), dpi=130)
    for method in dict.fromkeys(r["method"] for r in rows):
        rr = [r for r in rows if r["method"] == method and np.isfinite(r["error"])
              and r["error"] > 0]
        if not rr:
            continue
        ax.loglog([r["wall_s"] for r in rr], [r["error"] for r in rr], "o-", lw=1.6,
                  label=f"{method}" + (f", order {orders[method]:.2f}" if method in orders else ""))
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel("error")
    ax.set_title("Run time against error")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "time_vs_error.png")
    plt.close(fig)
    keys = ["method", "h", "n", "steps", "wall_s", "error", "stable", "cached"]
    with open(out / "time_vs_error.csv", "w") as fh:
        fh.write(",".join(keys) + "\n")
        for r in rows:
            fh.write(",".join(str(r[k]) for k in keys) + "\n")
    md = ["| method | h | unknowns | steps | wall s | error | stable |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['method']} | {r['h']:.4g} | {r['n']} | {r['steps']} | "
                  f"{r['wall_s']:.2f} | {r['error']:.3e} | {r['stable']} |")
    md += ["", "Observed orders (slope of log error against log h):", ""]
    md += [f"- {k}: {v:.2f}" for k, v in orders.items()]
    (out / "time_vs_error.md").write_text("\n".join(md) + "\n")
    print("\n".join(md))


# ---------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    rows = ladder(args)
    write_outputs(args, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())

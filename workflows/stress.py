"""Stability stress tests: parameter sweeps of the Kelvin–Helmholtz case per method.

Sweeps (one parameter at a time around the seed's set-up, and pairs for the maps):
density ratio (1, 2, 10, 100, 1000), Reynolds number (1e2 ... 1e6), Mach number
(0.05 ... 0.3), CFL factor (0.1 ... 1.0), initial particle disorder (SPH and coupled), and a long run.
Each run ends stable or with the solver's clean failure message; the workflow records
which, the time of failure, mass drift, largest density deviation and volume-fraction
bounds, and draws one stability map per parameter pair and method (PNG) plus a table.

A run that raises anything but the solver's clean failure is a bug: the workflow stops
and shows it.

Usage::

    python workflows/stress.py --out results/stress --methods sph vof
    python workflows/stress.py --quick           # small maps, short runs (slow test)
"""

from __future__ import annotations

# ---------------------------------------------------------------- parameters
import argparse
import itertools
import sys
from pathlib import Path

import numpy as np

from hybrid.io.cache import run_cached
from hybrid.scenes import make

FULL = {
    "density_ratio": [1.0, 2.0, 10.0, 100.0, 1000.0],
    "re": [1e2, 1e3, 1e4, 1e5, 1e6],
    "ma": [0.05, 0.1, 0.2, 0.3],
    "cfl": [0.1, 0.25, 0.5, 1.0],
    "disorder": [0.0, 0.1, 0.2, 0.4],
}
QUICK = {"density_ratio": [1.0, 10.0, 1000.0], "re": [1e2, 1e6], "ma": [0.05, 0.3],
         "cfl": [0.25, 1.0], "disorder": [0.0, 0.4]}
PAIRS = [("density_ratio", "cfl"), ("re", "ma"), ("disorder", "cfl")]
#: pairs that only make sense with particles
PARTICLE_PAIRS = {("disorder", "cfl")}
#: the CFL knob of each method: SPH acoustic CFL, VoF convective Courant number
CFL_KEY = {"sph": "cfl", "vof": "courant", "coupled": "cfl"}


def parse(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="results/stress")
    p.add_argument("--methods", nargs="+", default=["sph", "vof", "coupled"])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--force", action="store_true")
    p.add_argument("--resolution", type=int, default=None,
                   help="L/dx, a multiple of 12 (default 36, quick 24)")
    p.add_argument("--t-end", type=float, default=None, help="default 2 (quick 0.2)")
    p.add_argument("--long", type=float, default=20.0, help="t_end of the long run")
    return p.parse_args(argv)


# ---------------------------------------------------------------- runs
def one(method: str, params: dict, args: argparse.Namespace, res: int, t_end: float) -> dict:
    kw = {"mode": method, "resolution": res, "t_end": t_end, "output_dt": 0.0,
          "series_dt": max(t_end / 40, 0.01)}
    for k, v in params.items():
        kw[CFL_KEY[method] if k == "cfl" else k] = v
    scene = make("kelvin_helmholtz", kw)
    s, _, cached = run_cached(scene, Path(args.out) / "runs", args.force)
    drift = max(s["mass"]["relative_error"].values()) if s["mass"]["relative_error"] else None
    return {"method": method, **params, "stable": s["stable"], "t_reached": s["t_end"],
            "failure": s["failure"], "mass_drift": drift, "rho_dev_max": s.get("rho_dev_max"),
            "alpha_lo": (s.get("alpha_bounds") or [None, None])[0],
            "alpha_hi": (s.get("alpha_bounds") or [None, None])[1], "wall_s": s["wall_s"],
            "cached": cached}


def sweeps(args: argparse.Namespace) -> list[dict]:
    grid = QUICK if args.quick else FULL
    res = args.resolution or (24 if args.quick else 36)
    t_end = args.t_end or (0.2 if args.quick else 2.0)
    rows = []
    for method in args.methods:
        for a, b in PAIRS:
            if method == "vof" and (a, b) in PARTICLE_PAIRS:
                continue
            for va, vb in itertools.product(grid[a], grid[b]):
                rows.append({**one(method, {a: va, b: vb}, args, res, t_end), "sweep": f"{a}×{b}"})
                print(f"[stress] {method} {a}={va} {b}={vb}: "
                      f"{'stable' if rows[-1]['stable'] else rows[-1]['failure']}", flush=True)
        if not args.quick:
            rows.append({**one(method, {}, args, res, args.long), "sweep": "long"})
    return rows


# ---------------------------------------------------------------- figures and table
def stability_maps(args: argparse.Namespace, rows: list[dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    grid = QUICK if args.quick else FULL
    out = Path(args.out)
    for method in args.methods:
        pairs = [pq for pq in PAIRS if not (method == "vof" and pq in PARTICLE_PAIRS)]
        fig, axes = plt.subplots(1, len(pairs), figsize=(5.5 * len(pairs), 4.5), dpi=130)
        for ax, (a, b) in zip(np.atleast_1d(axes), pairs):
            va, vb = grid[a], grid[b]
            img = np.full((len(vb), len(va)), np.nan)
            for r in rows:
                if r["method"] == method and r.get("sweep") == f"{a}×{b}":
                    i, j = vb.index(r[b]), va.index(r[a])
                    img[i, j] = 1.0 if r["stable"] else r["t_reached"] / (args.t_end or (0.2 if args.quick else 2.0))
            im = ax.imshow(img, origin="lower", cmap="RdYlGn", vmin=0, vmax=1, aspect="auto")
            ax.set_xticks(range(len(va)), [f"{v:g}" for v in va])
            ax.set_yticks(range(len(vb)), [f"{v:g}" for v in vb])
            ax.set_xlabel(a)
            ax.set_ylabel(b)
            for i in range(len(vb)):
                for j in range(len(va)):
                    if np.isfinite(img[i, j]):
                        ax.text(j, i, "ok" if img[i, j] == 1 else f"{img[i, j]:.2f}",
                                ha="center", va="center", fontsize=8)
            ax.set_title(f"{method}: {a} × {b}")
        fig.colorbar(im, ax=axes, label="fraction of t_end reached stably")
        fig.savefig(out / f"stability_{method}.png")
        plt.close(fig)


def table(args: argparse.Namespace, rows: list[dict]) -> None:
    keys = ["method", "sweep", "density_ratio", "re", "ma", "cfl", "disorder", "stable",
            "t_reached",
            "mass_drift", "rho_dev_max", "alpha_lo", "alpha_hi", "wall_s", "failure"]
    out = Path(args.out)
    with open(out / "stress.csv", "w") as fh:
        fh.write(",".join(keys) + "\n")
        for r in rows:
            fh.write(",".join(str(r.get(k, "")).replace(",", ";") for k in keys) + "\n")
    md = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for r in rows:
        md.append("| " + " | ".join(_fmt(r.get(k, "")) for k in keys) + " |")
    (out / "stress.md").write_text("\n".join(md) + "\n")
    n_ok = sum(r["stable"] for r in rows)
    print(f"[stress] {n_ok}/{len(rows)} runs stable; table in {out / 'stress.md'}")


def _fmt(v: object) -> str:
    if isinstance(v, float):
        return f"{v:.3g}"
    return "" if v is None else str(v).replace("|", "/")


# ---------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    rows = sweeps(args)
    table(args, rows)
    stability_maps(args, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Run time against error on the seed's Kelvin–Helmholtz case: SPH, VoF and coupled.

Every run of a resolution ladder per method is measured against the converged
incompressible reference (:mod:`hybrid.diagnostics.kh_reference`): the error of an
interface is the RMS of ``M(t) - M_ref(t)`` over ``t in [0.5, t_end]`` divided by the
largest ``M_ref``; a run's error is the larger of its two interfaces (the coupled run's
upper interface lies in the SPH band, the lower one in the VoF).

Writes ``time_vs_error.png`` (error against wall time on the machine's cores, and error
against resolution with the observed orders), ``time_vs_error.csv`` (``method,
resolution, wall_s, steps, unknowns, error_upper, error_lower, growth_rate``) and
``time_vs_error.md`` (the table, the orders, and the answer: the wall time each method
needs for the target error, by log-log interpolation along its ladder). Runs are
cached by scene hash and the package's source hash; a rerun skips what is there (and says so);
``--force`` reruns. The full ladder checkpoints every run, so a killed ladder resumes
its unfinished run where it stopped.

Usage::

    python workflows/time_vs_error.py --out results/time_vs_error    # full ladder, hours
    python workflows/time_vs_error.py --quick                        # small ladder (a test)
    python workflows/time_vs_error.py --ma 0.05   # where the discretisation error shows
    python workflows/time_vs_error.py --figures-at 120 240   # and the seed's Fig. 2, 3

With ``--figures-at N`` the seed's Fig. 2 and Fig. 3 (``workflows/kelvin_helmholtz.py``)
are drawn from the ladder's own runs at ``L/N`` (SPH, each coupled band) and a VoF-only
run on the coupled run's cells (``3 dx``, run and cached here), into ``fig_L<N>/`` (the
widest band) and ``fig_L<N>_band_<W>/`` (each other band).
"""

from __future__ import annotations

# ---------------------------------------------------------------- parameters
import argparse
import sys
from pathlib import Path

import numpy as np

from hybrid.io.cache import cache_folder, run_cached
from hybrid.scenes import make

#: L/dx of the particles (SPH, coupled) or L/Δx of the cells (VoF)
LADDERS = {
    "full": {"sph": [60, 120, 240], "vof": [32, 64, 128, 256], "coupled": [60, 120, 240]},
    "quick": {"sph": [24, 36], "vof": [16, 32], "coupled": [24, 36]},
}
T_END = {"full": 4.0, "quick": 0.7}
#: half-widths of the coupled runs' SPH band, in L: the seed's 0.25 and 0.3, which holds
#: the roll-up's mixing zone to t = 4 (docs/method/coupling.md)
BANDS = {"full": [0.25, 0.3], "quick": [0.25]}
SEED_BAND = 0.25
TARGET = 0.02
COLOURS = {"vof": "tab:orange", "sph": "tab:blue", "coupled": "tab:green"}
WIDE_COLOURS = ["tab:red", "tab:purple", "tab:brown"]


def parse(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="results/time_vs_error")
    p.add_argument("--quick", action="store_true", help="small ladder, short runs")
    p.add_argument("--force", action="store_true", help="rerun cached results")
    p.add_argument("--methods", nargs="+", default=["sph", "vof", "coupled"],
                   choices=["sph", "vof", "coupled"])
    p.add_argument("--target", type=float, default=TARGET, help="error the answer is for")
    p.add_argument("--ma", type=float, default=0.1,
                   help="Mach number of every run (the seed's 0.1; the weakly compressible "
                        "methods lag the incompressible reference by about 2.7 %% in the "
                        "linear phase at 0.1 and 0.8 %% at 0.05, docs/method/sph.md)")
    p.add_argument("--initial", default="solenoidal", choices=("seed", "solenoidal"),
                   help="initial field: the reference's (the seed's field projected onto "
                        "divergence-free fields, default) or the seed's own")
    p.add_argument("--cell-over-dx", type=int, default=3,
                   help="coupled runs: VoF cells of this many dx (default: the seed's 3; "
                        "1 puts both interfaces at the same spacing)")
    p.add_argument("--band-half-width", type=float, nargs="+", default=None, metavar="W",
                   help="coupled runs: one ladder per SPH band y in L/2 ± W L (default: the "
                        "seed's 0.25 and 0.3 for the full ladder, 0.25 for --quick)")
    p.add_argument("--max-resolution", type=int, default=None, metavar="N",
                   help="run the ladders' rungs up to L/N only (the cheap part of a ladder "
                        "first; a later run without it adds the rest from the cache)")
    p.add_argument("--cached-only", action="store_true",
                   help="report the runs of the ladder already in the cache, run nothing "
                        "(the figure of a ladder cut short)")
    p.add_argument("--figures-at", type=int, nargs="+", default=None, metavar="N",
                   help="also draw Fig. 2 and 3 from the ladder's runs at L/N (each N)")
    p.add_argument("--checkpoint-every", type=int, default=None, metavar="STEPS",
                   help="checkpoint each run every STEPS steps; a killed ladder resumes "
                        "its unfinished run (default: 2000 for the full ladder)")
    return p.parse_args(argv)


# ---------------------------------------------------------------- runs
def ladder_scene(args: argparse.Namespace, method: str, res: int, band: float,
                 cell_over_dx: int | None = None):
    """The scene of one rung: ``L/res``, the band ``band`` (coupled), VoF cells of
    ``cell_over_dx`` (default: the coupled runs' ``--cell-over-dx``, 1 for VoF-only)."""
    size = "quick" if args.quick else "full"
    k = cell_over_dx or (args.cell_over_dx if method == "coupled" else 1)
    return make("kelvin_helmholtz", {"mode": method, "resolution": res, "ma": args.ma,
                                     "t_end": T_END[size], "output_dt": 0.0,
                                     "initial": args.initial, "cell_over_dx": k,
                                     "band_half_width": band})


def ladder(args: argparse.Namespace) -> list[dict]:
    size = "quick" if args.quick else "full"
    cache = Path(args.out) / "runs"
    every = args.checkpoint_every or (None if args.quick else 2000)
    rows = []
    # the cheap rung of every method first, so a ladder cut short still compares them
    bands = args.band_half_width or BANDS[size]
    rungs = sorted(((i, method, w, res) for method in args.methods
                    for w in (bands if method == "coupled" else [SEED_BAND])
                    for i, res in enumerate(LADDERS[size][method])
                    if args.max_resolution is None or res <= args.max_resolution),
                   key=lambda r: r[0])
    for _, method, w, res in rungs:
            label = method if w == SEED_BAND else f"{method} ±{w:g} L"
            sc = ladder_scene(args, method, res, w)
            if args.cached_only and not (cache_folder(sc, cache) / "summary.json").exists():
                print(f"[time_vs_error] {label} L/{res}: not in the cache, left out")
                continue
            s, _, cached = run_cached(sc, cache, args.force, checkpoint_every=every)
            rows.append({
                "method": label,
                "band_half_width": w if method == "coupled" else float("nan"),
                "resolution": res,
                "wall_s": s["wall_s"], "steps": s["steps"],
                "unknowns": s["n_particles"] + s["n_cells"],
                "error_upper": s.get("M_error_upper", float("nan")),
                "error_lower": s.get("M_error_lower", float("nan")),
                "growth_rate": s.get("growth_rate", float("nan")),
                "reference_growth_rate": s.get("reference_growth_rate", float("nan")),
                "stable": s["stable"], "cached": cached,
            })
    return rows


# ---------------------------------------------------------------- analysis
def run_error(r: dict) -> float:
    """The larger of the two interfaces' errors."""
    return float(np.nanmax([r["error_upper"], r["error_lower"]]))


def observed_order(rows: list[dict]) -> float:
    """Least-squares slope of ``-log error`` against ``log resolution``."""
    pts = [(r["resolution"], run_error(r)) for r in rows
           if np.isfinite(run_error(r)) and run_error(r) > 0]
    if len(pts) < 2:
        return float("nan")
    n, e = np.log(np.array(pts)).T
    return float(-np.polyfit(n, e, 1)[0])


def richardson(rows: list[dict]) -> tuple[float, float] | None:
    """``(p, a)`` of ``e = a + b N^-p`` through the three finest rungs of a ladder whose
    resolution doubles (``N``: L/dx): the order of convergence towards the limit ``a``,
    the part of the error no resolution removes (at ``Ma > 0`` the compressible problem's
    distance from the incompressible reference). None with fewer than three rungs, a
    ratio that is not 2, or errors that do not fall monotonically."""
    pts = sorted((r["resolution"], run_error(r)) for r in rows if np.isfinite(run_error(r)))
    if len(pts) < 3:
        return None
    (n1, e1), (n2, e2), (n3, e3) = pts[-3:]
    if n2 != 2 * n1 or n3 != 2 * n2 or not (e1 > e2 > e3):
        return None
    q = (e1 - e2) / (e2 - e3)
    if q <= 1.0:
        return None
    order = float(np.log2(q))
    return order, float(e3 - (e2 - e3) / (q - 1.0))


def time_for(rows: list[dict], target: float) -> float | None:
    """Wall time at ``target`` error, log-log interpolated between the two runs of the
    ladder that bracket it; None when no run of the ladder reaches it."""
    pts = sorted((run_error(r), r["wall_s"]) for r in rows if np.isfinite(run_error(r)))
    if not pts or pts[0][0] > target:
        return None
    below = [p for p in pts if p[0] <= target]
    above = [p for p in pts if p[0] > target]
    if not above:
        return min(w for _, w in below)
    (e0, w0), (e1, w1) = max(below), min(above)
    f = (np.log(target) - np.log(e1)) / (np.log(e0) - np.log(e1))
    return float(np.exp(np.log(w1) + f * (np.log(w0) - np.log(w1))))


def answer(rows: list[dict], target: float) -> list[str]:
    """Sentences stating the cheapest method for ``target`` error."""
    times = {}
    for method in dict.fromkeys(r["method"] for r in rows):
        times[method] = time_for([r for r in rows if r["method"] == method], target)
    reached = {m: t for m, t in times.items() if t is not None}
    out = []
    for m, t in times.items():
        out.append(f"- {m}: " + (f"{t:.0f} s for {100 * target:g} % error" if t is not None
                                 else f"no run of the ladder reaches {100 * target:g} %"))
    if reached:
        best = min(reached, key=reached.get)
        others = [f"{reached[m] / reached[best]:.1f}x cheaper than {m}"
                  for m in reached if m != best]
        out.append(f"- cheapest for {100 * target:g} % error: **{best}**"
                   + (f" ({', '.join(others)})" if others else ""))
    return out


def write_outputs(args: argparse.Namespace, rows: list[dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(args.out)
    methods = list(dict.fromkeys(r["method"] for r in rows))
    orders = {m: observed_order([r for r in rows if r["method"] == m]) for m in methods}
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.6), dpi=130)
    wide = iter(WIDE_COLOURS)
    colours = {m: COLOURS.get(m) or next(wide) for m in methods}
    for m in methods:
        rr = [r for r in rows if r["method"] == m and np.isfinite(run_error(r))]
        if not rr:
            continue
        ax.loglog([r["wall_s"] for r in rr], [run_error(r) for r in rr], "o-", lw=1.6,
                  color=colours[m], label=m)
        for r in rr:
            ax.annotate(f"L/{r['resolution']}", (r["wall_s"], run_error(r)), fontsize=7,
                        textcoords="offset points", xytext=(4, 4))
        bx.loglog([r["resolution"] for r in rr], [r["error_upper"] for r in rr], "o-",
                  color=colours[m], label=f"{m} upper (order of the larger: {orders[m]:.2f})")
        bx.loglog([r["resolution"] for r in rr], [r["error_lower"] for r in rr], "s--",
                  color=colours[m], alpha=0.6, label=f"{m} lower")
    for a in (ax, bx):
        a.axhline(args.target, color="0.4", lw=0.8, ls=":")
        a.grid(alpha=0.3, which="both")
        a.legend(fontsize=8)
        a.set_ylabel("RMS of M - M_ref over t in [0.5, t_end] / max M_ref")
    ax.set_xlabel("wall time on this machine [s]")
    ax.set_title("Kelvin–Helmholtz: error against run time")
    bx.set_xlabel("L / dx (SPH, coupled) or L / Δx (VoF)")
    bx.set_title("error against resolution")
    fig.tight_layout()
    fig.savefig(out / "time_vs_error.png")
    plt.close(fig)
    keys = ["method", "band_half_width", "resolution", "wall_s", "steps", "unknowns", "error_upper",
            "error_lower", "growth_rate", "stable", "cached"]
    with open(out / "time_vs_error.csv", "w") as fh:
        fh.write(",".join(keys) + "\n")
        for r in rows:
            fh.write(",".join(str(r[k]) for k in keys) + "\n")
    md = ["| method | L/dx | unknowns | steps | wall s | error upper | error lower | growth | stable |",
          "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['method']} | {r['resolution']} | {r['unknowns']} | {r['steps']} | "
                  f"{r['wall_s']:.1f} | {100 * r['error_upper']:.2f} % | "
                  f"{100 * r['error_lower']:.2f} % | {r['growth_rate']:.3f} | {r['stable']} |")
    ref_rate = next((r["reference_growth_rate"] for r in rows
                     if np.isfinite(r["reference_growth_rate"])), float("nan"))
    md += ["", f"Reference growth rate: {ref_rate:.4f}.", "",
           "Observed orders (slope of -log error against log resolution):", ""]
    md += [f"- {m}: {orders[m]:.2f}" for m in methods]
    fits = {m: richardson([r for r in rows if r["method"] == m]) for m in methods}
    if any(fits.values()):
        md += ["", "Through the three finest rungs, `e = a + b N^-p` (the order towards the "
               "limit `a` no resolution removes):", ""]
        md += [f"- {m}: p = {f[0]:.2f}, a = {100 * f[1]:.2f} %" for m, f in fits.items() if f]
    md += ["", "Run time for the target error:", ""] + answer(rows, args.target)
    (out / "time_vs_error.md").write_text("\n".join(md) + "\n")
    print("\n".join(md))


# ---------------------------------------------------------------- Fig. 2 and 3
def figures_at(args: argparse.Namespace, res: int) -> list[Path]:
    """Fig. 2, Fig. 3 and the report at ``L/res`` from the ladder's cached runs (SPH, each
    coupled band) and a VoF-only run on the coupled cells, one folder per band."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import kelvin_helmholtz as kh

    size = "quick" if args.quick else "full"
    for method in ("sph", "coupled"):
        if res not in LADDERS[size][method]:
            raise SystemExit(f"time_vs_error: --figures-at {res}: not a {method} rung of the "
                             f"{size} ladder {LADDERS[size][method]}")
    cache = Path(args.out) / "runs"
    vof = ladder_scene(args, "vof", res, SEED_BAND, cell_over_dx=args.cell_over_dx)
    run_cached(vof, cache)
    sph = cache_folder(ladder_scene(args, "sph", res, SEED_BAND), cache)
    bands = args.band_half_width or BANDS[size]
    made = []
    for w in bands:
        coupled = cache_folder(ladder_scene(args, "coupled", res, w), cache)
        missing = [f for f in (sph, coupled) if not (f / "summary.json").exists()]
        if missing:
            print(f"[time_vs_error] Fig. 2/3 at L/{res}, band ±{w:g} L: {missing[0]} has not "
                  "run (run the ladder first)")
            continue
        out = Path(args.out) / (f"fig_L{res}" if w == max(bands) else f"fig_L{res}_band_{w:g}")
        kh.main(["--out", str(out), "--from-runs", f"vof={cache_folder(vof, cache)}",
                 f"sph={sph}", f"coupled={coupled}"])
        made.append(out)
    return made


# ---------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    rows = ladder(args)
    if not rows:
        print("[time_vs_error] no run of the ladder is in the cache: nothing to report")
        return 1
    write_outputs(args, rows)
    for res in args.figures_at or []:
        figures_at(args, res)
    return 0


if __name__ == "__main__":
    sys.exit(main())

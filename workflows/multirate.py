"""Multi-rate against single-rate coupled stepping on the seed's Kelvin–Helmholtz case.

Runs the coupled case at each ``--resolution`` with ``substeps=1`` (single-rate, one step
for both domains), ``substeps=auto`` with the ghosts extrapolated in time (the default)
and ``substeps=auto`` with the ghosts lagged, to ``--t-end``; cached by scene hash and
the package's source hash (a killed run resumes from its checkpoint).

Writes ``multirate.png`` (M(t) of the upper and lower interface of each run with the
converged reference, and each multi-rate run's difference from the single-rate one),
``multirate.csv`` and ``multirate.md``: per run the wall time, VoF and SPH steps, the RMS
of ``M - M_single`` over ``t in [0.5, t_end]`` divided by the largest ``M_single`` (per
interface), the error against the reference, the mass drift and the speed-up in wall
time over the single-rate run.

Usage::

    python workflows/multirate.py --resolution 60 120 --out results/multirate
    python workflows/multirate.py --quick          # L/24 to t = 0.5 (a test)
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from hybrid.io.cache import run_cached
from hybrid.scenes import make

#: (label, scene keys) of the compared schemes; the first is the baseline
SCHEMES = [("single-rate", {"substeps": "1"}),
           ("multi-rate, extrapolated ghosts", {"substeps": "auto"}),
           ("multi-rate, lagged ghosts", {"substeps": "auto", "ghost_time": "lag"})]
COLOURS = ["0.2", "tab:green", "tab:purple"]


def parse(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="results/multirate")
    p.add_argument("--resolution", type=int, nargs="+", default=[60, 120],
                   help="L/dx of the coupled runs (multiples of 12)")
    p.add_argument("--t-end", type=float, default=4.0)
    p.add_argument("--quick", action="store_true", help="L/24 to t = 0.5")
    p.add_argument("--force", action="store_true", help="rerun cached results")
    a = p.parse_args(argv)
    if a.quick:
        a.resolution, a.t_end = [24], 0.5
    return a


def rms_difference(t: np.ndarray, m: np.ndarray, t0: np.ndarray, m0: np.ndarray,
                   t_from: float = 0.5) -> float:
    """RMS of ``m - m0`` over ``t >= t_from`` (``m0`` interpolated to ``t``) divided by
    the largest ``m0`` there; NaN when the runs share no such times."""
    sel = t >= t_from - 1e-9
    if not sel.any() or t0[-1] < t[sel][0]:
        return float("nan")
    ref = np.interp(t[sel], t0, m0)
    return float(np.sqrt(np.mean((m[sel] - ref) ** 2)) / np.abs(ref).max())


def runs(args: argparse.Namespace) -> list[dict]:
    cache = Path(args.out) / "runs"
    rows = []
    for res in args.resolution:
        base = None
        for label, keys in SCHEMES:
            sc = make("kelvin_helmholtz", {"mode": "coupled", "resolution": res,
                                           "t_end": args.t_end, "output_dt": 0.0,
                                           "series_dt": 0.01, **keys})
            s, series, cached = run_cached(sc, cache, args.force, checkpoint_every=500)
            t = np.asarray(series["t"])
            row = {"resolution": res, "scheme": label, "wall_s": s["wall_s"],
                   "vof_steps": s["steps"], "sph_steps": s.get("sph_steps", s["steps"]),
                   "stable": s["stable"], "cached": cached,
                   "error_upper": s.get("M_error_upper", float("nan")),
                   "error_lower": s.get("M_error_lower", float("nan")),
                   "drift": max(abs(v) for v in s["mass_drift"].values()),
                   "t": t, "M_upper": np.asarray(series["M_upper"]),
                   "M_lower": np.asarray(series["M_lower"])}
            if base is None:
                base = row
            for side in ("upper", "lower"):
                row[f"diff_{side}"] = rms_difference(t, row[f"M_{side}"], base["t"],
                                                     base[f"M_{side}"])
            row["speedup"] = base["wall_s"] / row["wall_s"]
            rows.append(row)
    return rows


def write_outputs(args: argparse.Namespace, rows: list[dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from hybrid.diagnostics.kh_reference import MissingReference, load

    out = Path(args.out)
    try:
        ref = load()
    except MissingReference:
        ref = None
    res_list = list(dict.fromkeys(r["resolution"] for r in rows))
    fig, axes = plt.subplots(2, len(res_list), figsize=(5.5 * len(res_list), 7.5), dpi=120,
                             squeeze=False, sharex=True)
    for j, res in enumerate(res_list):
        ax, bx = axes[0, j], axes[1, j]
        rr = [r for r in rows if r["resolution"] == res]
        if ref is not None:
            ax.semilogy(ref.t, ref.M_upper, color="tab:red", lw=2.5, alpha=0.35,
                        label="reference (Dedalus)")
        for r, col in zip(rr, COLOURS):
            ax.semilogy(r["t"], r["M_upper"], color=col, lw=1.2, label=f"{r['scheme']}, upper")
            ax.semilogy(r["t"], r["M_lower"], color=col, lw=1.0, ls="--")
            if r is not rr[0]:
                base = rr[0]
                for side, ls in (("upper", "-"), ("lower", "--")):
                    d = r[f"M_{side}"] - np.interp(r["t"], base["t"], base[f"M_{side}"])
                    bx.plot(r["t"], d / np.abs(base[f"M_{side}"]).max(), color=col, ls=ls,
                            lw=1.0, label=f"{r['scheme']}, {side}")
        ax.set_title(f"coupled KH, L/dx = {res} (dashed: lower interface)")
        ax.set_ylabel("M(t)")
        ax.legend(fontsize=7)
        bx.axhline(0.0, color="0.5", lw=0.6)
        bx.set_xlabel("t")
        bx.set_ylabel("(M - M_single-rate) / max M_single-rate")
        bx.legend(fontsize=7)
        for a in (ax, bx):
            a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "multirate.png")
    plt.close(fig)
    keys = ["resolution", "scheme", "wall_s", "vof_steps", "sph_steps", "diff_upper",
            "diff_lower", "error_upper", "error_lower", "drift", "speedup", "stable"]
    with open(out / "multirate.csv", "w", newline="") as fh:
        w = csv.writer(fh)  # quoted: the schemes' labels hold commas
        w.writerow(keys)
        for r in rows:
            w.writerow([r[k] for k in keys])
    md = [f"Coupled Kelvin–Helmholtz to t = {args.t_end:g}.", "",
          "| L/dx | scheme | wall s | VoF steps | SPH steps | RMS diff. from single-rate "
          "upper / lower | error vs reference upper / lower | mass drift | speed-up | "
          "stable |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['resolution']} | {r['scheme']} | {r['wall_s']:.1f} | "
                  f"{r['vof_steps']} | {r['sph_steps']} | {100 * r['diff_upper']:.2f} / "
                  f"{100 * r['diff_lower']:.2f} % | {100 * r['error_upper']:.2f} / "
                  f"{100 * r['error_lower']:.2f} % | {r['drift']:.1e} | "
                  f"{r['speedup']:.2f}x | {r['stable']} |")
    (out / "multirate.md").write_text("\n".join(md) + "\n")
    print("\n".join(md))


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    rows = runs(args)
    write_outputs(args, rows)
    return 0 if all(r["stable"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())

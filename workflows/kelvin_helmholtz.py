"""The seed's Kelvin–Helmholtz study (section IV): VoF-only, SPH-only and coupled runs.

Writes, in ``--out``:

- ``fig2_fluid_distribution.png``: fluid in ``x, y in [0, L]`` at ``t_end`` per run
  (the seed's Fig. 2);
- ``fig3_mode_amplitude.png``: ``M(t)`` of the ``k = 2 pi / L`` mode per run (Fig. 3);
- ``M.csv``: the ``M(t)`` series of every run on the common output times;
- ``report.md``: growth rate, ``M`` at t = 1..4, RMS differences, mass drift, wall time;
- one results folder per run (``summary.json``, ``series.csv``, ``fields/``);
- with ``--page``: the validation page ``docs/validation/kelvin_helmholtz.md`` (the runs
  against the converged incompressible reference, with both figures).

Usage::

    python workflows/kelvin_helmholtz.py --out results/kh --resolution 120 --t-end 4
    python workflows/kelvin_helmholtz.py --modes sph vof --resolution 600   # paper's dx
    python workflows/kelvin_helmholtz.py --out results/kh240 \
        --from-runs sph=results/runs/sph240 coupled=results/runs/coupled240  # no new run
"""

from __future__ import annotations

# ---------------------------------------------------------------- parameters
import argparse
import sys
from pathlib import Path

import numpy as np

from hybrid.diagnostics.kh_mode import RAYLEIGH_RATE
from hybrid.errors import ConfigError
from hybrid.io.figures import periodic_fluid_distribution
from hybrid.run import run
from hybrid.scenes import make

ALL_MODES = ("vof", "sph", "coupled")
COLOURS = {"vof": "tab:orange", "sph": "tab:blue", "coupled": "tab:green"}


def parse(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="results/kelvin_helmholtz")
    p.add_argument("--modes", nargs="+", default=list(ALL_MODES), choices=ALL_MODES)
    p.add_argument("--resolution", type=int, default=36,
                   help="L/dx (multiple of 12 for the coupled run; paper: 600)")
    p.add_argument("--cell-over-dx", type=int, default=3,
                   help="VoF cell size in units of dx, VoF-only and coupled (seed: 3)")
    p.add_argument("--initial", default="seed", choices=("seed", "solenoidal"),
                   help="the seed's initial field or its divergence-free projection")
    p.add_argument("--band-half-width", type=float, default=0.25, metavar="W",
                   help="coupled run: SPH band y in L/2 ± W L (the seed's 0.25; 0.3 holds "
                        "the roll-up to t = 4)")
    p.add_argument("--density-ratio", type=float, default=1.0)
    p.add_argument("--t-end", type=float, default=4.0)
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--page", action="store_true",
                   help="write docs/validation/kelvin_helmholtz.md from these runs")
    p.add_argument("--from-runs", nargs="+", default=None, metavar="MODE=DIR",
                   help="draw the figures and the report from finished runs' results "
                        "folders (e.g. sph=results/kh/sph) instead of running; their "
                        "scene parameters replace the ones above")
    return p.parse_args(argv)


# ---------------------------------------------------------------- runs
def run_modes(args: argparse.Namespace) -> dict[str, object]:
    out = Path(args.out)
    results = {}
    for mode in args.modes:
        scene = make("kelvin_helmholtz", {"mode": mode, "resolution": args.resolution,
                                          "density_ratio": args.density_ratio,
                                          "t_end": args.t_end, "initial": args.initial,
                                          "cell_over_dx": args.cell_over_dx,
                                          "band_half_width": args.band_half_width})
        print(f"[kh] {mode}: dx = L/{args.resolution}, t_end = {args.t_end}, "
              f"initial {args.initial}, VoF cells {args.cell_over_dx} dx", flush=True)
        results[mode] = run(scene, out=out / mode, quiet=args.quiet)
        s = results[mode].summary
        print(f"[kh] {mode}: {s['steps']} steps, {s['wall_s']:.1f} s, stable={s['stable']}",
              flush=True)
    return results


def load_runs(args: argparse.Namespace) -> dict[str, object]:
    """``--from-runs``: each ``MODE=DIR`` read back (:func:`hybrid.io.fields.finished_run`);
    the runs must be of the Kelvin–Helmholtz scene, of the mode named, at one resolution,
    and ``args`` takes their parameters."""
    from hybrid.io.fields import finished_run

    results = {}
    for spec in args.from_runs:
        mode, sep, folder = spec.partition("=")
        if not sep or mode not in ALL_MODES:
            raise ConfigError(f"--from-runs {spec!r}: expected MODE=DIR with MODE one of "
                              f"{ALL_MODES}")
        r = finished_run(folder)
        s = r.summary
        if s.get("scene") != "kelvin_helmholtz" or s.get("mode") != mode:
            raise ConfigError(f"--from-runs {spec!r}: a {s.get('scene')} run in mode "
                              f"{s.get('mode')}, not kelvin_helmholtz in mode {mode}")
        results[mode] = r
    first = next(iter(results.values())).summary["params"]
    for mode, r in results.items():
        p = r.summary["params"]
        for key in ("resolution", "density_ratio", "initial", "t_end"):
            if p.get(key) != first.get(key):
                raise ConfigError(f"--from-runs: {key} = {p.get(key)!r} in the {mode} run, "
                                  f"{first.get(key)!r} in another")
    args.resolution, args.density_ratio = first["resolution"], first["density_ratio"]
    args.initial, args.t_end = first["initial"], first["t_end"]
    if "coupled" in results:
        cp = results["coupled"].summary["params"]
        args.band_half_width, args.cell_over_dx = cp["band_half_width"], cp["cell_over_dx"]
    return results


# ---------------------------------------------------------------- analysis
def rms_difference(t_a, m_a, t_b, m_b) -> float:
    """RMS of ``M_a - M_b`` relative to the RMS of ``M_b`` on ``t_b``'s times."""
    m_a_on_b = np.interp(t_b, t_a, m_a)
    return float(np.sqrt(np.mean((m_a_on_b - m_b) ** 2)) / np.sqrt(np.mean(np.asarray(m_b) ** 2)))


def fluid_distribution(ax, result, title: str) -> None:
    """Filled contour of the ``inner`` fluid's volume fraction over ``x, y in [0, L]``."""
    periodic_fluid_distribution(ax, result.solver.sample(), title)
    ax.set_xlabel("x / L")


def reference_for(results: dict):
    """The converged reference when every run's scene is its problem, else None."""
    from hybrid.diagnostics import kh_reference

    ref = kh_reference.load()
    ok = all("M_error_upper" in r.summary or "reference_growth_rate" in r.summary
             for r in results.values())
    return ref if ok else None


def _pct(v) -> str:
    return "—" if v is None else f"{100 * v:.2f} %"


def _g(v) -> str:
    """``v`` to 4 digits; a dash for no value (``None`` as a summary read back holds it,
    or NaN)."""
    return "—" if v is None or v != v else f"{v:.4g}"


def figures_and_report(args: argparse.Namespace, results: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(args.out)
    modes = list(results)
    fig, axes = plt.subplots(1, len(modes), figsize=(4 * len(modes), 4.2), dpi=130,
                             squeeze=False)
    for ax, mode in zip(axes[0], modes):
        fluid_distribution(ax, results[mode], f"{mode.upper()}, t = {results[mode].solver.t:.2f}")
    axes[0][0].set_ylabel("y / L")
    fig.tight_layout()
    fig.savefig(out / "fig2_fluid_distribution.png")
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), dpi=130, sharey=True)
    ref = reference_for(results)
    for ax, key, where in ((axes[0], "M_upper", "upper interface y = L/2 (SPH band when coupled)"),
                           (axes[1], "M_lower", "lower interface y = -L/2 (VoF when coupled)")):
        if ref is not None:
            ax.semilogy(ref.t, getattr(ref, key), "k-", lw=2.6, alpha=0.35,
                        label="reference (incompressible, converged)")
        for mode in modes:
            s = results[mode].series
            ax.semilogy(s["t"], s[key], color=COLOURS[mode], lw=1.8, label=mode)
        ax.set_xlabel("t")
        ax.set_title(where, fontsize=10)
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("M (k = 2π/L)")
    axes[0].legend()
    fig.suptitle(f"Kelvin–Helmholtz mode amplitude, dx = L/{args.resolution}")
    fig.tight_layout()
    fig.savefig(out / "fig3_mode_amplitude.png")
    plt.close(fig)

    t_ref = np.asarray(results[modes[0]].series["t"])
    with open(out / "M.csv", "w") as fh:
        fh.write("t," + ",".join(f"M_{m}" for m in modes) + "\n")
        cols = [np.interp(t_ref, results[m].series["t"], results[m].series["M"]) for m in modes]
        for i, tt in enumerate(t_ref):
            fh.write(f"{tt!r}," + ",".join(repr(float(c[i])) for c in cols) + "\n")

    lines = [f"# Kelvin–Helmholtz, dx = L/{args.resolution}, density ratio "
             f"{args.density_ratio}, t_end = {args.t_end}", "",
             "| run | stable | growth rate (t 0.4–1.2) | M(0) | M(1) | M(2) | M(3) | M(4) | "
             "max mass drift | steps | wall s |", "|" + "---|" * 11]
    for mode in modes:
        s = results[mode].summary
        drift = max(s["mass"]["relative_error"].values())
        ms = [s.get(k) for k in ("M0", "M_t1", "M_t2", "M_t3", "M_t4")]
        fmt = " | ".join(_g(v) for v in ms)
        lines.append(f"| {mode} | {s['stable']} | {_g(s['growth_rate'])} | {fmt} | "
                     f"{drift:.2e} | {s['steps']} | {s['wall_s']:.1f} |")
    lines += [""]
    if ref is not None:
        lines += ["Against the converged incompressible reference (growth rate "
                  f"{ref.growth_rate:.4f}; RMS of M - M_ref over t in [0.5, t_end] / max M_ref):",
                  "", "| run | error upper | error lower |", "|---|---|---|"]
        for mode in modes:
            s = results[mode].summary
            lines.append(f"| {mode} | {_pct(s.get('M_error_upper'))} | "
                         f"{_pct(s.get('M_error_lower'))} |")
        lines += [""]
    lines += [f"Inviscid Rayleigh growth rate (a bound at Re = 1e4): {RAYLEIGH_RATE}.", ""]
    for a, b in (("coupled", "sph"), ("coupled", "vof"), ("sph", "vof")):
        if a in results and b in results:
            sa, sb = results[a].series, results[b].series
            parts = [f"{key} {100 * rms_difference(sa['t'], sa[key], sb['t'], sb[key]):.2f} %"
                     for key in ("M", "M_upper", "M_lower")]
            lines.append(f"- RMS difference, {a} vs {b}: " + ", ".join(parts))
    lines += ["", "M is the mean of the two interfaces' amplitudes; in the coupled run the "
              "upper interface lies in the SPH band and the lower one in the VoF."]
    (out / "report.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


# ---------------------------------------------------------------- validation page
#: bounds of the page's checks, from the convergence study (docs/validation)
GROWTH_TOLERANCE = 0.10


def write_validation_page(args: argparse.Namespace, results: dict) -> None:
    """``docs/validation/kelvin_helmholtz.md`` from these runs (hybrid.io.validation_page)."""
    from hybrid.diagnostics import kh_reference
    from hybrid.io.validation_page import Case, Check, write_page

    ref = kh_reference.load()
    meta = ref.meta
    diffs = ", ".join(f"{k}: {v:.1e}" for k, v in meta["max_rel_diff_coarser"].items())
    case = Case(
        name="kelvin_helmholtz", title="Kelvin–Helmholtz instability (VoF, SPH, coupled)",
        setup=("The seed's Kelvin–Helmholtz case: periodic `x in [0, L]`, `y in [-L, L]`, "
               "two shear layers at `y = ±L/2`, Re = 1e4, Ma = 0.1, the seeded mode "
               f"`k = 2π/L`, density ratio {args.density_ratio:g}; VoF only (cells of "
               f"`{args.cell_over_dx} dx`), SPH only, and coupled (SPH band "
               f"`y in L/2 ± {args.band_half_width:g} L`"
               + (" (the seed's)" if args.band_half_width == 0.25 else
                  " (the seed's is ± 0.25 L, narrower than the roll-up: docs/method/coupling.md)")
               + f", VoF cells of `{args.cell_over_dx} dx` elsewhere), "
               f"`dx = L/{args.resolution}`, to `t = {args.t_end:g}`, from the "
               + ("seed's initial field." if args.initial == "seed" else
                  "seed's initial field projected onto divergence-free fields (the "
                  "reference's initial state).")),
        command=("python workflows/kelvin_helmholtz.py --out results/validate/kelvin_helmholtz "
                 f"--resolution {args.resolution} --cell-over-dx {args.cell_over_dx} "
                 f"--initial {args.initial} --band-half-width {args.band_half_width:g} --page"),
        reference=(f"The same initial-value problem in the incompressible limit, solved by "
                   f"{meta['solver']} at {meta['resolution']} (largest relative difference "
                   f"in `M(t)` from the coarser resolution: {diffs}); growth fit on "
                   f"`t in [0.4, 1.2]`: {ref.growth_rate:.4f} (Rayleigh's inviscid bound "
                   f"3.5327). `{meta['command']}` makes it; "
                   "`hybrid/diagnostics/data/kh_reference.csv` holds it."),
        tolerance=(f"Growth fit within {100 * GROWTH_TOLERANCE:g} % of the reference's; the "
                   "error of `M(t)` (RMS of `M - M_ref` over `t in [0.5, t_end]` / max "
                   "`M_ref`) is reported per interface. At Ma = 0.1 about 1.2 % of it is "
                   "compressibility (VoF at Ma = 0.1 against 0.05, extrapolated as Ma²)."),
        tests=("tests/diagnostics/test_kh_reference.py",
               "tests/coupling/test_coupled.py::"
               "test_coupled_kh_conserves_each_fluid_through_the_roll_up"))
    checks, table = [], []
    for mode, r in results.items():
        s = r.summary
        gr = s.get("growth_rate", float("nan"))
        checks.append(Check(f"{mode}: growth fit", gr, "within", GROWTH_TOLERANCE,
                            reference=ref.growth_rate, fmt=".4f"))
        table.append({"run": mode, "error upper": _pct(s.get("M_error_upper")),
                      "error lower": _pct(s.get("M_error_lower")),
                      "growth": f"{gr:.4f}", "steps": s["steps"],
                      "wall s": f"{s['wall_s']:.0f}", "stable": s["stable"]})
        if mode == "coupled":
            drift = max(abs(v) for v in s["mass_drift"].values())
            checks.append(Check("coupled: mass drift per fluid", drift, "<=", 1e-12, fmt=".1e"))
    if {"coupled", "sph"} <= set(results) and "M_error_upper" in results["sph"].summary:
        # the coupling must not cost accuracy where the SPH is: the upper interface
        checks.append(Check("coupled upper interface: error over SPH-only's",
                            results["coupled"].summary["M_error_upper"]
                            / results["sph"].summary["M_error_upper"], "<=", 1.2,
                            fmt=".2f"))
    out = Path(args.out)
    write_page(case, checks, table,
               [out / "fig3_mode_amplitude.png", out / "fig2_fluid_distribution.png"],
               results="The upper interface of the coupled run lies in the SPH band, the "
                       "lower one in the VoF.",
               wall_s=sum(r.summary["wall_s"] for r in results.values()))


# ---------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    try:
        results = load_runs(args) if args.from_runs else run_modes(args)
    except ConfigError as exc:
        print(f"kelvin_helmholtz: error: {exc}", file=sys.stderr)
        return 2
    figures_and_report(args, results)
    if args.page:
        write_validation_page(args, results)
    return 0 if all(r.summary["stable"] for r in results.values()) else 1


if __name__ == "__main__":
    sys.exit(main())

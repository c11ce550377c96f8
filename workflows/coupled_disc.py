"""A stream through an SPH disc: particle count and spacing at a curved coupled interface.

The set-up of ``tests/coupling/test_stepper.py::test_curved_interface_with_a_crossing_flow``
(a curved interface with a flow crossing it): an SPH disc whose boundary is a regular
polygon of ``3 dx`` facets, in a uniform stream ``U`` given by an analytic outer flow,
``dx = 1/40``. Particles enter through the upstream half and leave
through the downstream one; 2,000 steps are three flow-through times.

Per step it records the fluid particle count, the SPH mass, the smallest distance
between two particles (all of them, and those of at least half the nominal mass), the
particles heavier than nominal, and the creations and merges. Writes ``disc.csv``
(every step of every disc), ``disc.md`` (the table of docs/validation/coupled_disc.md) and
``disc.png`` (count and smallest distance against step, one colour per disc).

Usage::

    python workflows/coupled_disc.py --out results/coupled_disc            # 16, 21, 32-gon
    python workflows/coupled_disc.py --facets 16 --steps 400 --no-merge    # the rule off
"""

from __future__ import annotations

# ---------------------------------------------------------------- parameters
import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

DX = 1.0 / 40
U = 1.0


def parse(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="results/coupled_disc")
    p.add_argument("--facets", type=int, nargs="+", default=[16, 21, 32],
                   help="polygon sizes (r = 7.7, 10.1, 15.3 dx for 16, 21, 32)")
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--no-merge", action="store_true",
                   help="switch the merge of close pairs off (what the other rules give)")
    return p.parse_args(argv)


# ---------------------------------------------------------------- one disc
def run_disc(nf: int, steps: int, merge: bool) -> dict[str, np.ndarray | dict]:
    from tqdm import tqdm

    from hybrid.coupling.outer import uniform_outer
    from hybrid.coupling.stepper import min_spacing
    from hybrid.coupling.testbed import disc_segments, field_stepper
    from hybrid.scene import (Disc, Domain, Fluid, Initial, Regions, Resolution, Scene,
                              Time)
    from hybrid.sph.particles import FLUID

    c, radius, r, n_in, t, facet = disc_segments(nf, DX)
    scene = Scene(name="coupled-disc", domain=Domain((0.0, 0.0), (1.0, 1.0), (True, True)),
                  fluids=(Fluid("water", 1.0, 10.0, 7.0, 0.01),),
                  initial=Initial("water", lambda x: np.tile([U, 0.0], (len(x), 1))),
                  regions=Regions(sph=Disc(tuple(c), radius)), resolution=Resolution(dx=DX),
                  time=Time(t_end=10.0))
    st = field_stepper(scene, uniform_outer(0.0, (U, 0.0), (1.0,), m0=np.array([1.0])),
                       r, n_in, t, facet, merge_close_pairs=merge)
    m0 = DX * DX
    rec = {k: np.zeros(steps) for k in ("count", "mass", "spacing", "spacing_full", "heavy")}
    t0 = time.perf_counter()
    for k in tqdm(range(steps), desc=f"{nf}-gon", unit="step", disable=not sys.stderr.isatty()):
        st.advance(st.stable_dt())
        P = st.sph.particles
        fl = P.kind[: P.n] == FLUID
        x, m = P.x[: P.n][fl], P.m[: P.n][fl]
        rec["count"][k] = len(x)
        rec["mass"][k] = m.sum()
        rec["spacing"][k] = min_spacing(x) / DX
        rec["spacing_full"][k] = min_spacing(x[m >= 0.5 * m0]) / DX
        rec["heavy"][k] = np.count_nonzero(m > 1.01 * m0)
    rec["info"] = {"facets": nf, "radius_dx": radius / DX, "wall_s": time.perf_counter() - t0,
                   "created": st.stats["created"], "removed": st.stats["removed"],
                   "merged_close": st.stats["merged_close"],
                   "pending_m0": float(st.exchange.pending.sum() / m0)}
    return rec


# ---------------------------------------------------------------- outputs
def table(runs: list[dict], steps: int) -> str:
    a, b = slice(steps * 7 // 20, steps * 27 // 40), slice(steps * 27 // 40, steps)
    lines = ["| facets | r / dx | count, halves of the steady part | SPH mass, halves | "
             "smallest distance, all (dx) | smallest, m >= m0/2 (dx) | steps below 0.5 dx | "
             "created | close pairs merged | wall s |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for rec in runs:
        i = rec["info"]
        ca, cb = rec["count"][a].mean(), rec["count"][b].mean()
        ma, mb = rec["mass"][a].mean(), rec["mass"][b].mean()
        lines.append(f"| {i['facets']} | {i['radius_dx']:.1f} | {ca:.1f} -> {cb:.1f} "
                     f"({cb / ca - 1:+.2%}) | {mb / ma - 1:+.3%} | {rec['spacing'].min():.3f} | "
                     f"{rec['spacing_full'].min():.3f} | "
                     f"{np.mean(rec['spacing_full'] < 0.5):.0%} | {i['created']} | "
                     f"{i['merged_close']} | {i['wall_s']:.0f} |")
    return "\n".join(lines) + "\n"


def figure(runs: list[dict], path: Path, merge: bool) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for rec in runs:
        i = rec["info"]
        label = f"{i['facets']}-gon, r = {i['radius_dx']:.1f} dx"
        steps = np.arange(1, len(rec["count"]) + 1)
        ax1.plot(steps, rec["count"] / rec["count"][len(steps) * 7 // 20:].mean(), lw=1,
                 label=label)
        ax2.plot(steps, rec["spacing"], lw=0.8, label=label)
    ax1.axhspan(0.99, 1.01, color="0.9", zorder=0, label="±1 % (issue)")
    ax1.set_ylabel("particle count / steady mean")
    ax1.legend(fontsize=8)
    ax2.axhline(0.5, color="k", ls="--", lw=1, label="0.5 dx (issue)")
    ax2.set_ylabel("smallest distance between particles / dx")
    ax2.set_xlabel("step")
    ax2.set_ylim(0, 1.0)
    ax2.legend(fontsize=8)
    fig.suptitle("Uniform stream through an SPH disc (curved coupled interface)"
                 + ("" if merge else ", merge of close pairs off"))
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    runs = [run_disc(nf, args.steps, not args.no_merge) for nf in args.facets]
    with open(out / "disc.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["facets", "step", "count", "mass", "spacing", "spacing_full", "heavy"])
        for rec in runs:
            for k in range(args.steps):
                w.writerow([rec["info"]["facets"], k + 1, int(rec["count"][k]), rec["mass"][k],
                            rec["spacing"][k], rec["spacing_full"][k], int(rec["heavy"][k])])
    text = table(runs, args.steps)
    (out / "disc.md").write_text(text)
    figure(runs, out / "disc.png", not args.no_merge)
    print(text)
    print(f"wrote {out / 'disc.png'}, {out / 'disc.csv'}, {out / 'disc.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Command line: ``hybrid list | run | bench | report``.

Errors print one line without a traceback (``--debug`` shows it) and exit with code 2
for bad input, 1 for a numerical failure.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Sequence

from hybrid import __version__
from hybrid.errors import ConfigError, SolverFailure


def _parse_sets(scene_name: str, items: Sequence[str]) -> dict[str, Any]:
    from hybrid.scenes import parse_value

    values: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: expected key=value")
        key, text = item.split("=", 1)
        values[key.strip()] = parse_value(scene_name, key.strip(), text.strip())
    return values


def cmd_list(args: argparse.Namespace) -> int:
    from hybrid.scenes import SCENES, describe, parameters

    width = max((len(n) for n in SCENES), default=0)
    for name in sorted(SCENES):
        keys = ", ".join(f"{k}={p.default!r}" for k, p in parameters(name).items())
        print(f"{name:<{width}}  {describe(name)}")
        if args.verbose:
            print(f"{'':<{width}}    --set keys: {keys}")
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    from hybrid.run import run
    from hybrid.scenes import load_file, make, resolve

    if args.resume:
        from hybrid.io.checkpoint import read_meta

        if args.scene or args.set:
            raise ConfigError("--resume DIR takes the scene and its parameters from the "
                              "checkpoint: give no SCENE or --set")
        meta = read_meta(Path(args.resume))
        if meta.get("scene_file"):
            load_file(meta["scene_file"])
        scene = make(meta["scene"], meta["params"])
        out = Path(args.resume)
    else:
        if not args.scene:
            raise ConfigError("run: name a scene (hybrid list shows them), a scene file "
                              "case.py, or --resume DIR")
        name = resolve(args.scene)
        overrides = _parse_sets(name, args.set or [])
        scene = make(name, overrides)
        out = Path(args.out) if args.out else Path("results") / f"{name}-{scene.hash()}"
    result = run(scene, out=out, quiet=args.quiet, checkpoint_every=args.checkpoint_every,
                 resume=bool(args.resume))
    s = result.summary
    if _rank() == 0:
        print(f"{scene.name} [{s['mode']}]: {s['steps']} steps to t={s['t_end']:.4g} in "
              f"{s['wall_s']:.1f} s; results in {out}")
    if not s["stable"]:
        print(f"hybrid: run failed: {s['failure']}", file=sys.stderr)
        return 1
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from hybrid.bench import run_bench

    comm = None
    if args.what in ("sph", "coupled"):
        from mpi4py import MPI

        comm = MPI.COMM_WORLD
    result = run_bench(args.what, args.n, args.steps, case=args.case, comm=comm,
                       band_half_width=args.band_half_width)
    if _rank() == 0:
        if args.json:
            print(json.dumps(result))
        else:
            for k, v in result.items():
                print(f"{k:>28}: {v}")
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    path = Path(args.dir) / "summary.json"
    if not path.exists():
        raise ConfigError(f"report: {path} does not exist")
    data = json.loads(path.read_text())
    for k, v in data.items():
        print(f"{k:>20}: {json.dumps(v)}")
    return 0


def _rank() -> int:
    try:
        from mpi4py import MPI

        return MPI.COMM_WORLD.rank
    except ImportError:  # pragma: no cover
        return 0


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="hybrid", description="Coupled SPH / VoF solver")
    p.add_argument("--version", action="version", version=f"hybrid {__version__}")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = p.add_subparsers(dest="command", required=True)
    q = sub.add_parser("list", help="named scenes")
    q.add_argument("-v", "--verbose", action="store_true", help="show --set keys")
    q.set_defaults(func=cmd_list)
    q = sub.add_parser("run", help="run a named scene or a scene file")
    q.add_argument("scene", nargs="?",
                   help="a name of `hybrid list`, or a Python file with an @scene function "
                        "(case.py, or case.py:name when it has several)")
    q.add_argument("--set", action="append", metavar="KEY=VALUE", help="scene parameter")
    q.add_argument("--checkpoint-every", type=int, default=None, metavar="N",
                   help="write the full state every N steps (DIR/checkpoint)")
    q.add_argument("--resume", metavar="DIR", help="continue the run in DIR from its checkpoint")
    q.add_argument("--out", help="results folder (default results/SCENE-HASH)")
    q.add_argument("--quiet", action="store_true", help="no progress bar")
    q.set_defaults(func=cmd_run)
    q = sub.add_parser("bench", help="performance benchmarks")
    q.add_argument("what", choices=["sph", "vof", "coupled", "skip", "scaling"],
                   help="scaling: SPH KH on 1 and 2 ranks (runs mpirun itself)")
    q.add_argument("-n", type=int, default=None,
                   help="particles (sph, skip, scaling), cells per side (vof), L/dx (coupled)")
    q.add_argument("--case", choices=["tg", "kh"], default=None,
                   help="sph: Taylor-Green box (default) or the Kelvin-Helmholtz box")
    q.add_argument("--steps", type=int, default=None)
    q.add_argument("--band-half-width", type=float, default=None, metavar="W",
                   help="coupled: the KH run's SPH band y in L/2 ± W L (default the seed's 0.25)")
    q.add_argument("--json", action="store_true", help="one JSON object on stdout")
    q.set_defaults(func=cmd_bench)
    q = sub.add_parser("report", help="print a results folder's summary")
    q.add_argument("dir")
    q.set_defaults(func=cmd_report)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    from hybrid.runtime import configure

    configure()  # before any command imports dolfinx, PETSc or starts Numba's threads
    args = parser().parse_args(argv)
    try:
        return int(args.func(args))
    except ConfigError as exc:
        if args.debug:
            raise
        print(f"hybrid: error: {exc}", file=sys.stderr)
        return 2
    except SolverFailure as exc:
        if args.debug:
            raise
        print(f"hybrid: run failed: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

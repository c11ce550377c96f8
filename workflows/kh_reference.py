"""The incompressible reference of the seed's Kelvin–Helmholtz case, solved with Dedalus.

The same initial-value problem as ``hybrid/scenes/kelvin_helmholtz.py`` in the
incompressible limit at density ratio 1: the periodic box ``x in [0, L)``,
``y in [-L, L)``, the scene's initial velocity projected onto divergence-free fields
(``u0 - grad phi`` with ``lap phi = div u0``), and

.. math::

    \\partial_t \\vec u + \\vec u\\cdot\\nabla\\vec u = -\\nabla p + \\nu \\nabla^2 \\vec u,
    \\qquad \\nabla\\cdot\\vec u = 0, \\qquad \\nu = 2 U L / Re ,

solved pseudo-spectrally (Fourier x Fourier, 3/2 dealiasing, RK443 with a fixed step)
by Dedalus 3 (Burns et al. 2020, Phys. Rev. Research 2, 023068). The mode amplitude
``M(t)`` of each interface (McNally et al. 2012; :mod:`hybrid.diagnostics.kh_mode`) is
evaluated exactly from the spectral solution: the ``k = 2 pi / L`` Fourier coefficient
in ``x`` of ``v`` is integrated against ``exp(-k |y - y0|)`` term by term of its Fourier
series in ``y``.

Two resolutions are run; the shipped table is the finer one, with the coarser one's
largest relative difference recorded beside it. Dedalus is not needed by the package
or its tests: ``make reference`` installs it into ``.venv-reference`` and runs this
script, which writes ``hybrid/diagnostics/data/kh_reference.csv`` and ``.json``.

Usage::

    make reference                                      # both resolutions, ~1 h
    .venv-reference/bin/python workflows/kh_reference.py --nx 128 192 --out DIR
"""

from __future__ import annotations

# ---------------------------------------------------------------- parameters
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hybrid.scenes.kelvin_helmholtz import (A_SEED, A_SHEAR, L, S_SEED, U,  # noqa: E402
                                            kh_velocity)

DEFAULT_OUT = ROOT / "hybrid" / "diagnostics" / "data"


def parse(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--nx", type=int, nargs="+", default=[128, 192],
                   help="Fourier modes along L (y gets twice as many); the last is shipped")
    p.add_argument("--re", type=float, default=1e4)
    p.add_argument("--t-end", type=float, default=4.0)
    p.add_argument("--dt", type=float, default=1.25e-3, help="fixed RK443 step")
    p.add_argument("--every", type=float, default=0.01, help="interval of the M(t) table")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT)
    p.add_argument("--tables", type=Path, nargs="+",
                   help="combine earlier single-resolution outputs (folders written by "
                        "--nx N --out DIR) instead of solving; coarsest first")
    return p.parse_args(argv)


def load_run(folder: Path) -> dict:
    """A single-resolution result written earlier by this script."""
    meta = json.loads((folder / "kh_reference.json").read_text())
    nx, ny = (int(v) for v in meta["resolution"].split("x"))
    table = np.loadtxt(folder / "kh_reference.csv", delimiter=",", skiprows=1)
    return {"nx": nx, "ny": ny, "dt": meta["dt"], "nu": meta["parameters"]["nu"],
            "table": table, "div0": meta["max_div_initial"],
            "wall_s": meta["wall_s"][meta["resolution"]]}


# ---------------------------------------------------------------- diagnostics
def mode_integrals(v: np.ndarray, y0: float) -> float:
    """``M`` of the interface at ``y0`` from grid values ``v[ix, iy]`` of ``v_y``.

    ``s + i c`` needs ``int int v e^{-ikx} e(y) dx dy`` over the half domain holding
    ``y0``; the ``x`` integral is the FFT coefficient at ``k`` (exact for a band-limited
    field), the ``y`` integral is done mode by mode of the FFT in ``y`` with the
    closed form of ``int exp((+-k + i q) y) dy`` on each side of ``y0``.
    """
    nx, ny = v.shape
    k = 2.0 * np.pi / L
    vk = np.fft.fft(v, axis=0)[1] / nx * L            # int v e^{-ikx} dx, per grid row y
    Ly = 2.0 * L
    coef = np.fft.fft(vk) / ny                          # vk(y) = sum_q coef_q e^{i q (y+L)}
    q = 2.0 * np.pi * np.fft.fftfreq(ny, d=Ly / ny)
    lo, hi = (y0 - 0.5 * L, y0 + 0.5 * L)

    def prim(a: complex, y: float) -> np.ndarray:
        return np.exp(a * y) / a

    total = 0.0 + 0.0j
    # below y0: e = exp(k (y - y0)); above: exp(-k (y - y0)); basis e^{i q (y + L)}
    for sgn, (ya, yb) in ((+1, (lo, y0)), (-1, (y0, hi))):
        a = sgn * k + 1j * q
        w = np.exp(-sgn * k * y0 + 1j * q * L) * (prim(a, yb) - prim(a, ya))
        total += np.sum(coef * w)
    d = L * 2.0 * (1.0 - np.exp(-0.5 * k * L)) / k
    # total = int int v e^{-ikx} e dy dx = c - i s
    return float(2.0 * abs(total) / d)


def growth_fit(t: np.ndarray, M: np.ndarray, t0: float = 0.4, t1: float = 1.2) -> float:
    sel = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
    return float(np.polyfit(t[sel], np.log(M[sel]), 1)[0])


# ---------------------------------------------------------------- solver
def solve(nx: int, re: float, t_end: float, dt: float, every: float) -> dict:
    import dedalus.public as d3

    ny = 2 * nx
    nu = 2.0 * U * L / re
    coords = d3.CartesianCoordinates("x", "y")
    dist = d3.Distributor(coords, dtype=np.float64)
    xb = d3.RealFourier(coords["x"], size=nx, bounds=(0.0, L), dealias=3 / 2)
    yb = d3.RealFourier(coords["y"], size=ny, bounds=(-L, L), dealias=3 / 2)
    x, y = dist.local_grids(xb, yb)
    X = np.broadcast_to(x, (nx, ny)).ravel()
    Y = np.broadcast_to(y, (nx, ny)).ravel()

    # the scene's initial velocity, projected: u = u0 - grad phi, lap phi = div u0
    u0 = dist.VectorField(coords, name="u0", bases=(xb, yb))
    vel = kh_velocity(np.column_stack([X, Y]))
    u0["g"][0] = vel[:, 0].reshape(nx, ny)
    u0["g"][1] = vel[:, 1].reshape(nx, ny)
    phi = dist.Field(name="phi", bases=(xb, yb))
    tau_phi = dist.Field(name="tau_phi")
    proj = d3.LBVP([phi, tau_phi], namespace={"phi": phi, "tau_phi": tau_phi, "u0": u0,
                                                "lap": d3.lap, "div": d3.div,
                                                "integ": d3.integ})
    proj.add_equation("lap(phi) + tau_phi = div(u0)")
    proj.add_equation("integ(phi) = 0")
    proj.build_solver().solve()

    u = dist.VectorField(coords, name="u", bases=(xb, yb))
    p = dist.Field(name="p", bases=(xb, yb))
    tau_p = dist.Field(name="tau_p")
    proj_u = (u0 - d3.grad(phi)).evaluate()
    proj_u.change_scales(1)
    u["g"] = proj_u["g"]
    ns = {"u": u, "p": p, "tau_p": tau_p, "nu": nu, "grad": d3.grad, "lap": d3.lap,
          "div": d3.div, "integ": d3.integ, "dt": d3.dt}
    problem = d3.IVP([u, p, tau_p], namespace=ns)
    problem.add_equation("dt(u) + grad(p) - nu*lap(u) = - u@grad(u)")
    problem.add_equation("div(u) + tau_p = 0")
    problem.add_equation("integ(p) = 0")
    solver = problem.build_solver(d3.RK443)
    solver.stop_sim_time = t_end + 0.5 * dt

    per = int(round(every / dt))
    if abs(per * dt - every) > 1e-12:
        raise SystemExit(f"--every {every} is not a multiple of --dt {dt}")
    rows = []

    def record() -> None:
        u.change_scales(1)
        v = np.asarray(u["g"][1])
        rows.append((solver.sim_time, mode_integrals(v, 0.5 * L), mode_integrals(v, -0.5 * L)))

    div0 = float(np.max(np.abs(d3.div(u).evaluate()["g"])))
    record()
    start = time.perf_counter()
    steps = int(round(t_end / dt))
    for n in range(1, steps + 1):
        solver.step(dt)
        if n % per == 0:
            record()
        if n % (20 * per) == 0:
            print(f"[ref {nx}x{ny}] t = {solver.sim_time:.2f}  M_upper = {rows[-1][1]:.5f}"
                  f"  {time.perf_counter() - start:.0f} s", flush=True)
    table = np.array(rows)
    table[:, 0] = np.round(table[:, 0] / every) * every
    return {"nx": nx, "ny": ny, "dt": dt, "nu": nu, "table": table, "div0": div0,
            "wall_s": time.perf_counter() - start}


# ---------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    import dedalus

    if args.tables:
        runs = [load_run(f) for f in args.tables]
    else:
        runs = [solve(n, args.re, args.t_end, args.dt, args.every) for n in args.nx]
    if any(r["table"].shape != runs[-1]["table"].shape for r in runs):
        raise SystemExit("the resolutions' tables do not share their times")
    best = runs[-1]
    t, Mu, Ml = best["table"].T
    diffs = {}
    for r in runs[:-1]:
        d = np.max(np.abs(r["table"][:, 1] - Mu) / Mu)
        diffs[f"{r['nx']}x{r['ny']}"] = float(d)
    args.out.mkdir(parents=True, exist_ok=True)
    np.savetxt(args.out / "kh_reference.csv", best["table"], delimiter=",",
               header="t,M_upper,M_lower", comments="", fmt="%.4f,%.10e,%.10e")
    meta = {
        "what": "M(t) of the seed's Kelvin-Helmholtz case, incompressible limit, density "
                "ratio 1, initial velocity projected onto divergence-free fields",
        "solver": f"Dedalus {dedalus.__version__}, RealFourier x RealFourier, dealias 3/2, "
                  f"RK443, fixed dt",
        "command": "make reference (workflows/kh_reference.py --nx "
                   + " ".join(str(r["nx"]) for r in runs) + ")",
        "parameters": {"L": L, "U": U, "a": A_SHEAR, "A": A_SEED, "s": S_SEED, "re": args.re,
                       "nu": best["nu"], "density_ratio": 1.0},
        "resolution": f"{best['nx']}x{best['ny']}", "dt": best["dt"],
        "growth_rate": growth_fit(t, 0.5 * (Mu + Ml)),
        "M0": float(Mu[0]),
        "max_rel_diff_coarser": diffs,
        "max_div_initial": best["div0"],
        "wall_s": {f"{r['nx']}x{r['ny']}": r["wall_s"] for r in runs},
    }
    (args.out / "kh_reference.json").write_text(json.dumps(meta, indent=2) + "\n")
    print(json.dumps(meta, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Validation runs: each case runs, compares with its reference and writes its page.

One function per case; each measures with the sizes of its slow test (``make validate``)
or, with ``--quick``, with smaller sizes named on the page, and writes
``docs/validation/<case>.md`` and its figure through :mod:`hybrid.io.validation_page`.
No number on a page is typed in: every one comes from the run that wrote it.

Usage::

    python workflows/validate.py                      # every case (make validate)
    python workflows/validate.py taylor_green zalesak # some cases
    python workflows/validate.py --quick coupled_disc # smaller sizes, said on the page
    python workflows/validate.py --list

The Kelvin–Helmholtz page is written by ``workflows/kelvin_helmholtz.py``; here it is
only described (``--pending kelvin_helmholtz`` writes its placeholder).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

from hybrid.io.validation_page import DEFAULT_DIR, Case, Check, write_page, write_pending

CASES: dict[str, Callable[[argparse.Namespace], Any]] = {}
DESCRIPTIONS: dict[str, Case] = {}


def case(desc: Case) -> Callable:
    def deco(fn: Callable) -> Callable:
        CASES[desc.name] = fn
        DESCRIPTIONS[desc.name] = desc
        return fn
    return deco


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _run(scene_name: str, params: dict[str, Any]):
    from hybrid.run import run
    from hybrid.scenes import make

    return run(make(scene_name, params), out=None, quiet=True)


def _sizes(args: argparse.Namespace, full: tuple, quick: tuple) -> tuple:
    return quick if args.quick else full


def _sizes_note(args: argparse.Namespace, full: tuple, name: str = "sizes") -> str:
    if not args.quick:
        return ""
    return (f"\n\nThis page was generated with `--quick` (smaller {name} than the slow "
            f"test's {', '.join(map(str, full))}); `make validate` regenerates it at "
            "those.")


def _quick_note(args: argparse.Namespace) -> str:
    return "smaller sizes than the slow test; `make validate` runs those" if args.quick else ""


def _cmd(name: str, args: argparse.Namespace) -> str:
    return f"python workflows/validate.py {'--quick ' if args.quick else ''}{name}"


# ---------------------------------------------------------------- SPH
TG_FULL, TG_QUICK = (25, 50, 100), (25, 50)
TG_RATE = 8.0 * math.pi**2 / 100.0


@case(Case(
    name="taylor_green", title="Taylor–Green vortex (SPH, Re = 100)",
    setup=("Periodic unit square, one fluid, `u = U (sin 2πx cos 2πy, -cos 2πx sin 2πy)`, "
           "Re = 100, Ma = 0.1, quintic kernel with `H = 3 dx`, `N x N` particles on the "
           "lattice, to t = 1 (`hybrid run taylor_green --set nx=N`). Measured: the "
           "least-squares slope of `ln max|u|` against `t` (decay rate), the same slope of "
           "the Taylor–Green mode amplitude fitted over all particles, the relative L1 "
           "error of `|u|` at t = 1, and the mass per fluid."),
    command="python workflows/validate.py taylor_green",
    reference=("The viscous Taylor–Green solution decays as `exp(-8 π² t / Re)`: rate "
               "`8 π² / Re = 0.789568` (Taylor & Green, Proc. R. Soc. Lond. A 158 (1937) "
               "499)."),
    tolerance=("Decay-rate error at most 2 % at 50 x 50 and 1 % at 100 x 100, L1 velocity "
               "error at most 3 % at 50 x 50, both errors smaller at 100 x 100 than at 25 x 25; "
               "particle masses never change (relative mass change at most 1e-14)."),
    tests=("tests/sph/test_validation.py::test_taylor_green_50",
           "tests/sph/test_validation.py::test_taylor_green_100_and_convergence")))
def taylor_green(args: argparse.Namespace):
    desc = DESCRIPTIONS["taylor_green"]
    rows, series, t0 = [], {}, time.perf_counter()
    sizes = _sizes(args, TG_FULL, TG_QUICK)
    for n in sizes:
        res = _run("taylor_green", {"nx": n})
        s = res.summary
        series[n] = res.series
        rows.append({"N x N": f"{n} x {n}", "particles": s["n_particles"], "steps": s["steps"],
                     "decay rate": s["decay_rate"], "decay-rate error": s["decay_rate_error"],
                     "mode-rate error": s.get("decay_rate_mode_error"),
                     "L1 velocity error": s["l1_velocity_error"],
                     "mass change": max(s["mass"]["relative_error"].values()),
                     "wall s": s["wall_s"]})
    by = {int(r["N x N"].split()[0]): r for r in rows}
    checks = [Check("decay-rate error, 50 x 50", by[50]["decay-rate error"], "<=", 0.02),
              Check("L1 velocity error, 50 x 50", by[50]["L1 velocity error"], "<=", 0.03),
              Check("relative mass change, largest", max(r["mass change"] for r in rows),
                    "<=", 1e-14)]
    if 100 in by:
        checks += [
            Check("decay-rate error, 100 x 100", by[100]["decay-rate error"], "<=", 0.01),
            Check("decay-rate error 100 x 100 / 25 x 25",
                  by[100]["decay-rate error"] / by[25]["decay-rate error"], "<", 1.0),
            Check("L1 error 100 x 100 / 25 x 25",
                  by[100]["L1 velocity error"] / by[25]["L1 velocity error"], "<", 1.0)]
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for n, ser in series.items():
        t, u = np.asarray(ser["t"]), np.asarray(ser["umax"])
        a1.plot(t, u / u[0], label=f"{n} x {n}")
    tt = np.linspace(0, 1, 50)
    a1.plot(tt, np.exp(-TG_RATE * tt), "k--", lw=1, label="exp(-8π² t / Re)")
    a1.set_yscale("log")
    a1.set(xlabel="t", ylabel="max|u| / max|u|(0)")
    a1.legend(fontsize=8)
    ns = np.array(list(by))
    a2.loglog(ns, [by[n]["decay-rate error"] for n in ns], "o-", label="decay-rate error")
    a2.loglog(ns, [by[n]["L1 velocity error"] for n in ns], "s-", label="L1 velocity error")
    a2.set(xlabel="N", ylabel="relative error")
    a2.legend(fontsize=8)
    fig.tight_layout()
    desc = dataclasses.replace(desc, **{"command": _cmd("taylor_green", args),
                   "setup": desc.setup + _sizes_note(args, TG_FULL)})
    return write_page(desc, checks, rows, [fig], wall_s=time.perf_counter() - t0,
                      index_note=_quick_note(args), out_dir=args.out)


HS_FULL, HS_QUICK = ((20, 1.0), (40, 3.0)), ((20, 1.0),)


@case(Case(
    name="hydrostatic", title="Hydrostatic column (SPH, walls and gravity)",
    setup=("Closed tank `[0, 0.5] x [0, 1]` of water (`rho0 = 1000`, `c = 10 sqrt(g H)`, "
           "`gamma = 7`, `mu = 1`), gravity `-9.81 e_y`, Adami dummy walls on the four sides "
           "(3 layers), initial density from the hydrostatic pressure by the EOS "
           "(`hybrid run hydrostatic --set nx=N --set t_end=T`). Measured: "
           "`max |p - rho0 g (H - y)| / (rho0 g H)` over the fluid particles at the end, "
           "the smallest particle–wall distance, and whether a particle left the tank. The "
           "tank is closed at the top: this checks the balance of the pressure gradient "
           "with gravity at the walls, not a free surface."),
    command="python workflows/validate.py hydrostatic",
    reference="Hydrostatics: `p = rho0 g (H - y)`.",
    tolerance="Pressure error at most 2 % at every size; no particle leaves the tank.",
    tests=("tests/sph/test_validation.py::test_hydrostatic_column",
           "tests/sph/test_validation.py::test_hydrostatic_column_long_fine")))
def hydrostatic(args: argparse.Namespace):
    desc = DESCRIPTIONS["hydrostatic"]
    rows, checks, t0, last = [], [], time.perf_counter(), None
    for nx, t_end in _sizes(args, HS_FULL, HS_QUICK):
        res = _run("hydrostatic", {"nx": nx, "t_end": t_end})
        s = res.summary
        rows.append({"nx": nx, "t_end": t_end, "particles": s["n_particles"],
                     "steps": s["steps"], "pressure error": s["pressure_error"],
                     "min wall gap / dx": s["min_wall_gap"] * nx / 0.5,
                     "left tank": s["left_tank"], "wall s": s["wall_s"]})
        checks += [Check(f"pressure error, nx = {nx}, t = {t_end:g}", s["pressure_error"],
                         "<=", 0.02),
                   Check(f"particles outside the tank, nx = {nx}", float(bool(s["left_tank"])),
                         "<=", 0.0, fmt=".0f")]
        last = (nx, res.solver)
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 4))
    from hybrid.sph.particles import FLUID

    nx, sv = last
    P = sv.particles
    fl = P.kind[: P.n] == FLUID
    y, p = P.x[: P.n][fl, 1], P.p[: P.n][fl]
    ax.plot(y, p, ".", ms=2, label=f"particles, nx = {nx}")
    yy = np.linspace(0, 1, 20)
    ax.plot(yy, 1000 * 9.81 * (1 - yy), "k--", label="rho0 g (H - y)")
    ax.set(xlabel="y", ylabel="p")
    ax.legend(fontsize=8)
    fig.tight_layout()
    desc = dataclasses.replace(desc, **{"command": _cmd("hydrostatic", args),
                   "setup": desc.setup + _sizes_note(args, HS_FULL, "runs (nx, t_end)")})
    return write_page(desc, checks, rows, [fig], wall_s=time.perf_counter() - t0,
                      index_note=_quick_note(args), out_dir=args.out)


# ---------------------------------------------------------------- VoF advection
def _vof_rows(scene: str, sizes: tuple, extra: dict | None = None):
    rows, solvers, prev = [], {}, None
    for n in sizes:
        res = _run(scene, {"n": n, **(extra or {})})
        s = res.summary
        order = math.log2(prev / s["E1"]) if prev else float("nan")
        prev = s["E1"]
        rows.append({"n": n, "cells": s["n_cells"], "steps": s["steps"], "E1": s["E1"],
                     "observed order": order, "volume error": s["volume_error"],
                     "alpha min": s["alpha_min"], "alpha max - 1": s["alpha_max"] - 1.0,
                     "clipped cells": s["clip_count"], "wall s": s["wall_s"]})
        solvers[n] = res.solver
    return rows, solvers


def _interface_figure(title: str, solvers: dict, a0: Callable | None = None):
    plt = _plt()
    fig, axes = plt.subplots(1, len(solvers), figsize=(4 * len(solvers), 4), squeeze=False)
    for ax, (n, sv) in zip(axes[0], solvers.items()):
        k = sv.fv.n_own
        ax.tricontour(sv.fv.cx[:k], sv.fv.cy[:k], sv.alpha[:k], levels=[0.5], colors="C0")
        ax.set_aspect("equal")
        ax.set(title=f"{title}, n = {n}: alpha = 0.5 at T", xlim=(0, 1), ylim=(0, 1))
        if a0 is not None:
            a0(ax)
    fig.tight_layout()
    return fig


def _circle(ax) -> None:
    th = np.linspace(0, 2 * np.pi, 200)
    ax.plot(0.5 + 0.15 * np.cos(th), 0.75 + 0.15 * np.sin(th), "k--", lw=0.8)


SV_FULL, SV_QUICK = (32, 64, 128, 256), (32, 64, 128)


@case(Case(
    name="single_vortex", title="Single vortex, reversed at T/2 (VoF advection)",
    setup=("Disc `r = 0.15` at `(0.5, 0.75)` in the unit square, the Rider–Kothe vortex "
           "`psi = sin²(πx) sin²(πy) cos(π t / T) / π`, `T = 8`, Courant 0.5, walls; "
           "structured quadrilaterals from gmsh (`hybrid run single_vortex --set n=N`); "
           "triangles with `--set cell=tri`. `E1 = sum |alpha(T) - alpha(0)| V`; volume "
           "error relative; clipped cells: bounding residuals clipped over the run."),
    command="python workflows/validate.py single_vortex",
    reference=("Rider & Kothe, J. Comput. Phys. 141 (1998) 112 (the case); the targets are "
               "isoAdvector's published errors on this case, `E1 = 8.8e-3` at 64 x 64 and "
               "`1.5e-3` at 128 x 128 quadrilaterals, `3.4e-3` on about 16,000 triangles "
               "(Roenby, Bredmose & Jasak, R. Soc. Open Sci. 3 (2016) 160405)."),
    tolerance=("`E1 <= 8.8e-3` at 64 x 64 and `<= 1.5e-3` at 128 x 128 quadrilaterals, observed "
               "order 64 -> 128 above 2; `E1 <= 3.4e-3` on 16,200 triangles (`n = 90`); "
               "volume conserved to 1e-12."),
    tests=("tests/vof_fem/test_advection.py::test_single_vortex_64_quads_error_and_order",
           "tests/vof_fem/test_advection.py::test_single_vortex_128_and_256_quads",
           "tests/vof_fem/test_advection.py::test_single_vortex_triangles_16000_cells")))
def single_vortex(args: argparse.Namespace):
    desc = DESCRIPTIONS["single_vortex"]
    t0 = time.perf_counter()
    rows, solvers = _vof_rows("single_vortex", _sizes(args, SV_FULL, SV_QUICK))
    for r in rows:
        r["cell"] = "quad"
    by = {r["n"]: r for r in rows}
    checks = [Check("E1, 64 x 64 quads", by[64]["E1"], "<=", 8.8e-3),
              Check("E1, 128 x 128 quads", by[128]["E1"], "<=", 1.5e-3),
              Check("observed order 64 -> 128", by[128]["observed order"], ">", 2.0, fmt=".3f"),
              Check("volume error, largest", max(abs(r["volume error"]) for r in rows), "<=",
                    1e-12)]
    if not args.quick:
        tri, tsol = _vof_rows("single_vortex", (90,), {"cell": "tri"})
        tri[0]["cell"] = "tri"
        rows += tri
        checks.append(Check("E1, 16,200 triangles", tri[0]["E1"], "<=", 3.4e-3))
    fig = _interface_figure("single vortex",
                            {n: solvers[n] for n in list(solvers)[-3:]}, _circle)
    desc = dataclasses.replace(desc, **{"command": _cmd("single_vortex", args),
                   "setup": desc.setup + _sizes_note(args, SV_FULL + ("90 (triangles)",))})
    return write_page(desc, checks, rows, [fig], wall_s=time.perf_counter() - t0,
                      index_note=_quick_note(args), out_dir=args.out)


ZK_FULL, ZK_QUICK = (32, 64, 128), (32, 64)


@case(Case(
    name="zalesak", title="Zalesak's slotted disc (VoF advection)",
    setup=("Disc `r = 0.15` at `(0.5, 0.75)` with a slot of width 0.05 up to `y = 0.85`, "
           "one solid-body revolution about `(0.5, 0.5)` (`T = 2π`), Courant 0.5 "
           "(`hybrid run zalesak --set n=N`, structured quadrilaterals)."),
    command="python workflows/validate.py zalesak",
    reference=("Zalesak, J. Comput. Phys. 31 (1979) 335: after one revolution the exact "
               "solution is the initial disc (`E1 = 0`)."),
    tolerance="E1 falls with every refinement; volume conserved to 1e-12.",
    tests=("tests/vof_fem/test_advection.py::test_zalesak_error_falls_with_resolution",)))
def zalesak(args: argparse.Namespace):
    desc = DESCRIPTIONS["zalesak"]
    t0 = time.perf_counter()
    rows, solvers = _vof_rows("zalesak", _sizes(args, ZK_FULL, ZK_QUICK))
    checks = [Check(f"E1 ratio {a['n']} -> {b['n']}", b["E1"] / a["E1"], "<", 1.0, fmt=".3f")
              for a, b in zip(rows, rows[1:])]
    checks.append(Check("volume error, largest", max(abs(r["volume error"]) for r in rows),
                        "<=", 1e-12))
    fig = _interface_figure("Zalesak", solvers)
    desc = dataclasses.replace(desc, **{"command": _cmd("zalesak", args),
                   "setup": desc.setup + _sizes_note(args, ZK_FULL)})
    return write_page(desc, checks, rows, [fig], wall_s=time.perf_counter() - t0,
                      index_note=_quick_note(args), out_dir=args.out)


# ---------------------------------------------------------------- coupling
PULSE_FULL, PULSE_QUICK = 72, 36


@case(Case(
    name="pressure_pulse", title="Pressure pulse through the coupled boundary (VoF → SPH → VoF)",
    setup=("The coupled Kelvin–Helmholtz strip (SPH band `y in [L/4, 3L/4]`, VoF cells of "
           "`3 dx` elsewhere, periodic), one fluid at rest (`rho0 = 1`, `c = 10`), a plane "
           "Gaussian pulse (amplitude 0.5, width 0.08) travelling up from `y = -0.2` "
           "through the SPH band (`hybrid run coupled_pulse --set resolution=R`). The "
           "reflection is the largest difference of the x-averaged pressure below `y = 0.2` "
           "between the coupled run and a VoF-only run with the same steps "
           "(`--set mode=vof --set dt=...`), relative to the incident peak. The arrival is "
           "the centroid of the positive x-averaged pressure at the end (`t = 0.08`, "
           "0.8 travelled), against the VoF-only run's: the crossing's delay or lead, "
           "apart from the VoF's own dispersion of a pulse two cells wide (which leaves "
           "both runs behind `-0.2 + c t`). The wave speed, the slope of the tracked peak "
           "over the VoF and SPH legs, is shown but not checked: the pulse changes shape "
           "where the resolution changes, which moves its peak within it."),
    command="python workflows/validate.py pressure_pulse",
    reference=("A transparent coupled boundary reflects nothing; the pulse travels at "
               "`c = 10`."),
    tolerance=("Reflected / incident below 5 % at `L/dx = 72`; arrival within 2 % of the "
               "distance travelled from the VoF-only run's."),
    tests=("tests/coupling/test_pulse.py::test_pulse_reflection_below_five_percent",)))
def pressure_pulse(args: argparse.Namespace):
    desc = DESCRIPTIONS["pressure_pulse"]
    t0 = time.perf_counter()
    res = PULSE_QUICK if args.quick else PULSE_FULL
    coupled = _run("coupled_pulse", {"resolution": res}).summary
    vof = _run("coupled_pulse", {"resolution": res, "mode": "vof",
                                 "dt": coupled["dt_max"]}).summary
    y = np.array(coupled["profile_y"])
    pc, pv = np.array(coupled["profiles"]), np.array(vof["profiles"])
    low = y < 0.2
    ratio = float(np.nanmax(np.abs(pc[:, low] - pv[:, low])) / coupled["incident_peak"])
    from hybrid.diagnostics.pressure_profile import arrival_shift
    from hybrid.scenes.coupled_pulse import C

    shift = arrival_shift(coupled, vof, C)
    rows = [{"L/dx": res, "steps": coupled["steps"], "reflected / incident": ratio,
             "centroid coupled / VoF-only": f"{coupled['y_centroid_final']:.4f} / "
                                            f"{vof['y_centroid_final']:.4f}",
             "arrival shift / distance": shift,
             "wave speed (peak)": coupled["wave_speed"], "wall s (coupled + VoF)":
             coupled["wall_s"] + vof["wall_s"]}]
    checks = [Check("reflected / incident", ratio, "<", 0.05, fmt=".3%"),
              Check("arrival shift / distance, absolute", abs(shift), "<", 0.02, fmt=".2%")]
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4))
    k = np.linspace(0, len(pc) - 1, 5).astype(int)
    for j, i in enumerate(k):
        ax.plot(y, pc[i], color=f"C{j}", label=f"coupled, sample {i}")
        ax.plot(y, pv[i], color=f"C{j}", ls="--", lw=0.8)
    ax.axvspan(0.25, 0.75, color="0.92", zorder=0, label="SPH band")
    ax.set(xlabel="y", ylabel="x-averaged p (dashed: VoF only)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    desc = dataclasses.replace(desc, **{"command": _cmd("pressure_pulse", args),
                   "setup": desc.setup + _sizes_note(args, (PULSE_FULL,), "resolution")})
    return write_page(desc, checks, rows, [fig], wall_s=time.perf_counter() - t0,
                      index_note=_quick_note(args), out_dir=args.out)


CH_FULL, CH_QUICK = (40, 2000), (20, 600)


def _channel(nx: int, steps: int, U: float = 0.5):
    from hybrid.coupling.outer import uniform_outer
    from hybrid.coupling.stepper import min_spacing
    from hybrid.coupling.testbed import field_stepper
    from hybrid.scene import Box, Domain, Fluid, Initial, Regions, Resolution, Scene, Time
    from hybrid.sph.particles import FLUID

    dx = 1.0 / nx
    scene = Scene(name="coupled-channel", domain=Domain((0.0, 0.0), (1.0, 1.0), (True, True)),
                  fluids=(Fluid("water", 1.0, 10.0, 7.0, 0.01),),
                  initial=Initial("water", lambda x: np.tile([0.0, U], (len(x), 1))),
                  regions=Regions(sph=Box((0.0, 0.25), (1.0, 0.75))),
                  resolution=Resolution(dx=dx), time=Time(t_end=10.0))
    xs = (np.arange(nx) + 0.5) * dx
    r = np.concatenate([np.column_stack([xs, np.full(nx, y)]) for y in (0.25, 0.75)])
    n = np.concatenate([np.tile([0.0, s], (nx, 1)) for s in (1.0, -1.0)])
    t = np.column_stack([n[:, 1], -n[:, 0]])
    st = field_stepper(scene, uniform_outer(0.0, (0.0, U), (1.0,), m0=np.array([1.0])), r, n, t)
    m0 = sum(st.mass().values())
    rec = {k: np.zeros(steps) for k in ("count", "spacing", "spacing_full")}
    for k in range(steps):
        st.advance(st.stable_dt())
        P = st.sph.particles
        fl = P.kind[: P.n] == FLUID
        x, m = P.x[: P.n][fl], P.m[: P.n][fl]
        rec["count"][k] = len(x)
        rec["spacing"][k] = min_spacing(x) / dx
        rec["spacing_full"][k] = min_spacing(x[m >= 0.5 * dx * dx]) / dx
    drift = abs(sum(st.mass().values()) - m0) / m0
    return st, rec, drift


@case(Case(
    name="coupled_channel", title="Uniform stream through two straight coupled boundaries",
    setup=("An SPH band `y in [0.25, 0.75]` of the periodic unit square, one fluid "
           "(`rho0 = 1`, `c = 10`, `mu = 0.01`), crossed by a uniform stream `U = 0.5` along "
           "`y`; the outer domain is the analytic stream (ghosts take its state, the mass "
           "exchange runs as in a coupled run: `hybrid.coupling.testbed.field_stepper`). "
           "Particles enter through the lower boundary and leave through the upper one. "
           "Measured per step: fluid particle count, smallest distance between particles "
           "(all, and those of at least half the nominal mass `m0`), and the mass balance "
           "SPH + pending + outer."),
    command="python workflows/validate.py coupled_channel",
    reference=("Steady through-flow: a constant particle count and mass, the lattice "
               "spacing `dx` between particles."),
    tolerance=("Mass balance to 1e-10; the two halves of the count after the start-up within "
               "1 %; particles of at least `m0/2` never closer than `0.5 dx`, the others "
               "(being created or drained) than `0.2 dx`."),
    tests=("tests/coupling/test_stepper.py::test_uniform_flow_through_straight_interfaces",)))
def coupled_channel(args: argparse.Namespace):
    desc = DESCRIPTIONS["coupled_channel"]
    t0 = time.perf_counter()
    nx, steps = CH_QUICK if args.quick else CH_FULL
    st, rec, drift = _channel(nx, steps)
    late = rec["count"][steps // 5:]
    half = len(late) // 2
    halves = late[half:].mean() / late[:half].mean() - 1.0
    rows = [{"dx": f"1/{nx}", "steps": steps, "created": st.stats["created"],
             "removed": st.stats["removed"], "count, first half": late[:half].mean(),
             "count, second half": late[half:].mean(),
             "smallest distance, m >= m0/2 (dx)": rec["spacing_full"].min(),
             "smallest distance, all (dx)": rec["spacing"].min(), "mass drift": drift}]
    checks = [Check("mass drift", drift, "<=", 1e-10),
              Check("count, second half / first half - 1", abs(halves), "<", 0.01, fmt=".3%"),
              Check("smallest distance, m >= m0/2 (dx)", rec["spacing_full"].min(), ">", 0.5,
                    fmt=".3f"),
              Check("smallest distance, all (dx)", rec["spacing"].min(), ">", 0.2, fmt=".3f")]
    plt = _plt()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    k = np.arange(1, steps + 1)
    a1.plot(k, rec["count"], lw=1)
    a1.set_ylabel("fluid particles")
    a2.plot(k, rec["spacing"], lw=0.8, label="all")
    a2.plot(k, rec["spacing_full"], lw=0.8, label="m >= m0/2")
    a2.axhline(0.5, color="k", ls="--", lw=1)
    a2.set(xlabel="step", ylabel="smallest distance / dx", ylim=(0, 1.1))
    a2.legend(fontsize=8)
    fig.tight_layout()
    desc = dataclasses.replace(desc, **{"command": _cmd("coupled_channel", args),
                   "setup": desc.setup + _sizes_note(args, (f"dx = 1/{CH_FULL[0]}, "
                                                           f"{CH_FULL[1]} steps",), "run")})
    return write_page(desc, checks, rows, [fig], wall_s=time.perf_counter() - t0,
                      index_note=_quick_note(args), out_dir=args.out)


DISC_FULL, DISC_QUICK = ((16, 21, 32), 2000), ((16,), 400)


@case(Case(
    name="coupled_disc", title="Uniform stream through an SPH disc (curved coupled boundary)",
    setup=("An SPH disc in the periodic unit square whose boundary is a regular polygon of "
           "`3 dx` facets (16-, 21- and 32-gon: `r = 7.7, 10.1, 15.3 dx`), `dx = 1/40`, one "
           "fluid (`rho0 = 1`, `c = 10`, `mu = 0.01`), in a uniform stream `U = 1` along `x` "
           "given by the analytic outer flow; 2,000 steps are three flow-through times "
           "(`python workflows/coupled_disc.py`, the set-up of the slow test). Measured per "
           "step: fluid particle count, SPH mass, the smallest distance between any two "
           "particles and between particles of at least `m0/2`."),
    command="python workflows/validate.py coupled_disc",
    reference=("Steady through-flow: a constant particle count, no two particles closer "
               "than half the lattice spacing."),
    tolerance=("Count and mass of the two halves of the steady part (steps 700–1350 "
               "against 1350–2000) within 1 %; no two particles closer than `0.5 dx` at any "
               "step."),
    tests=("tests/coupling/test_stepper.py::test_curved_interface_with_a_crossing_flow",),
    notes=("The spacing is held by a rule: two particles of one fluid near the boundary "
           "closer than `0.5 dx` merge (see [the coupling method](../method/coupling.md)); "
           "the table counts those merges.")))
def coupled_disc(args: argparse.Namespace):
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import coupled_disc as cd

    desc = DESCRIPTIONS["coupled_disc"]
    t0 = time.perf_counter()
    facets, steps = DISC_QUICK if args.quick else DISC_FULL
    runs = [cd.run_disc(nf, steps, True) for nf in facets]
    a, b = slice(steps * 7 // 20, steps * 27 // 40), slice(steps * 27 // 40, steps)
    rows, checks = [], []
    for rec in runs:
        i = rec["info"]
        ca, cb = rec["count"][a].mean(), rec["count"][b].mean()
        ma, mb = rec["mass"][a].mean(), rec["mass"][b].mean()
        rows.append({"facets": i["facets"], "r / dx": i["radius_dx"],
                     "count, halves": f"{ca:.1f} -> {cb:.1f}", "count change": cb / ca - 1,
                     "mass change": mb / ma - 1,
                     "smallest distance, all (dx)": rec["spacing"].min(),
                     "smallest, m >= m0/2 (dx)": rec["spacing_full"].min(),
                     "created": i["created"], "removed": i["removed"],
                     "close pairs merged": i["merged_close"], "wall s": i["wall_s"]})
        checks += [Check(f"{i['facets']}-gon: count change of the halves", abs(cb / ca - 1),
                         "<", 0.01, fmt=".3%"),
                   Check(f"{i['facets']}-gon: mass change of the halves", abs(mb / ma - 1),
                         "<", 0.01, fmt=".3%"),
                   Check(f"{i['facets']}-gon: smallest distance (dx)", rec["spacing"].min(),
                         ">=", 0.5 * (1 - 1e-12), fmt=".4f")]
    with tempfile.TemporaryDirectory() as tmp:
        png = Path(tmp) / "disc.png"
        cd.figure(runs, png, True)
        desc = dataclasses.replace(desc, **{"command": _cmd("coupled_disc", args),
                       "setup": desc.setup + _sizes_note(
                           args, ("16, 21, 32 facets, 2000 steps",), "run")})
        return write_page(desc, checks, rows, [png], wall_s=time.perf_counter() - t0,
                          index_note=_quick_note(args), out_dir=args.out)


# ---------------------------------------------------------------- other codes and maps
@case(Case(
    name="vs_interisofoam", title="Single vortex against OpenFOAM's interIsoFoam",
    setup=("The single vortex (see single_vortex.md) on the same `n x n` square cells and "
           "the same uniform steps for both codes: ours in the prescribed-velocity mode "
           "(exact stream-function face volumes, LVIRA), OpenFOAM's interIsoFoam (isoAdvector, "
           "`isoAlpha` reconstruction, the alpha controls and `setFlow` velocity of its "
           "reversed-vortex tutorial, frozen flow). The workflow writes the OpenFOAM case "
           "itself and runs both back to back (`workflows/vs_interisofoam.py`). OpenFOAM is "
           "an optional comparison tool (`apt-get install -y --no-install-recommends "
           "openfoam`), not a dependency."),
    command="python workflows/validate.py vs_interisofoam",
    reference=("interIsoFoam's own result on the same mesh and steps; the published "
               "isoAdvector errors are on single_vortex.md."),
    tolerance="Our `E1` at most interIsoFoam's; volume conserved to 1e-10 by both.",
    tests=("tests/workflows/test_vs_interisofoam.py::test_vs_interisofoam_quick",)))
def vs_interisofoam(args: argparse.Namespace):
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import vs_interisofoam as vs

    desc = DESCRIPTIONS["vs_interisofoam"]
    desc = dataclasses.replace(desc, **{"command": _cmd("vs_interisofoam", args)})
    if vs.find_bashrc() is None or shutil.which("interIsoFoam") is None:
        return write_pending(desc, "OpenFOAM (interIsoFoam) is not installed on the machine "
                                   "that generated this page.", args.out)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        argv = ["--out", tmp] + (["--quick"] if args.quick else [])
        if vs.main(argv) != 0:
            raise RuntimeError("workflows/vs_interisofoam.py failed")
        d = json.loads((Path(tmp) / "vs_interisofoam.json").read_text())
        rows, checks = [], []
        for k, rep in enumerate(d["repeats"]):
            o, f = rep["ours"], rep["openfoam"]
            rows.append({"repeat": k + 1, "n": d["n"], "steps": d["steps"], "E1 ours": o["E1"],
                         "E1 interIsoFoam": f["E1"], "volume error ours": o["volume_error"],
                         "volume error interIsoFoam": f["volume_error"],
                         "CPU ms/step ours": 1e3 * o["s_per_step_cpu"],
                         "CPU ms/step interIsoFoam": 1e3 * f["s_per_step_cpu"]})
        o, f = d["repeats"][0]["ours"], d["repeats"][0]["openfoam"]
        checks = [Check("E1 ours / E1 interIsoFoam", o["E1"] / f["E1"], "<=", 1.0, fmt=".3f"),
                  Check("volume error, ours", abs(o["volume_error"]), "<", 1e-10),
                  Check("volume error, interIsoFoam", abs(f["volume_error"]), "<", 1e-10)]
        return write_page(desc, checks, rows, [Path(tmp) / "vs_interisofoam.png"],
                          results="CPU times per step are from a machine shared by other jobs "
                                  "unless the provenance load says otherwise; "
                                  "docs/benchmarks.md holds the solver benchmarks.",
                          wall_s=time.perf_counter() - t0, index_note=_quick_note(args),
                          out_dir=args.out)


@case(Case(
    name="stress", title="Stability maps of the Kelvin–Helmholtz case (SPH, VoF, coupled)",
    setup=("The Kelvin–Helmholtz case per method, swept over pairs of parameters around "
           "the seed's set-up: density ratio × CFL factor, Reynolds × Mach number, particle "
           "disorder × CFL (SPH and coupled); each run ends stable or with the solver's "
           "clean failure message (`python workflows/stress.py`). A map cell shows the "
           "fraction of `t_end` reached stably."),
    command="python workflows/validate.py stress",
    reference="None: a stability survey, not a comparison with a value.",
    tolerance=("Every run ends either stable or with the solver's clean failure message "
               "(a run raising anything else stops the workflow)."),
    tests=("tests/workflows/test_workflows.py::test_stress_quick",)))
def stress(args: argparse.Namespace):
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import stress as sw

    desc = DESCRIPTIONS["stress"]
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        argv = ["--out", tmp, "--quick"]  # the slow test's maps; the full ones: stress.py
        if sw.main(argv) != 0:
            raise RuntimeError("workflows/stress.py failed")
        import csv

        rows = list(csv.DictReader(open(Path(tmp) / "stress.csv")))
        table = [{"method": r["method"], "sweep": r["sweep"],
                  "parameters": ", ".join(f"{k} = {r[k]}" for k in
                                          ("density_ratio", "re", "ma", "cfl", "disorder")
                                          if r[k]),
                  "stable": r["stable"], "t reached": float(r["t_reached"]),
                  "failure": r["failure"].replace("|", "/")[:90]} for r in rows]
        clean = [r for r in rows if r["stable"] == "True" or r["failure"]]
        n_ok = sum(r["stable"] == "True" for r in rows)
        checks = [Check("runs stable or with a clean failure message / all runs",
                        len(clean) / len(rows), ">=", 1.0, fmt=".3f")]
        figs = sorted(Path(tmp).glob("stability_*.png"))
        desc = dataclasses.replace(desc, **{"command": _cmd("stress", args),
                       "setup": desc.setup + ("\n\nThe maps of the slow test: `--quick` "
                                              "sizes, L/24, t_end = 0.2; the full maps "
                                              "(L/36, t_end = 2, and a long run) are "
                                              "`python workflows/stress.py`.")})
        return write_page(desc, checks, table, figs,
                          results=f"{n_ok} of {len(rows)} runs stable.",
                          wall_s=time.perf_counter() - t0, out_dir=args.out)


# ---------------------------------------------------------------- surface tension
SD_VOF_FULL, SD_VOF_QUICK = (16, 32), (16,)
SD_SPH_FULL, SD_SPH_QUICK = (20, 40), (20,)
#: coupled runs (resolution, density ratio, t_end); D = 38 dx is L/96, cells of 3 dx
SD_COUPLED_FULL = ((20, 1.0, 0.25), (38, 1.0, 0.25), (20, 100.0, 0.1))
SD_COUPLED_QUICK = ((20, 1.0, 0.1),)


@case(Case(
    name="static_droplet", title="Static droplet: Laplace's law and spurious currents (VoF, SPH, coupled)",
    setup=("A liquid disc of diameter `D = 0.4` at rest in a gas at the centre of the walled "
           "unit box, `sigma = 1`, liquid density 1, gas `1/ratio`, Laplace number "
           "`sigma rho D / mu^2 = 12000` (Popinet 2009), equal kinematic viscosities, speeds "
           "of sound from `hybrid.eos.sound_speeds` (1 % density variation); the liquid starts "
           "at the Laplace pressure (`hybrid run static_droplet --set mode=M --set "
           "resolution=D/dx --set density_ratio=R`). Measured: the pressure jump (mean "
           "pressure inside `r < R - 2h` minus outside `r > R + 2h`) against `sigma / R`, `R` "
           "from the liquid's volume, and the capillary number `max|u| mu / sigma` of the "
           "spurious currents, largest over the run and at the end. VoF to t = 0.5 (two "
           "capillary times `sqrt(rho D^3 / sigma)`), SPH to t = 1 (density ratio 1) and "
           "0.5 (1000, D = 20 dx: 70 000 steps); one VoF run at D = 16 cells to t = 2 "
           "shows the growing mode described on the method page. Coupled (`mode=coupled`): the "
           "droplet straddles the left side `x = 0.5` of an SPH hole in a triangle mesh of "
           "cells `3 dx` (`meshes.box_hole`), to t = 0.25 at density ratio 1 and 0.1 at 100 "
           "(1000 is refused: docs/method/coupling.md)."),
    command="python workflows/validate.py static_droplet",
    reference="Laplace's law: `p_in - p_out = sigma / R`; at equilibrium the fluid is at rest.",
    tolerance=("VoF at D = 32 cells: jump within 1 %, Ca at most 1e-6, at density ratios 1 and "
               "1000; SPH at D = 40 dx (ratio 1) and coupled at D = 38 dx (ratio 1): jump within "
               "3 %, Ca at most 1e-3."),
    tests=("tests/vof_fem/test_surface_tension.py", "tests/sph/test_surface_tension.py",
           "tests/coupling/test_capillary_coupling.py")))
def static_droplet(args: argparse.Namespace):
    desc = DESCRIPTIONS["static_droplet"]
    rows, checks, series, t0 = [], [], {}, time.perf_counter()
    runs = [("vof", d, r, 0.5) for d in _sizes(args, SD_VOF_FULL, SD_VOF_QUICK)
            for r in (1.0, 1000.0)]
    runs += [("sph", d, 1.0, 1.0) for d in _sizes(args, SD_SPH_FULL, SD_SPH_QUICK)]
    if not args.quick:  # density ratio 1000 in SPH: two capillary times at D = 20 dx
        runs += [("sph", 20, 1000.0, 0.5)]
    runs += [("coupled", d, r, t) for d, r, t in
             (SD_COUPLED_QUICK if args.quick else SD_COUPLED_FULL)]
    runs += [("vof", 16, 1.0, 2.0)]
    for mode, d, ratio, t_end in runs:
        res = _run("static_droplet", {"mode": mode, "resolution": d, "density_ratio": ratio,
                                      "t_end": t_end, "series_dt": 0.02})
        s = res.summary
        series[(mode, d, ratio, t_end)] = res.series
        rows.append({"mode": mode, "D / h": d, "density ratio": ratio, "t_end": t_end,
                     "steps": s["steps"], "jump error": s["dp_error"], "Ca max": s["ca_max"],
                     "Ca final": s["ca_final"],
                     "mass drift": max(abs(v) for v in s["mass_drift"].values()),
                     "stable": s["stable"], "wall s": s["wall_s"]})
    for r in rows:
        if r["t_end"] > 1.0:
            continue
        full = ((r["mode"] == "vof" and r["D / h"] == 32) or (r["mode"] == "sph" and r["D / h"] == 40)
                or (r["mode"] == "coupled" and r["D / h"] == 38))
        if not full and not args.quick:
            continue
        tol, ca = (0.01, 1e-6) if r["mode"] == "vof" else (0.03, 1e-3)
        tag = f'{r["mode"]}, D = {r["D / h"]}, ratio {r["density ratio"]:g}'
        checks += [Check(f"jump error, {tag}", r["jump error"], "<=", tol),
                   Check(f"Ca max, {tag}", r["Ca max"], "<=", ca)]
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    for (mode, d, ratio, t_end), ser in series.items():
        lab = f"{mode} D/h={d} ratio {ratio:g}" + (f" (to t={t_end:g})" if t_end > 1 else "")
        t = np.asarray(ser["t"])
        ls = {"vof": "-", "sph": "--", "coupled": ":"}[mode]
        a1.semilogy(t[1:], np.maximum(np.asarray(ser["ca"])[1:], 1e-16), ls, label=lab)
        a2.semilogy(t[1:], np.maximum(np.asarray(ser["dp_error"])[1:], 1e-16), ls, label=lab)
    a1.set(xlabel="t", ylabel="Ca = max|u| mu / sigma", title="spurious currents")
    a2.set(xlabel="t", ylabel="|dp - sigma/R| / (sigma/R)", title="pressure jump")
    a1.legend(fontsize=7)
    fig.tight_layout()
    desc = dataclasses.replace(desc, **{"command": _cmd("static_droplet", args),
                   "setup": desc.setup + _sizes_note(args, SD_VOF_FULL + SD_SPH_FULL)})
    return write_page(desc, checks, rows, [fig], wall_s=time.perf_counter() - t0,
                      index_note=_quick_note(args), out_dir=args.out)


#: (mode, resolution across the side, density ratio)
SQ_FULL = (("vof", 32, 1.0), ("vof", 32, 1000.0), ("sph", 20, 1.0), ("sph", 40, 1.0))
SQ_QUICK = (("vof", 16, 1.0), ("sph", 20, 1.0))
SQ_T_END, SQ_T_END_QUICK = 3.0, 1.0


@case(Case(
    name="square_droplet", title="Square droplet relaxing to a circle (VoF, SPH)",
    setup=("The static droplet's box, fluids and Laplace number 12000, but the liquid starts "
           "as a square of side 0.4 turned by 30° (on the grid lines a square has no mixed "
           "cell and stays square in the VoF), at rest and at uniform pressure (`hybrid run "
           "square_droplet --set mode=M --set resolution=N`, `N` cells or particle spacings "
           "across the side). Surface tension pulls it into a circle in about one capillary "
           "time `sqrt(rho D^3 / sigma) = 0.25`; the oscillations decay in about 0.4. "
           "Measured: the circularity (the analysis `bubble`: the perimeter of the circle of "
           "the liquid's area over the liquid's perimeter), every 0.02, to t = 3, with the "
           "perimeter of the level 1/2 of the smoothed colour for both methods (the VoF's "
           "cell fractions in the particles' place; 1.0012 on a disc's exact fractions at "
           "D = 32 cells) and, for the VoF, also the length of the circles fitted in the "
           "mixed cells, which falls short where the fits fail (dashed)."),
    command="python workflows/validate.py square_droplet",
    reference=("The circle: circularity 1 (the square's own is `sqrt(pi) / 2 = 0.886`; each "
               "perimeter estimate rounds its corners at t = 0)."),
    tolerance=("Final circularity within 0.01 of 1 (the issue's `>= 0.99`, and a perimeter "
               "that falls short, circularity above 1, counts as a miss too)."),
    tests=("tests/scenes/test_square_droplet.py",)))
def square_droplet(args: argparse.Namespace):
    desc = DESCRIPTIONS["square_droplet"]
    rows, checks, results, t0 = [], [], {}, time.perf_counter()
    t_end = SQ_T_END_QUICK if args.quick else SQ_T_END
    for mode, n, ratio in _sizes(args, SQ_FULL, SQ_QUICK):
        res = _run("square_droplet", {"mode": mode, "resolution": n, "density_ratio": ratio,
                                      "t_end": t_end, "series_dt": 0.02})
        s = res.summary
        results[(mode, n, ratio)] = res
        c = np.asarray(res.series["circularity_contour"])
        t = np.asarray(res.series["t"])
        rows.append({"mode": mode, "N": n, "density ratio": ratio, "steps": s["steps"],
                     "circularity t=0": float(c[0]),
                     "circularity t=1": float(np.interp(1.0, t, c)),
                     "circularity final": s["circularity_contour_final"],
                     "fitted circles' final": (s["circularity_final"] if mode == "vof"
                                               else ""),
                     "mass drift": max(abs(v) for v in s["mass_drift"].values()),
                     "stable": s["stable"], "wall s": s["wall_s"]})
        checks.append(Check(f"final circularity, {mode}, N = {n}, ratio {ratio:g}",
                            s["circularity_contour_final"], "within", 0.01, reference=1.0))
    plt = _plt()
    fig, axes = plt.subplots(1, 1 + len(results), figsize=(4.6 + 3.2 * len(results), 3.6),
                             gridspec_kw={"width_ratios": [1.6] + [1] * len(results)})
    for (mode, n, ratio), res in results.items():
        ser = res.series
        line, = axes[0].plot(ser["t"], ser["circularity_contour"], lw=1.3,
                             label=f"{mode} N = {n}, ratio {ratio:g}")
        if mode == "vof":
            axes[0].plot(ser["t"], ser["circularity"], lw=0.9, ls="--", color=line.get_color(),
                         label=f"{mode} N = {n}, ratio {ratio:g}, fitted circles")
    axes[0].axhline(1.0, color="k", lw=0.8, ls=":")
    axes[0].set(xlabel="t", ylabel="circularity", title="circularity", ylim=(0.85, 1.05))
    axes[0].legend(fontsize=7)
    for ax, ((mode, n, ratio), res) in zip(axes[1:], results.items()):
        smp = res.solver.sample()
        liquid = smp.alpha[:, 0]
        if mode == "sph":
            ax.scatter(smp.x[:, 0], smp.x[:, 1], c=liquid, s=2.0, cmap="Blues", vmin=0, vmax=1)
        else:
            ax.tricontourf(smp.x[:, 0], smp.x[:, 1], liquid, levels=[-0.01, 0.5, 1.01],
                           colors=["#a6cee3", "#1f4e99"])
        ax.add_patch(plt.Circle((0.5, 0.5), np.sqrt(0.16 / np.pi), fill=False, color="r",
                                lw=0.8))
        ax.set(xlim=(0.15, 0.85), ylim=(0.15, 0.85), aspect="equal",
               title=f"{mode} N = {n}, ratio {ratio:g}, t = {res.solver.t:.2f}")
        ax.title.set_fontsize(8)
    fig.tight_layout()
    desc = dataclasses.replace(desc, **{"command": _cmd("square_droplet", args),
                   "setup": desc.setup + _sizes_note(args, SQ_FULL, "runs (mode, N, ratio)")})
    return write_page(desc, checks, rows, [fig], wall_s=time.perf_counter() - t0,
                      index_note=_quick_note(args), out_dir=args.out)


#: (case, N, density variation of the sound-speed rule): the first row is the rule's
#: default 1 %, the compressibility share against the scene's 0.1 %
RB_FULL = ((1, 40, 0.01), (1, 40, 0.001), (1, 80, 0.001), (2, 40, 0.001), (2, 80, 0.001))
RB_QUICK = ((1, 40, 0.01), (1, 40, 0.001))


@case(Case(
    name="rising_bubble", title="Rising bubble of Hysing et al. 2009 (VoF)",
    setup=("Bubble of radius 0.25 at (0.5, 0.5) in `[0, 1] x [0, 2]`, no-slip top and bottom, "
           "slip sides, gravity 0.98, to t = 3; case 1: densities 1000/100, viscosities 10/1, "
           "`sigma = 24.5`; case 2: 1000/1, 10/0.1, `sigma = 1.96`; `h = 1/N` square cells "
           "(`hybrid run rising_bubble --set case=C --set resolution=N`), speeds of sound from "
           "the project's rule at 0.1 % density variation (Mach number about 0.006; one run "
           "at the rule's default 1 %, Mach 0.02, shows the compressibility share). "
           "Measured: the smallest circularity "
           "and its time, the largest rise velocity and its time, the final centroid "
           "(the analysis `bubble`, sampled every 0.02)."),
    command="python workflows/validate.py rising_bubble",
    reference=("TP2D, the finest grid of Hysing et al., Int. J. Numer. Meth. Fluids 60 (2009) "
               "1259, Tables 2 and 4 (`hybrid.scenes.rising_bubble.REFERENCE`)."),
    tolerance=("At h = 1/80: case 1 within 1 % of each reference value, case 2 (the two "
               "velocity peaks, the centroid) within 2 %."),
    tests=("tests/vof_fem/test_rising_bubble.py",)))
def rising_bubble(args: argparse.Namespace):
    from hybrid.scenes.rising_bubble import REFERENCE

    desc = DESCRIPTIONS["rising_bubble"]
    rows, checks, series, t0 = [], [], {}, time.perf_counter()
    for c, n, var in _sizes(args, RB_FULL, RB_QUICK):
        res = _run("rising_bubble", {"case": c, "resolution": n, "output_dt": 0.0,
                                     "variation": var})
        s = res.summary
        series[(c, n, var)] = res.series
        ref = REFERENCE[c]
        row = {"case": c, "h": f"1/{n}", "density variation": var, "steps": s["steps"],
               "stable": s["stable"]}
        for k in ("circularity_min", "t_circularity_min", "rise_velocity_max",
                  "t_rise_velocity_max", "rise_velocity_second", "t_rise_velocity_second",
                  "centroid_y_final"):
            if k in s:
                row[k] = s[k]
                if k in ref:
                    row[k + " error"] = (s[k] - ref[k]) / ref[k]
        row["mass drift"] = max(abs(v) for v in s["mass_drift"].values())
        row["wall s"] = s["wall_s"]
        rows.append(row)
        if (n == 80 and var == 0.001) or (args.quick and var == 0.001):
            tol = 0.01 if c == 1 else 0.02
            for k in ("circularity_min", "rise_velocity_max", "rise_velocity_second",
                      "centroid_y_final"):
                if k in ref and k in s:
                    checks.append(Check(f"{k}, case {c}, h = 1/{n}", s[k], "within", tol,
                                        reference=ref[k]))
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for (c, n, var), ser in series.items():
        t = np.asarray(ser["t"])
        for ax, key in zip(axes, ("circularity", "rise_velocity", "centroid_y")):
            ax.plot(t, ser[key], lw=1.0 if var > 0.001 else 1.5,
                    ls=":" if var > 0.001 else "-",
                    label=f"case {c}, h = 1/{n}, variation {var:g}")
    for c, ref in REFERENCE.items():
        if "t_circularity_min" in ref:
            axes[0].plot(ref["t_circularity_min"], ref["circularity_min"], "k*", ms=9)
        axes[1].plot(ref["t_rise_velocity_max"], ref["rise_velocity_max"], "k*", ms=9)
        if "t_rise_velocity_second" in ref:
            axes[1].plot(ref["t_rise_velocity_second"], ref["rise_velocity_second"], "k*", ms=9)
        axes[2].plot(3.0, ref["centroid_y_final"], "k*", ms=9)
    for ax, lab in zip(axes, ("circularity", "rise velocity", "centroid y")):
        ax.set(xlabel="t", ylabel=lab)
    axes[0].legend(fontsize=8, title="* TP2D")
    fig.tight_layout()
    desc = dataclasses.replace(desc, **{"command": _cmd("rising_bubble", args),
                   "setup": desc.setup + _sizes_note(args, RB_FULL, "runs (case, N)")})
    return write_page(desc, checks, rows, [fig], wall_s=time.perf_counter() - t0,
                      index_note=_quick_note(args), out_dir=args.out)


KH = Case(
    name="kelvin_helmholtz", title="Kelvin–Helmholtz instability (VoF, SPH, coupled)",
    setup=("The seed's Kelvin–Helmholtz case: periodic `x in [0, L]`, `y in [-L, L]`, two "
           "shear layers at `y = ±L/2`, Re = 1e4, Ma = 0.1, the seeded mode `k = 2π/L`; VoF "
           "only, SPH only, and coupled (SPH band `y in [L/4, 3L/4]`, VoF cells of `3 dx` "
           "elsewhere)."),
    command=("python workflows/kelvin_helmholtz.py --out results/validate/kelvin_helmholtz "
             "--resolution 120 --page"),
    reference=("`M(t)` of the same initial-value problem in the incompressible limit, "
               "solved by Dedalus at two resolutions that agree to 1e-3 "
               "(`hybrid/diagnostics/data/kh_reference.csv`, `make reference`); its growth "
               "fit is 3.37 (Rayleigh's inviscid bound 3.5327)."),
    tolerance="Written by the Kelvin–Helmholtz workflow with its own checks.",
    tests=("tests/coupling/test_coupled.py::"
           "test_coupled_kh_conserves_each_fluid_through_the_roll_up",
           "tests/vof_fem/test_flow.py::test_kh_growth_rate_l128_density_ratio_1"))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("cases", nargs="*", help=f"default: all of {', '.join(CASES)}")
    p.add_argument("--quick", action="store_true",
                   help="smaller sizes than the slow tests (said on each page)")
    p.add_argument("--pending", nargs="+", metavar="CASE", default=None,
                   help="write the placeholder page of these cases (no run)")
    p.add_argument("--list", action="store_true")
    p.add_argument("--out", type=Path, default=DEFAULT_DIR, help="pages folder (docs/validation)")
    args = p.parse_args(argv)
    if args.list:
        for name, d in DESCRIPTIONS.items():
            print(f"{name:18s} {d.title}")
        print(f"{KH.name:18s} {KH.title} (written by workflows/kelvin_helmholtz.py)")
        return 0
    if args.pending:
        for name in args.pending:
            if name == KH.name:
                write_pending(KH, "the Kelvin–Helmholtz workflow (`workflows/kelvin_helmholtz"
                                  ".py`, run by `make validate`) writes this page; it has "
                                  "not written it yet.", args.out)
            elif name in DESCRIPTIONS:
                d = DESCRIPTIONS[name]
                write_pending(d, "this case has not been run on the machine that generated "
                                 "the pages.", args.out)
            else:
                p.error(f"unknown case {name!r}")
        return 0
    names = args.cases or list(CASES)
    for name in names:
        if name not in CASES:
            p.error(f"unknown case {name!r}: {', '.join(CASES)}")
    failed = []
    for name in names:
        t0 = time.perf_counter()
        page = CASES[name](args)
        print(f"[validate] {name}: {'pass' if page.passed else 'FAIL'} "
              f"({time.perf_counter() - t0:.0f} s) -> {page.path}", flush=True)
        if not page.passed:
            failed.append(name)
    if failed:
        print(f"[validate] failed: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

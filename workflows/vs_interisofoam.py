"""Single vortex: our VoF solver against OpenFOAM's interIsoFoam (isoAdvector).

Both codes run the Rider–Kothe single vortex (disc r = 0.15 at (0.5, 0.75) in the
unit square, ``u = u0(x, y) cos(pi t / T)``, ``T = 8``) on the same ``n x n`` mesh with
the same number of uniform time steps, serially and back to back, and the workflow
reports the cost per step (start-up and the first ``--skip`` steps excluded) and the
shape error ``E1 = sum |alpha(T) - alpha(0)| A`` (``A`` the cell area) of each.

The OpenFOAM case is written here (``blockMesh``: one hex block, ``n x 1 x n``, the
flow in the x-z plane, ``empty`` front and back; ``setAlphaField`` cuts the cylinder
exactly through the cells' vertex level set). The velocity is prescribed the way the
OpenFOAM-v1912 isoAdvector tutorial of the reversed vortex does it: the ``setFlow``
function object in ``vortex2D`` mode with a ``sine`` scale, and ``frozenFlow`` in
``PIMPLE`` (no momentum, no pressure). ``setFlow`` sets ``phi`` once per step at the
step's start time, from the face-centre velocity (``phi = U(Cf) . Sf``); the scale's
phase is shifted by half a step so that it is the mid-step value
``cos(pi (t_n + dt / 2) / T)`` (``--no-midpoint`` for the tutorial's start-of-step
value). Ours uses the exact stream-function volumes over the step.

Our run uses the same uniform ``dt = T / N``, ``N`` the even step count at or above
``T / dt_ours`` (``dt_ours`` our Courant-0.5 step, ``VoFSolver.stable_dt``), so the
Courant number of both is at most 0.5 (OpenFOAM's definition, printed in its log).

Outputs in ``--out``: ``vs_interisofoam.json`` (all numbers, the load, the commands),
``vs_interisofoam.png`` (the interfaces at ``T / 2`` and ``T``, the cost bars),
``alpha.npz`` (both codes' ``alpha`` at ``0``, ``T / 2``, ``T`` on the ``(j, i)`` grid),
the OpenFOAM case folders and logs.

Usage::

    .venv/bin/python workflows/vs_interisofoam.py                # n = 128, two repeats
    .venv/bin/python workflows/vs_interisofoam.py --quick        # n = 32, a fast check

Needs OpenFOAM (Debian 12: ``apt-get install -y --no-install-recommends openfoam``);
it is a benchmark tool, not a dependency of the project.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

T_PERIOD = 8.0
CENTRE = (0.5, 0.75)
RADIUS = 0.15
COURANT = 0.5
APT_HINT = "apt-get install -y --no-install-recommends openfoam"
BASHRC_CANDIDATES = ("/usr/share/openfoam/etc/bashrc", "/usr/lib/openfoam/etc/bashrc",
                     "/opt/openfoam/etc/bashrc")
FOAM_APPS = ("blockMesh", "setAlphaField", "postProcess", "interIsoFoam")


class OpenFOAMMissing(RuntimeError):
    """OpenFOAM (or one of its applications) is not installed."""


# ---------------------------------------------------------------- arguments
def parse(argv: list[str] | None = None) -> argparse.Namespace:
    """Command-line options.

    Parameters
    ----------
    argv : list of str or None
        Arguments (default ``sys.argv[1:]``).

    Returns
    -------
    argparse.Namespace
    """
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=128, help="cells per side (default 128)")
    p.add_argument("--quick", action="store_true", help="n = 32, one repeat: a fast check")
    p.add_argument("--out", default="results/vs_interisofoam")
    p.add_argument("--repeat", type=int, default=None,
                   help="timed repeats of each code, back to back (default 2, quick 1)")
    p.add_argument("--skip", type=int, default=10,
                   help="first steps left out of the cost per step (default 10)")
    p.add_argument("--no-midpoint", dest="midpoint", action="store_false",
                   help="OpenFOAM velocity scale at the step's start (the tutorial's)")
    p.add_argument("--no-figure", dest="figure", action="store_false")
    p.add_argument("--replot", action="store_true",
                   help="redraw the figure from --out's JSON and alpha.npz, run nothing")
    a = p.parse_args(argv)
    if a.quick:
        a.n = 32
    if a.repeat is None:
        a.repeat = 1 if a.quick else 2
    if a.n < 8 or a.repeat < 1 or a.skip < 0:
        p.error(f"--n {a.n}, --repeat {a.repeat}, --skip {a.skip}: need n >= 8, "
                "repeat >= 1, skip >= 0")
    return a


# ---------------------------------------------------------------- OpenFOAM environment
def find_bashrc() -> Path | None:
    """The OpenFOAM ``etc/bashrc`` (Debian: ``/usr/share/openfoam/etc/bashrc``), or None."""
    for c in BASHRC_CANDIDATES:
        if Path(c).is_file():
            return Path(c)
    if shutil.which("dpkg"):
        r = subprocess.run(["dpkg", "-L", "openfoam"], capture_output=True, text=True)
        for line in r.stdout.splitlines():
            if line.endswith("/etc/bashrc") and Path(line).is_file():
                return Path(line)
    return None


def foam_env() -> dict[str, str]:
    """The environment after sourcing OpenFOAM's ``bashrc``.

    Returns
    -------
    dict
        Environment variables for the OpenFOAM applications.

    Raises
    ------
    OpenFOAMMissing
        When the ``bashrc`` or one of :data:`FOAM_APPS` cannot be found.
    """
    rc = find_bashrc()
    if rc is None:
        raise OpenFOAMMissing(f"OpenFOAM is not installed (no etc/bashrc found): {APT_HINT}")
    r = subprocess.run(["bash", "-c", f"source '{rc}' >/dev/null 2>&1; env -0"],
                       capture_output=True)
    env = dict(kv.split("=", 1) for kv in r.stdout.decode().split("\0") if "=" in kv)
    env["OMP_NUM_THREADS"] = "1"
    for app in FOAM_APPS:
        if shutil.which(app, path=env.get("PATH")) is None:
            raise OpenFOAMMissing(f"OpenFOAM application {app} not found: {APT_HINT}")
    return env


# ---------------------------------------------------------------- case dictionaries
def _header(cls: str, obj: str, location: str | None = None) -> str:
    loc = f'    location    "{location}";\n' if location else ""
    return ("FoamFile\n{\n    version     2.0;\n    format      ascii;\n"
            f"    class       {cls};\n{loc}    object      {obj};\n}}\n\n")


def _field(cls: str, obj: str, dims: str, value: str, wall: str) -> str:
    return (_header(cls, obj, "0") + f"dimensions      {dims};\n\n"
            f"internalField   uniform {value};\n\nboundaryField\n{{\n"
            f"    walls\n    {{\n        {wall}\n    }}\n"
            "    frontAndBack\n    {\n        type            empty;\n    }\n}\n")


def case_files(n: int, dt: float, n_steps: int, midpoint: bool = True) -> dict[str, str]:
    """The text of every OpenFOAM dictionary of the single-vortex case.

    The unit square is the x-z plane (``setFlow``'s ``vortex2D`` is defined there), one
    cube cell thick in y; our ``(x, y)`` is OpenFOAM's ``(x, z)``.

    Parameters
    ----------
    n : int
        Cells per side.
    dt : float
        The fixed time step; ``n_steps * dt`` is ``T``.
    n_steps : int
        Steps to ``T`` (even: the fields are also written at ``T / 2``).
    midpoint : bool
        Shift the velocity scale's phase by ``dt / 2`` (the mid-step value).

    Returns
    -------
    dict
        Relative path -> file text.
    """
    h = 1.0 / n
    t0 = -0.5 * T_PERIOD - (0.5 * dt if midpoint else 0.0)  # cos(pi t/T) = sin(2 pi f (t - t0))
    files: dict[str, str] = {}
    files["system/blockMeshDict"] = _header("dictionary", "blockMeshDict", "system") + f"""\
scale   1;

vertices
(
    (0 0 0) (1 0 0) (1 {h!r} 0) (0 {h!r} 0)
    (0 0 1) (1 0 1) (1 {h!r} 1) (0 {h!r} 1)
);

blocks
(
    hex (0 1 2 3 4 5 6 7) ({n} 1 {n}) simpleGrading (1 1 1)
);

edges ();

boundary
(
    walls
    {{
        type wall;
        faces ((4 5 6 7) (0 4 7 3) (1 2 6 5) (0 3 2 1));
    }}
    frontAndBack
    {{
        type empty;
        faces ((0 1 5 4) (2 3 7 6));
    }}
);

mergePatchPairs ();
"""
    files["system/controlDict"] = _header("dictionary", "controlDict", "system") + f"""\
application     interIsoFoam;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         {T_PERIOD!r};
deltaT          {dt!r};
writeControl    timeStep;
writeInterval   {n_steps // 2};
purgeWrite      0;
writeFormat     ascii;
writePrecision  16;
writeCompression off;
timeFormat      general;
timePrecision   10;
runTimeModifiable no;
adjustTimeStep  no;
maxCo           1e10;
maxAlphaCo      1e10;
maxDeltaT       1;

functions
{{
    prescribedVortex
    {{
        type            setFlow;
        libs            (fieldFunctionObjects);
        writeControl    writeTime;
        mode            vortex2D;
        scale           sine;
        scaleCoeffs
        {{
            amplitude       1;
            frequency       {1.0 / (2.0 * T_PERIOD)!r};
            t0              {t0!r};
            scale           1;
            level           0;
        }}
        origin          (0 0 0);
        refDir          (1 0 0);
        axis            (0 1 0);
    }}
}}
"""
    files["system/fvSchemes"] = _header("dictionary", "fvSchemes", "system") + """\
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes
{
    div(rhoPhi,U)   Gauss linear;
    div(phi,alpha)  Gauss vanLeer;
    div(phirb,alpha) Gauss linear;
    div(((rho*nuEff)*dev2(T(grad(U))))) Gauss linear;
}
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
"""
    files["system/fvSolution"] = _header("dictionary", "fvSolution", "system") + """\
solvers
{
    "alpha.water.*"
    {
        isoFaceTol      1e-8;
        surfCellTol     1e-8;
        nAlphaBounds    3;
        snapTol         0;
        clip            false;
        nAlphaSubCycles 1;
        cAlpha          1;
    }
}

PIMPLE
{
    frozenFlow      yes;
    momentumPredictor no;
    nCorrectors     -1;
    nNonOrthogonalCorrectors -1;
    pRefCell        0;
    pRefValue       0;
}
"""
    files["system/setAlphaFieldDict"] = _header("dictionary", "setAlphaFieldDict",
                                                "system") + f"""\
field       "alpha.water";
type        cylinder;
radius      {RADIUS!r};
direction   (0 1 0);
origin      ({CENTRE[0]!r} 0 {CENTRE[1]!r});
"""
    files["constant/transportProperties"] = (
        _header("dictionary", "transportProperties", "constant")
        + "phases (water air);\n\n"
        + "water\n{\n    transportModel  Newtonian;\n    nu              1e-06;\n"
          "    rho             1;\n}\n\n"
        + "air\n{\n    transportModel  Newtonian;\n    nu              1e-06;\n"
          "    rho             1;\n}\n\nsigma           0;\n")
    files["constant/turbulenceProperties"] = (
        _header("dictionary", "turbulenceProperties", "constant") + "simulationType  laminar;\n")
    files["constant/g"] = (_header("uniformDimensionedVectorField", "g", "constant")
                           + "dimensions      [0 1 -2 0 0 0 0];\nvalue           (0 0 0);\n")
    files["0/U"] = _field("volVectorField", "U", "[0 1 -1 0 0 0 0]", "(0 0 0)",
                          "type            zeroGradient;")
    files["0/p_rgh"] = _field("volScalarField", "p_rgh", "[1 -1 -2 0 0 0 0]", "0",
                              "type            zeroGradient;")
    files["0/alpha.water"] = _field("volScalarField", "alpha.water", "[0 0 0 0 0 0 0]", "0",
                                    "type            zeroGradient;")
    return files


def initial_velocity_file(cx: np.ndarray, cz: np.ndarray, scale: float) -> str:
    """``0/U``: the vortex at the cell centres times ``scale``.

    ``setFlow`` sets ``U`` and ``phi`` after every step but not before the first one;
    without this file the first step would advect with ``phi = 0``. interIsoFoam
    interpolates this ``U`` linearly to the faces for the first step's flux.

    Parameters
    ----------
    cx, cz : numpy.ndarray
        Cell centres (OpenFOAM's x and z).
    scale : float
        The time factor of the first step.

    Returns
    -------
    str
    """
    ux = -np.sin(2 * np.pi * cz) * np.sin(np.pi * cx) ** 2 * scale
    uz = np.sin(2 * np.pi * cx) * np.sin(np.pi * cz) ** 2 * scale
    rows = "\n".join(f"({a!r} 0 {b!r})" for a, b in zip(ux.tolist(), uz.tolist()))
    text = _field("volVectorField", "U", "[0 1 -1 0 0 0 0]", "(0 0 0)",
                  "type            zeroGradient;")
    return text.replace("internalField   uniform (0 0 0);",
                        f"internalField   nonuniform List<vector>\n{len(ux)}\n(\n{rows}\n);")


def write_case(case: Path, files: dict[str, str]) -> None:
    """Write ``files`` (from :func:`case_files`) into a fresh folder ``case``."""
    if case.exists():
        shutil.rmtree(case)
    for rel, text in files.items():
        p = case / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)


# ---------------------------------------------------------------- log and field readers
_TIME = re.compile(r"^Time = (\S+)\s*$", re.M)
_EXEC = re.compile(r"^ExecutionTime = (\S+) s\s+ClockTime = (\S+) s", re.M)
_CO = re.compile(r"^Courant Number mean: (\S+) max: (\S+)", re.M)


def parse_log(text: str) -> dict[str, Any]:
    """Steps, times and timings of an interIsoFoam log.

    Parameters
    ----------
    text : str
        The solver's standard output.

    Returns
    -------
    dict
        ``time`` (simulated time of each step), ``execution`` (cumulative CPU seconds
        after each step), ``clock`` (cumulative wall seconds, OpenFOAM rounds them to
        whole seconds), ``co_max`` (the largest Courant number printed), ``steps`` and
        ``ended`` (the log's final ``End``), ``isoadvection_share`` (the last printed
        share of the run time spent in isoAdvector's advection).
    """
    times, execs, clocks = [], [], []
    # each step: "Time = t" ... "ExecutionTime = a s  ClockTime = b s"
    for block in re.split(r"^(?=Time = )", text, flags=re.M)[1:]:
        mt, me = _TIME.search(block), _EXEC.search(block)
        if mt is None or me is None:
            continue
        times.append(float(mt.group(1)))
        execs.append(float(me.group(1)))
        clocks.append(float(me.group(2)))
    co = [float(m.group(2)) for m in _CO.finditer(text)]
    iso = re.findall(r"^isoAdvection: time consumption = (\S+)%", text, re.M)
    return {"time": times, "execution": execs, "clock": clocks, "steps": len(times),
            "co_max": max(co) if co else None,
            "isoadvection_share": float(iso[-1]) / 100.0 if iso else None,
            "ended": re.search(r"^End\s*$", text, re.M) is not None}


def cost_per_step(cumulative: list[float], skip: int) -> float:
    """Seconds per step between step ``skip`` and the last (cumulative timings).

    Parameters
    ----------
    cumulative : list of float
        Cumulative seconds after each step (step 1 first).
    skip : int
        Steps left out at the start (start-up, first-step set-up).

    Returns
    -------
    float
    """
    if len(cumulative) <= skip + 1:
        raise ValueError(f"{len(cumulative)} steps: need more than skip + 1 = {skip + 1}")
    k = max(skip, 1)  # cumulative[k - 1] is the time after step k
    return (cumulative[-1] - cumulative[k - 1]) / (len(cumulative) - k)


def read_scalar_field(path: Path | str, n_cells: int | None = None) -> np.ndarray:
    """The internal field of an ASCII OpenFOAM ``volScalarField`` file.

    Parameters
    ----------
    path : path-like
        For example ``case/8/alpha.water``.
    n_cells : int or None
        Cell count, needed for an ``internalField uniform v`` file.

    Returns
    -------
    numpy.ndarray
    """
    text = Path(path).read_text()
    m = re.search(r"internalField\s+nonuniform\s+List<scalar>\s*(\d+)\s*\(", text)
    if m is None:
        u = re.search(r"internalField\s+uniform\s+(\S+?)\s*;", text)
        if u is None or n_cells is None:
            raise ValueError(f"{path}: no ASCII internalField (binary? uniform without n?)")
        return np.full(n_cells, float(u.group(1)))
    count = int(m.group(1))
    end = text.index(")", m.end())
    vals = np.array(text[m.end():end].split(), dtype=float)
    if len(vals) != count:
        raise ValueError(f"{path}: {len(vals)} values, the header says {count}")
    return vals


def shape_error(alpha: np.ndarray, alpha0: np.ndarray, area: float | np.ndarray) -> float:
    """``E1 = sum |alpha - alpha0| A``."""
    return float(np.sum(np.abs(np.asarray(alpha) - np.asarray(alpha0)) * area))


def time_dirs(case: Path) -> dict[float, Path]:
    """Numeric time folders of ``case`` by time value."""
    out = {}
    for p in case.iterdir():
        try:
            out[float(p.name)] = p
        except ValueError:
            continue
    return out


def nearest_time(case: Path, t: float) -> Path:
    """The time folder of ``case`` closest to ``t``."""
    dirs = time_dirs(case)
    return dirs[min(dirs, key=lambda s: abs(s - t))]


# ---------------------------------------------------------------- runs
def _run(cmd: list[str], case: Path, env: dict[str, str], log: str) -> tuple[str, float]:
    t0 = time.perf_counter()
    r = subprocess.run(cmd, cwd=case, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    (case / log).write_text(r.stdout + r.stderr)
    if r.returncode != 0:
        tail = " | ".join((r.stdout + r.stderr).strip().splitlines()[-6:])
        raise RuntimeError(f"{' '.join(cmd)} failed in {case} (code {r.returncode}): {tail}")
    return r.stdout, wall


def run_openfoam(case: Path, n: int, dt: float, n_steps: int, skip: int, midpoint: bool,
                 env: dict[str, str]) -> dict[str, Any]:
    """Write, mesh, initialise and run the interIsoFoam case; read its results.

    Returns
    -------
    dict
        Costs per step, ``E1``, volume error, ``alpha`` at 0, ``T / 2`` and ``T`` (our
        ``(j, i)`` grid order, ``i`` along x) and the parsed log.
    """
    write_case(case, case_files(n, dt, n_steps, midpoint))
    _run(["blockMesh"], case, env, "log.blockMesh")
    _run(["setAlphaField"], case, env, "log.setAlphaField")
    _run(["postProcess", "-func", "writeCellCentres", "-time", "0"], case, env,
         "log.writeCellCentres")
    nc = n * n
    cx = read_scalar_field(case / "0" / "Cx", nc)
    cz = read_scalar_field(case / "0" / "Cz", nc)
    # setFlow first executes after step 1: the first step's flux comes from 0/U
    s1 = math.cos(math.pi * (0.5 * dt if midpoint else 0.0) / T_PERIOD)
    (case / "0" / "U").write_text(initial_velocity_file(cx, cz, s1))
    text, wall = _run(["interIsoFoam"], case, env, "log.interIsoFoam")
    log = parse_log(text)
    order = np.lexsort((cx, cz))  # rows of constant z, x increasing: our (j, i) order
    grid = lambda a: a[order].reshape(n, n)  # noqa: E731
    a0 = read_scalar_field(case / "0" / "alpha.water", nc)
    d_half, d_end = nearest_time(case, 0.5 * T_PERIOD), nearest_time(case, T_PERIOD)
    a_half = read_scalar_field(d_half / "alpha.water", nc)
    a_end = read_scalar_field(d_end / "alpha.water", nc)
    area = 1.0 / nc
    vol0, vol1 = float(a0.sum() * area), float(a_end.sum() * area)
    return {
        "s_per_step_cpu": cost_per_step(log["execution"], skip),
        "s_per_step_clock": cost_per_step(log["clock"], skip),
        "process_wall_s": wall,
        "steps": log["steps"], "t_end": log["time"][-1] if log["time"] else None,
        "co_max": log["co_max"], "ended": log["ended"],
        "isoadvection_share": log["isoadvection_share"],
        "E1": shape_error(a_end, a0, area),
        "volume_error": abs(vol1 - vol0) / vol0,
        "alpha_min": float(a_end.min()), "alpha_max": float(a_end.max()),
        "alpha": {"0": grid(a0), "half": grid(a_half), "end": grid(a_end)},
        "time_dirs": [d_half.name, d_end.name],
    }


def our_dt(n: int) -> float:
    """Our Courant-0.5 step for the single vortex on ``n x n`` quadrilaterals."""
    import hybrid.scenes as S
    from hybrid.vof_fem import build

    return float(build(S.make("single_vortex", {"n": n, "cell": "quad"})).stable_dt())


def run_ours(n: int, dt: float, n_steps: int, skip: int) -> dict[str, Any]:
    """Our single vortex with ``n_steps`` uniform steps ``dt``, each step timed.

    Returns
    -------
    dict
        Costs per step (wall and CPU, first ``skip`` steps left out), ``E1`` against the
        initial fractions, volume error, ``alpha`` at 0, ``T / 2`` and ``T`` on the
        ``(j, i)`` grid.
    """
    import hybrid.scenes as S
    from hybrid.vof_fem import build

    scene = S.make("single_vortex", {"n": n, "cell": "quad"})
    t0 = time.perf_counter()
    solver = build(scene)
    setup = time.perf_counter() - t0
    fv = solver.fv
    m = fv.n_own
    i = np.clip(np.floor(fv.cx[:m] * n).astype(int), 0, n - 1)
    j = np.clip(np.floor(fv.cy[:m] * n).astype(int), 0, n - 1)
    if m != n * n or len(set(zip(i.tolist(), j.tolist()))) != m:
        raise RuntimeError(f"our mesh is not the {n} x {n} grid (run it serially)")

    def grid(a: np.ndarray) -> np.ndarray:
        g = np.empty((n, n))
        g[j, i] = a[:m]
        return g

    a0 = solver.alpha[:m].copy()
    vol = fv.vol[:m]
    wall, cpu = [], []
    w0, c0 = time.perf_counter(), time.process_time()
    a_half = None
    for k in range(n_steps):
        solver.advance(dt)
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
        if k + 1 == n_steps // 2:
            a_half = solver.alpha[:m].copy()
    a_end = solver.alpha[:m]
    v0, v1 = float(np.sum(a0 * vol)), float(np.sum(a_end * vol))
    return {
        "s_per_step_wall": cost_per_step(wall, skip),
        "s_per_step_cpu": cost_per_step(cpu, skip),
        "setup_s": setup, "loop_wall_s": wall[-1],
        "timers_s": {k: v for k, v in solver.timers.items() if v > 0},
        "steps": n_steps, "t_end": solver.t,
        "E1": shape_error(a_end, a0, vol),
        "volume_error": abs(v1 - v0) / v0,
        "alpha_min": float(a_end.min()), "alpha_max": float(a_end.max()),
        "alpha": {"0": grid(a0), "half": grid(a_half), "end": grid(a_end)},
    }


def load_average() -> list[float]:
    """1, 5 and 15 minute load averages (``uptime``)."""
    return [round(x, 2) for x in os.getloadavg()]


# ---------------------------------------------------------------- figure
def figure(path: Path, n: int, ours: dict, foam: dict, reps: list[dict]) -> None:
    """Interfaces (alpha = 0.5) of both codes at ``T / 2`` and ``T``, cost and E1 bars."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = (np.arange(n) + 0.5) / n
    fig, ax = plt.subplots(1, 3, figsize=(13.5, 4.6),
                           gridspec_kw={"width_ratios": [1, 1, 0.9]})
    th = np.linspace(0, 2 * np.pi, 400)
    for a, key, title in ((ax[0], "half", "t = T/2 (stretched)"),
                          (ax[1], "end", "t = T (back to the disc)")):
        a.contour(x, x, ours["alpha"][key], levels=[0.5], colors="C0", linewidths=1.3)
        a.contour(x, x, foam["alpha"][key], levels=[0.5], colors="C3", linewidths=1.3,
                  linestyles="--")
        if key == "end":
            a.plot(CENTRE[0] + RADIUS * np.cos(th), CENTRE[1] + RADIUS * np.sin(th),
                   color="k", lw=0.7, alpha=0.6)
            a.set_xlim(0.3, 0.7)
            a.set_ylim(0.55, 0.95)
        else:
            a.set_xlim(0, 1)
            a.set_ylim(0, 1)
        a.set_aspect("equal")
        a.set_title(f"{title}, {n}x{n}, alpha = 0.5")
        a.plot([], [], color="C0", label=f"hybrid VoF (E1 = {ours['E1']:.2e})")
        a.plot([], [], color="C3", ls="--", label=f"interIsoFoam (E1 = {foam['E1']:.2e})")
        if key == "end":
            a.plot([], [], color="k", lw=0.7, label="exact")
        a.legend(loc="lower left", fontsize=8)
    b = ax[2]
    width = 0.38
    for k, (label, key_o, key_f) in enumerate((("CPU", "s_per_step_cpu", "s_per_step_cpu"),
                                               ("wall", "s_per_step_wall",
                                                "s_per_step_clock"))):
        ms_o = [1e3 * r["ours"][key_o] for r in reps]
        ms_f = [1e3 * r["openfoam"][key_f] for r in reps]
        for dx, vals, c in ((-width / 2, ms_o, "C0"), (width / 2, ms_f, "C3")):
            bar = b.bar(k + dx, min(vals), width, color=c, alpha=1.0 if k == 0 else 0.55)
            b.bar_label(bar, fmt="%.1f", fontsize=8)
            b.plot([k + dx] * len(vals), vals, "k.", ms=5)
    b.bar(0, 0, color="C0", label="hybrid VoF")
    b.bar(0, 0, color="C3", label="interIsoFoam")
    b.legend(fontsize=8, loc="upper left")
    b.set_xticks([0, 1], ["CPU time", "wall time"])
    b.set_ylabel("ms per step (bar: best repeat, dots: all)")
    loads = [x for r in reps for x in (r["load_before"][0], r["load_after"][0])]
    b.set_title(f"serial cost per step, {n * n} cells, {ours['steps']} steps\n"
                f"(2 shared cores, load average {min(loads):.1f}-{max(loads):.1f})",
                fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def replot(out: Path) -> None:
    """Redraw ``out/vs_interisofoam.png`` from the JSON and ``alpha.npz`` of a run."""
    d = json.loads((out / "vs_interisofoam.json").read_text())
    a = np.load(out / "alpha.npz")
    last = d["repeats"][-1]
    ours = {**last["ours"], "alpha": {k: a[f"ours_{k}"] for k in ("0", "half", "end")}}
    foam = {**last["openfoam"], "alpha": {k: a[f"openfoam_{k}"] for k in ("0", "half", "end")}}
    figure(out / "vs_interisofoam.png", d["n"], ours, foam, d["repeats"])


# ---------------------------------------------------------------- main
def _strip(d: dict) -> dict:
    return {k: v for k, v in d.items() if k != "alpha"}


def main(argv: list[str] | None = None) -> int:
    """Run both codes, write the JSON and the figure; 0 on success, 2 without OpenFOAM."""
    args = parse(argv)
    if args.replot:
        replot(Path(args.out))
        return 0
    try:
        env = foam_env()
    except OpenFOAMMissing as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    n = args.n
    dt0 = our_dt(n)
    n_steps = 2 * math.ceil(T_PERIOD / dt0 / 2.0)
    dt = T_PERIOD / n_steps
    print(f"n = {n}: our Courant-0.5 dt = {dt0:.6g}; both codes run {n_steps} steps of "
          f"dt = {dt:.6g}")
    reps = []
    ours = foam = None
    for r in range(args.repeat):
        load_before = load_average()
        ours = run_ours(n, dt, n_steps, args.skip)
        foam = run_openfoam(out / f"case_n{n}_r{r}", n, dt, n_steps, args.skip,
                            args.midpoint, env)
        rep = {"load_before": load_before, "load_after": load_average(),
               "ours": _strip(ours), "openfoam": _strip(foam)}
        reps.append(rep)
        print(f"repeat {r + 1}: ours {1e3 * ours['s_per_step_cpu']:.2f} ms/step CPU "
              f"({1e3 * ours['s_per_step_wall']:.2f} wall), E1 {ours['E1']:.3e} | "
              f"interIsoFoam {1e3 * foam['s_per_step_cpu']:.2f} ms/step CPU "
              f"({1e3 * foam['s_per_step_clock']:.2f} wall), E1 {foam['E1']:.3e} | "
              f"load {load_before} -> {rep['load_after']}")
    assert ours is not None and foam is not None
    if not foam["ended"] or abs(foam["t_end"] - T_PERIOD) > 0.5 * dt:
        print(f"error: interIsoFoam stopped at t = {foam['t_end']} (see its log)",
              file=sys.stderr)
        return 1
    init_diff = shape_error(ours["alpha"]["0"], foam["alpha"]["0"], 1.0 / (n * n))
    result = {
        "case": "single_vortex", "n": n, "cells": n * n, "T": T_PERIOD, "steps": n_steps,
        "dt": dt, "dt_ours_courant_0p5": dt0, "skip_steps": args.skip,
        "openfoam_velocity_scale": "mid-step" if args.midpoint else "start of step",
        "initial_alpha_difference": init_diff,
        "cells_per_s_best": {
            "ours_cpu": n * n / min(r["ours"]["s_per_step_cpu"] for r in reps),
            "ours_wall": n * n / min(r["ours"]["s_per_step_wall"] for r in reps),
            "openfoam_cpu": n * n / min(r["openfoam"]["s_per_step_cpu"] for r in reps),
            "openfoam_wall": n * n / min(r["openfoam"]["s_per_step_clock"] for r in reps),
        },
        "repeats": reps,
        "uname": " ".join(os.uname()),
        "git_head": subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=Path(__file__)
                                   .resolve().parent, capture_output=True, text=True
                                   ).stdout.strip(),
        "openfoam": env.get("WM_PROJECT_VERSION", ""),
        "commands": ["blockMesh", "setAlphaField", "postProcess -func writeCellCentres -time 0",
                     "interIsoFoam"],
        "argv": sys.argv if argv is None else ["workflows/vs_interisofoam.py", *argv],
    }
    (out / "vs_interisofoam.json").write_text(json.dumps(result, indent=2))
    np.savez_compressed(out / "alpha.npz", **{f"{code}_{k}": v for code, d in
                                             (("ours", ours), ("openfoam", foam))
                                             for k, v in d["alpha"].items()})
    if args.figure:
        figure(out / "vs_interisofoam.png", n, ours, foam, reps)
    print(f"wrote {out / 'vs_interisofoam.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

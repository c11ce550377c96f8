"""workflows/vs_interisofoam.py: the pure-Python parts without OpenFOAM, --quick with it."""

import importlib.util
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def load():
    spec = importlib.util.spec_from_file_location(
        "vs_interisofoam", ROOT / "workflows" / "vs_interisofoam.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


vs = load()

LOG = """\
Courant Number mean: 0 max: 0

Starting time loop

Courant Number mean: 0.24 max: 0.49
Interface Courant Number mean: 0.01 max: 0.49
Time = 0.01

PIMPLE: iteration 1
isoAdvection: time consumption = 0%
Phase-1 volume fraction = 0.07  Min(alpha.water) = 0  Max(alpha.water) = 1
ExecutionTime = 0.04 s  ClockTime = 0 s


Courant Number mean: 0.24 max: 0.5
Time = 0.02

ExecutionTime = 0.06 s  ClockTime = 1 s


Courant Number mean: 0.24 max: 0.48
Time = 0.03

ExecutionTime = 0.09 s  ClockTime = 1 s


Courant Number mean: 0.24 max: 0.47
Time = 0.04

isoAdvection: time consumption = 62%
ExecutionTime = 0.11 s  ClockTime = 2 s


End
"""


def test_parse_log_steps_and_timings():
    r = vs.parse_log(LOG)
    assert r["steps"] == 4 and r["ended"]
    assert r["time"] == [0.01, 0.02, 0.03, 0.04]
    assert r["execution"] == [0.04, 0.06, 0.09, 0.11]
    assert r["clock"] == [0.0, 1.0, 1.0, 2.0]
    assert r["co_max"] == 0.5 and r["isoadvection_share"] == 0.62


def test_parse_log_unfinished_run():
    cut = LOG[: LOG.index("Time = 0.03")] + "Time = 0.03\n\n"
    r = vs.parse_log(cut)
    assert r["steps"] == 2 and not r["ended"]  # the step without its timing is dropped


def test_cost_per_step_leaves_out_the_first_steps():
    cum = [0.5, 0.6, 0.7, 0.8, 0.9]  # 0.5 s of start-up in step 1, then 0.1 s a step
    assert vs.cost_per_step(cum, 1) == pytest.approx(0.1)
    assert vs.cost_per_step(cum, 0) == pytest.approx(0.1)  # step 1 is always left out
    assert vs.cost_per_step(cum, 3) == pytest.approx(0.1)
    with pytest.raises(ValueError):
        vs.cost_per_step(cum, 4)


FIELD = """\
FoamFile
{
    version     2.0;
    format      ascii;
    class       volScalarField;
    location    "8";
    object      alpha.water;
}
dimensions      [0 0 0 0 0 0 0];

internalField   nonuniform List<scalar>
4
(
0
0.25
1
-1.5e-17
)
;

boundaryField
{
    walls { type zeroGradient; }
    frontAndBack { type empty; }
}
"""


def test_read_scalar_field_and_e1(tmp_path):
    (tmp_path / "a").write_text(FIELD)
    a = vs.read_scalar_field(tmp_path / "a")
    assert a.tolist() == [0.0, 0.25, 1.0, -1.5e-17]
    (tmp_path / "u").write_text(FIELD.replace(FIELD[FIELD.index("internalField"):
                                                   FIELD.index("boundaryField")],
                                              "internalField   uniform 0.5;\n\n"))
    u = vs.read_scalar_field(tmp_path / "u", n_cells=4)
    assert u.tolist() == [0.5] * 4
    with pytest.raises(ValueError):
        vs.read_scalar_field(tmp_path / "u")  # uniform needs the cell count
    (tmp_path / "bad").write_text(FIELD.replace("\n4\n", "\n5\n"))
    with pytest.raises(ValueError, match="header says 5"):
        vs.read_scalar_field(tmp_path / "bad")
    assert vs.shape_error(a, u, 0.25) == pytest.approx(0.25 * (0.5 + 0.25 + 0.5 + 0.5))


def test_case_files_describe_the_case(tmp_path):
    n, steps = 16, 100
    dt = 8.0 / steps
    files = vs.case_files(n, dt, steps, midpoint=True)
    assert f"({n} 1 {n})" in files["system/blockMeshDict"]
    cd = files["system/controlDict"]
    assert f"deltaT          {dt!r};" in cd and "writeInterval   50;" in cd
    assert "adjustTimeStep  no;" in cd and "mode            vortex2D;" in cd
    t0 = float(cd.split("t0")[1].split(";")[0])
    f = float(cd.split("frequency")[1].split(";")[0])
    # the sine scale is cos(pi t / T) at mid-step
    for t in (0.0, 1.3, 4.0, 7.9):
        assert math.sin(2 * math.pi * f * (t - t0)) == pytest.approx(
            math.cos(math.pi * (t + dt / 2) / 8.0), abs=1e-14)
    t0s = float(vs.case_files(n, dt, steps, midpoint=False)["system/controlDict"]
                .split("t0")[1].split(";")[0])
    assert t0s == -4.0
    assert "frozenFlow      yes;" in files["system/fvSolution"]
    assert "radius      0.15;" in files["system/setAlphaFieldDict"]
    vs.write_case(tmp_path / "c", files)
    assert sorted(p.relative_to(tmp_path / "c").as_posix()
                  for p in (tmp_path / "c").rglob("*") if p.is_file()) == sorted(files)


def test_initial_velocity_file_is_the_vortex():
    cx, cz = np.array([0.25, 0.5]), np.array([0.5, 0.25])
    text = vs.initial_velocity_file(cx, cz, 0.5)
    body = text.split("List<vector>")[1]
    assert body.split()[0] == "2"
    rows = [r.strip("()").split() for r in body.split("(\n")[1].split("\n)")[0].splitlines()]
    u = np.array(rows, dtype=float)
    ux = -np.sin(2 * np.pi * cz) * np.sin(np.pi * cx) ** 2 * 0.5
    uz = np.sin(2 * np.pi * cx) * np.sin(np.pi * cz) ** 2 * 0.5
    assert np.allclose(u[:, 0], ux, atol=1e-15) and np.all(u[:, 1] == 0)
    assert np.allclose(u[:, 2], uz, atol=1e-15)


def test_missing_openfoam_is_one_line(monkeypatch, capsys):
    monkeypatch.setattr(vs, "find_bashrc", lambda: None)
    assert vs.main(["--quick", "--out", "/nonexistent/never-written"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "OpenFOAM is not installed" in err and "apt-get install" in err


def _have_openfoam() -> bool:
    return vs.find_bashrc() is not None and shutil.which("interIsoFoam") is not None


@pytest.mark.slow
@pytest.mark.skipif(not _have_openfoam(), reason="OpenFOAM is an optional external benchmark "
                    "tool, not installed here (apt-get install -y --no-install-recommends "
                    "openfoam); the comparison needs its interIsoFoam")
def test_vs_interisofoam_quick(tmp_path):
    assert vs.main(["--quick", "--out", str(tmp_path)]) == 0
    d = json.loads((tmp_path / "vs_interisofoam.json").read_text())
    assert d["n"] == 32 and d["steps"] % 2 == 0
    assert d["dt"] <= d["dt_ours_courant_0p5"]
    rep = d["repeats"][0]
    o, f = rep["ours"], rep["openfoam"]
    assert f["ended"] and f["steps"] == d["steps"] == o["steps"]
    assert f["t_end"] == pytest.approx(8.0) and o["t_end"] == pytest.approx(8.0)
    assert f["co_max"] <= 0.5 + 1e-9
    assert 0 < o["E1"] < 0.1 and 0 < f["E1"] < 0.1  # both bring the disc back at 32^2
    assert o["volume_error"] < 1e-10 and f["volume_error"] < 1e-10
    assert d["initial_alpha_difference"] < 1e-3  # both start from the same disc
    assert o["s_per_step_cpu"] > 0 and f["s_per_step_cpu"] > 0
    assert (tmp_path / "vs_interisofoam.png").stat().st_size > 0
    assert set(np.load(tmp_path / "alpha.npz").files) >= {"ours_end", "openfoam_end"}

"""Workflow scripts: a short smoke run in the fast suite, the --quick sizes as slow tests."""

import csv
import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def load(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "workflows" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_kelvin_helmholtz_smoke(tmp_path):
    kh = load("kelvin_helmholtz")
    rc = kh.main(["--out", str(tmp_path), "--modes", "sph", "--resolution", "15",
                  "--t-end", "0.1", "--quiet"])
    assert rc == 0
    for f in ("fig2_fluid_distribution.png", "fig3_mode_amplitude.png", "M.csv", "report.md"):
        assert (tmp_path / f).stat().st_size > 0
    s = json.loads((tmp_path / "sph" / "summary.json").read_text())
    assert s["mode"] == "sph" and s["stable"] and s["M0"] == pytest.approx(0.00646, rel=0.03)
    rows = list(csv.reader(open(tmp_path / "M.csv")))
    assert rows[0] == ["t", "M_sph"] and len(rows) > 2


@pytest.mark.slow
def test_time_vs_error_quick_and_cache(tmp_path, capsys):
    tve = load("time_vs_error")
    args = ["--out", str(tmp_path), "--quick", "--cases", "taylor_green", "single_vortex", "kh_sph"]
    assert tve.main(args) == 0
    assert (tmp_path / "time_vs_error.png").exists()
    table = (tmp_path / "time_vs_error.csv").read_text().splitlines()
    assert len(table) >= 1 + 2 + 2 + 2
    capsys.readouterr()
    assert tve.main(args) == 0  # second run: everything cached
    assert "cached" in capsys.readouterr().out
    assert all(line.endswith("True") for line in
               (tmp_path / "time_vs_error.csv").read_text().splitlines()[1:])


@pytest.mark.slow
def test_stress_quick(tmp_path):
    st = load("stress")
    assert st.main(["--out", str(tmp_path), "--quick", "--methods", "sph"]) == 0
    assert (tmp_path / "stability_sph.png").exists()
    rows = list(csv.DictReader(open(tmp_path / "stress.csv")))
    assert rows and all(r["stable"] in ("True", "False") for r in rows)
    # every unstable run carries the solver's clean failure message
    assert all(r["failure"] for r in rows if r["stable"] == "False")


def test_coupled_disc_smoke(tmp_path):
    """A short run of the disc workflow: its outputs, and the rule switch it offers (the
    merge of close pairs) really switched off and restored."""
    disc = load("coupled_disc")
    from hybrid.coupling import exchange

    merge = exchange.merge_close
    assert disc.main(["--out", str(tmp_path), "--facets", "16", "--steps", "150"]) == 0
    for f in ("disc.png", "disc.csv", "disc.md"):
        assert (tmp_path / f).stat().st_size > 0
    rows = list(csv.DictReader(open(tmp_path / "disc.csv")))
    assert len(rows) == 150
    assert min(float(r["spacing"]) for r in rows) >= 0.5 * (1 - 1e-12)
    assert "| 16 | 7.7 |" in (tmp_path / "disc.md").read_text()
    on, off = disc.run_disc(16, 150, merge=True), disc.run_disc(16, 150, merge=False)
    assert on["info"]["merged_close"] > 0 and off["info"]["merged_close"] == 0
    assert exchange.merge_close is merge

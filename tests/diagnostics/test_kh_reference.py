"""The shipped Kelvin–Helmholtz reference: converged, used only where it applies."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from hybrid.diagnostics import kh_reference
from hybrid.diagnostics.kh_mode import growth_rate, mode_amplitude, mode_sums
from hybrid.errors import ConfigError
from hybrid.scenes import make
from hybrid.scenes.kelvin_helmholtz import kh_velocity_solenoidal
from hybrid.solver import Sample

ROOT = Path(__file__).resolve().parents[2]


def _script():
    spec = importlib.util.spec_from_file_location("kh_reference_script",
                                                  ROOT / "workflows" / "kh_reference.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_reference_is_converged_and_complete():
    ref = kh_reference.load()
    meta = ref.meta
    # two resolutions agree to 1e-3 relative in M(t) over the whole table
    assert meta["max_rel_diff_coarser"]
    assert max(meta["max_rel_diff_coarser"].values()) < 1e-3
    assert ref.t[0] == 0.0 and ref.t[-1] == pytest.approx(4.0)
    assert np.all(np.diff(ref.t) > 0)
    # the two interfaces are images of each other under (x, y) -> (x + L/2, -y)
    assert np.allclose(ref.M_upper, ref.M_lower, rtol=1e-6)
    # the growth fit of the table is the one recorded, and lies below the inviscid bound
    fit = growth_rate(ref.t, 0.5 * (ref.M_upper + ref.M_lower))
    assert fit == pytest.approx(ref.growth_rate, rel=1e-9)
    assert 3.2 < ref.growth_rate < 3.5327
    assert meta["max_div_initial"] < 1e-8


def test_error_is_zero_on_the_reference_and_scales_with_a_perturbation():
    ref = kh_reference.load()
    t = np.arange(0, 81) * 0.05
    M = np.interp(t, ref.t, ref.M_upper)
    assert ref.error(t, M) == pytest.approx(0.0, abs=1e-15)
    sel = t >= 0.5 - 1e-9
    expected = np.sqrt(np.mean((0.02 * M[sel]) ** 2)) / M[sel].max()
    assert ref.error(t, 1.02 * M) == pytest.approx(expected, rel=1e-12)
    assert np.isnan(ref.error(t[:5], M[:5]))  # never reaches t = 0.5


def test_reference_applies_only_to_its_own_problem():
    ref = kh_reference.load()
    for mode in ("sph", "vof", "coupled"):
        for initial in ("seed", "solenoidal"):
            sc = make("kelvin_helmholtz", {"mode": mode, "resolution": 36, "initial": initial})
            assert kh_reference.matches(sc, ref)
    # the compressible versions of the same problem are compared with its incompressible
    # limit; other density ratios, viscosities or other scenes are not
    assert kh_reference.matches(make("kelvin_helmholtz", {"mode": "sph", "resolution": 36,
                                                          "ma": 0.05}), ref)
    for changes in ({"density_ratio": 2.0}, {"re": 5e3}):
        sc = make("kelvin_helmholtz", {"mode": "sph", "resolution": 36, **changes})
        assert not kh_reference.matches(sc, ref)
    assert not kh_reference.matches(make("taylor_green", {"nx": 10}), ref)


def test_missing_reference_names_the_command(monkeypatch, tmp_path):
    monkeypatch.setattr(kh_reference, "CSV", tmp_path / "none.csv")
    kh_reference.load.cache_clear()
    try:
        with pytest.raises(ConfigError, match="make reference"):
            kh_reference.load()
    finally:
        kh_reference.load.cache_clear()


def test_script_mode_integral_matches_the_discrete_sums():
    """The reference's exact y-integration agrees with the midpoint sums the solvers
    use (second order) on a fine grid."""
    script = _script()
    n = 256
    x = np.arange(n) / n
    y = -1.0 + np.arange(2 * n) / n
    X, Y = np.meshgrid(x, y, indexing="ij")
    P = np.column_stack([X.ravel(), Y.ravel()])
    v = kh_velocity_solenoidal(P)[:, 1].reshape(n, 2 * n)
    exact = script.mode_integrals(v, 0.5)
    # midpoint sums on cell centres of a finer grid
    m = 1024
    xc = (np.arange(m) + 0.5) / m
    yc = -1.0 + (np.arange(2 * m) + 0.5) / m
    Xc, Yc = np.meshgrid(xc, yc, indexing="ij")
    Pc = np.column_stack([Xc.ravel(), Yc.ravel()])
    u = kh_velocity_solenoidal(Pc)
    smp = Sample(Pc, u, np.full(len(Pc), 1.0 / m**2), np.ones((len(Pc), 1)),
                 np.ones(len(Pc)), np.zeros(len(Pc)))
    discrete = mode_amplitude(mode_sums(smp, 0.5, 0.0, 1.0, 1.0))
    assert exact == pytest.approx(discrete, rel=1e-5)


def test_summary_carries_the_errors_only_for_the_reference_problem():
    from hybrid.diagnostics.kh_mode import KHMode

    ref = kh_reference.load()
    t = np.arange(0, 81) * 0.05
    series = {"t": list(t), "M_upper": list(1.01 * np.interp(t, ref.t, ref.M_upper)),
              "M_lower": list(np.interp(t, ref.t, ref.M_lower))}
    series["M"] = [0.5 * (a + b) for a, b in zip(series["M_upper"], series["M_lower"])]
    sc = make("kelvin_helmholtz", {"mode": "sph", "resolution": 36})
    out = KHMode(sc, None).finish(None, series)
    assert out["reference_growth_rate"] == ref.growth_rate
    assert out["M_error_upper"] == pytest.approx(
        ref.error(t, np.asarray(series["M_upper"])), rel=1e-12)
    assert 0.005 < out["M_error_upper"] < 0.01 and out["M_error_lower"] < 1e-12
    # a run that stops before t = 0.5 has no error, and is not given one
    short = {k: v[:8] for k, v in series.items()}
    out = KHMode(sc, None).finish(None, short)
    assert "M_error_upper" not in out and "reference_growth_rate" in out
    other = make("kelvin_helmholtz", {"mode": "sph", "resolution": 36, "density_ratio": 2.0})
    out = KHMode(other, None).finish(None, series)
    assert not {"M_error_upper", "M_error_lower", "reference_growth_rate"} & set(out)

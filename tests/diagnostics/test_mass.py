"""Mass bookkeeping: signed drift net of inflow, relative to the initial mass."""

import pytest

from hybrid.diagnostics.mass import mass_report


def test_drift_is_net_of_inflow_and_relative():
    r = mass_report({"water": 2.0, "air": 0.5}, {"water": 2.3, "air": 0.4},
                    {"water": 0.2, "air": -0.1})
    assert r["drift"]["water"] == pytest.approx(0.05)  # (2.3 - 2.0 - 0.2) / 2.0
    assert r["drift"]["air"] == pytest.approx(0.0, abs=1e-15)
    assert r["relative_error"] == {k: abs(v) for k, v in r["drift"].items()}
    assert r["initial"] == {"water": 2.0, "air": 0.5} and r["inflow"]["air"] == -0.1


def test_without_inflow_a_loss_is_negative_and_an_empty_fluid_absolute():
    r = mass_report({"water": 4.0, "air": 0.0}, {"water": 3.0, "air": 0.25})
    assert r["drift"] == {"water": -0.25, "air": 0.25}
    assert r["inflow"] == {"water": 0.0, "air": 0.0}
    # a fluid missing from the final masses has lost everything
    assert mass_report({"water": 1.0}, {})["drift"]["water"] == -1.0

"""Every stability check fails on purpose, with a clear message, and the last good
state comes back."""

import numpy as np
import pytest

from hybrid.errors import SolverFailure
from hybrid.sph import build
from helpers import box_scene


def _solver():
    s = build(box_scene(n=16, fluids=2, mu=0.01))
    for _ in range(2):
        s.advance(s.stable_dt())
    return s


def _snapshot(s):
    P = s.particles
    return P.x[: P.n].copy(), P.u[: P.n].copy(), P.rho[: P.n].copy()


NONFINITE = ("position", "velocity", "density")


@pytest.mark.parametrize("what,quantity", [
    ("u", NONFINITE), ("x", NONFINITE), ("rho_nan", NONFINITE),
    ("rho_high", ("density ratio",)), ("rho_low", ("density ratio",))])
def test_failure_paths(what, quantity):
    s = _solver()
    P = s.particles
    i = 37
    good = _snapshot(s)
    t_good, step_good = s.t, s.step_index
    dt = s.stable_dt()
    # corrupt the state so that the step produces the bad value for particle i
    if what == "u":
        P.u[i, 0] = np.nan
    elif what == "x":
        P.x[i, 1] = np.inf
    elif what == "rho_nan":
        P.rho[i] = np.nan
    elif what == "rho_high":
        P.rho[i] = 6.0 * s.rho0_f[P.fluid[i]]
    else:
        P.rho[i] = 0.1 * s.rho0_f[P.fluid[i]]
    s.refresh()
    with pytest.raises(SolverFailure) as e:
        s.advance(dt)
    msg = str(e.value)
    assert f"step {step_good + 1}" in msg and f"t={t_good + dt:.6g}" in msg
    assert e.value.quantity.startswith(quantity) and e.value.quantity in msg
    assert ("is not finite" in msg) == (quantity is NONFINITE)
    assert f"particle {e.value.particle}" in msg
    assert f"fluid {s.fluid_names[P.fluid[e.value.particle]]!r}" in msg
    assert e.value.step == step_good + 1
    if quantity is not NONFINITE:
        assert "physics.density_band" in msg
        lo, hi = s.band
        assert not (lo <= e.value.value <= hi)
    s.restore_last_good()
    x, u, rho = _snapshot(s)
    # the state at the start of the failed step (including the corruption) is back
    mask = np.ones(P.n, bool)
    mask[i] = False
    assert np.array_equal(x[mask], good[0][mask]) and np.array_equal(u[mask], good[1][mask])
    assert s.t == t_good and s.step_index == step_good


def test_restore_gives_pre_step_state_exactly():
    s = _solver()
    before = _snapshot(s)
    s.advance(s.stable_dt())
    s.restore_last_good()
    after = _snapshot(s)
    for a, b in zip(before, after):
        assert np.array_equal(a, b)


@pytest.mark.parametrize("dt", [0.0, -1e-3, float("nan"), float("inf")])
def test_bad_dt(dt):
    s = _solver()
    with pytest.raises(SolverFailure, match="time step"):
        s.advance(dt)


def test_blow_up_is_caught_not_propagated():
    """A far too large step: the density band or a NaN stops the run."""
    s = build(box_scene(n=16, fluids=1, mu=0.0))
    dt = 50 * s.stable_dt()
    with pytest.raises(SolverFailure):
        for _ in range(50):
            s.advance(dt)

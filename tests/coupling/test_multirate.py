"""Multi-rate coupled stepping: K SPH steps inside one outer (VoF) step.

Against an analytic outer flow the ghosts must see the outer state extrapolated in time,
the outer domain the time average of the segment states and the sum of the sub-steps'
masses; against the VoF the masses stay conserved to round-off and a resumed run is
the uninterrupted one.
"""

import dataclasses

import numpy as np
import pytest

from hybrid.coupling import build, check_substeps
from hybrid.coupling.outer import FieldOuter
from hybrid.coupling.testbed import field_stepper
from hybrid.errors import ConfigError
from hybrid.io.series import read_series
from hybrid.run import run
from hybrid.scene import Box, Domain, Fluid, Initial, Regions, Resolution, Scene, Time, \
    substeps_value
from hybrid.scenes import make

WATER = (Fluid("water", 1.0, 10.0, 7.0, 0.01),)


def test_substeps_take_auto_or_a_positive_integer():
    assert substeps_value("auto") == "auto" and substeps_value(" AUTO ") == "auto"
    assert substeps_value("4") == 4 and substeps_value(3) == 3
    for bad in ("0", "-1", "two", "", 0, -2, 2.5, True, None):
        with pytest.raises(ConfigError, match="substeps"):
            substeps_value(bad)
    with pytest.raises(ConfigError, match="substeps"):
        make("kelvin_helmholtz", {"substeps": "many"})
    scene = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 36})
    assert scene.time.substeps == "auto"
    for bad in (0, "4", 1.0):
        with pytest.raises(ConfigError, match="time.substeps"):
            scene.replace(time=dataclasses.replace(scene.time, substeps=bad)).validate()
    with pytest.raises(ConfigError, match="time.ghost_time"):
        make("kelvin_helmholtz", {"ghost_time": "predict"}).validate()


def test_a_fixed_dt_too_long_for_its_substeps_is_refused():
    scene = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 36, "substeps": "2"})
    fixed = scene.replace(time=dataclasses.replace(scene.time, dt=1e-2))
    with pytest.raises(ConfigError, match=r"substeps >= 10"):
        check_substeps(fixed, 1e-3)
    check_substeps(fixed.replace(time=dataclasses.replace(fixed.time, substeps=10)), 1e-3)
    check_substeps(fixed.replace(time=dataclasses.replace(fixed.time, substeps="auto")), 1e-3)
    check_substeps(scene, 1e-9)  # no fixed dt: the VoF step is at most K SPH steps


def _channel(substeps, p_of_t, **kw):
    """A periodic SPH strip y in [0.25, 0.75] against an outer flow with a uniform
    velocity across it and the pressure ``p_of_t(t)``."""
    nx = 20
    dx = 1.0 / nx
    U = 0.5
    scene = Scene(name="multirate-test", domain=Domain((0.0, 0.0), (1.0, 1.0), (True, True)),
                  fluids=WATER, initial=Initial("water", lambda x: np.tile([0.0, U], (len(x), 1))),
                  regions=Regions(sph=Box((0.0, 0.25), (1.0, 0.75))),
                  resolution=Resolution(dx=dx), time=Time(t_end=10.0))
    xs = (np.arange(nx) + 0.5) * dx
    r = np.concatenate([np.column_stack([xs, np.full(nx, 0.25)]),
                        np.column_stack([xs, np.full(nx, 0.75)])])
    n = np.concatenate([np.tile([0.0, 1.0], (nx, 1)), np.tile([0.0, -1.0], (nx, 1))])
    t = np.column_stack([n[:, 1], -n[:, 0]])
    outer = FieldOuter(p=lambda x, tt: np.full(len(x), p_of_t(tt)),
                       u=lambda x, tt: np.tile([0.0, U], (len(x), 1)),
                       alpha=lambda x, tt: np.ones((len(x), 1)), n_fluids=1,
                       m0=np.array([1.0]))
    return field_stepper(scene, outer, r, n, t, substeps=substeps, **kw)


def test_ghosts_see_the_outer_state_extrapolated_in_time(monkeypatch):
    """An outer pressure linear in time: from the second outer step on, the ghosts of
    every sub-step carry the outer pressure at that sub-step's start (extrapolation from
    the last two outer states is exact for a linear history); in the first outer step
    they carry its value at t_n."""
    beta = 0.3
    st = _channel(5, lambda tt: 0.01 + beta * tt)
    seen = []
    set_ghosts = st._set_ghosts

    def spy(p, u, a):
        seen.append((st.sph.t, float(p.min()), float(p.max())))
        set_ghosts(p, u, a)

    monkeypatch.setattr(st, "_set_ghosts", spy)
    for _ in range(3):
        st.advance(st.stable_dt())
    assert st.sph_steps == 15 and st.step_index == 3
    for k, (t_sub, lo, hi) in enumerate(seen):
        t_outer = seen[5 * (k // 5)][0]
        want = 0.01 + beta * (t_outer if k < 5 else t_sub)
        assert lo == pytest.approx(want, rel=1e-12) and hi == pytest.approx(want, rel=1e-12)
    assert seen[6][1] > seen[5][1]  # it moves within an outer step


def test_lagged_ghosts_hold_the_outer_state_of_the_step_start(monkeypatch):
    beta = 0.3
    st = _channel(5, lambda tt: 0.01 + beta * tt, ghost_time="lag")
    seen = []
    set_ghosts = st._set_ghosts
    monkeypatch.setattr(st, "_set_ghosts",
                        lambda p, u, a: (seen.append(float(p[0])), set_ghosts(p, u, a)))
    starts = []
    for _ in range(3):
        starts.append(st.t)
        st.advance(st.stable_dt())
    for k, p in enumerate(seen):
        assert p == pytest.approx(0.01 + beta * starts[k // 5], rel=1e-12)
    with pytest.raises(ValueError, match="ghost_time"):
        _channel(5, lambda tt: 0.0, ghost_time="predict")


def test_outer_gets_the_time_average_and_the_summed_mass(monkeypatch):
    """K = 4: the Dirichlet pressure handed over is the mean of the 4 sub-steps' segment
    pressures (per facet), and the mass the outer domain gives up is the sum of the 4
    exchanges; SPH + outer mass stays at round-off."""
    st = _channel(4, lambda tt: 0.01)
    m0 = sum(st.mass().values())
    states, masses = [], []
    step = st._sph_step

    def spy(dt, ghosts):
        out = step(dt, ghosts)
        states.append(out[0].copy())
        masses.append(st.exchange.dm.copy())
        return out

    monkeypatch.setattr(st, "_sph_step", spy)
    for _ in range(5):
        before = st.outer.given.copy()
        del states[:], masses[:]
        st.advance(st.stable_dt())
        assert len(states) == 4
        np.testing.assert_allclose(st.outer.interface["p"], np.mean(states, axis=0),
                                   rtol=1e-14, atol=1e-15)
        given = st.outer.given - before
        assert given == pytest.approx(np.sum(masses), rel=1e-12)
    assert abs(sum(st.mass().values()) - m0) <= 1e-14 * m0


@pytest.fixture(scope="module")
def kh_auto():
    scene = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 36})
    st = build(scene)
    m0 = st.mass()
    dts = []
    sph_step = st._sph_step
    sub = []

    def recorded(h, g):
        sub.append((h, st.sph.stable_dt()))
        return sph_step(h, g)

    st._sph_step = recorded
    for _ in range(3):
        dt = st.stable_dt()
        dts.append((dt, st.outer.stable_dt(), st.sph.stable_dt()))
        st.advance(dt)
    del st._sph_step
    return st, m0, (dts, sub)


def test_auto_fills_the_vof_step_with_whole_stable_sph_steps(kh_auto):
    from hybrid.coupling.stepper import COUPLED_ACOUSTIC_COURANT
    st, m0, (dts, sub) = kh_auto
    # the VoF's stable step or an acoustic Courant number of 0.8 on a facet (3 dx = L/12)
    assert st.acoustic_dt == pytest.approx(COUPLED_ACOUSTIC_COURANT * (1 / 12) / 10.0, rel=1e-12)
    K = []
    for dt, v, h in dts:
        # the longest whole number of SPH steps within the limit
        lim = min(v, st.acoustic_dt)
        assert dt <= lim and lim - dt < h
        K.append(round(dt / h))
        assert dt / h == pytest.approx(K[-1], abs=1e-9) and K[-1] >= 8
    # each planned step takes its K sub-steps, each the plan's or the stable step if
    # shorter, and reaches the time they sum to (here a little short of the plan: the
    # stable step falls by about 1e-4 per step)
    assert st.sph_steps == len(sub) == sum(K)
    k0 = 0
    for (dt, _, _), k in zip(dts, K):
        assert all(h == min(dt / k, stable) for h, stable in sub[k0:k0 + k])
        k0 += k
    assert st.t == pytest.approx(sum(h for h, _ in sub), rel=1e-14)
    assert st.t <= sum(dt for dt, _, _ in dts)
    assert st.sph.t == pytest.approx(st.t, rel=1e-12)
    assert st.counts()["sph_steps"] == st.sph_steps


def test_a_planned_step_ends_early_when_the_sph_step_falls(monkeypatch):
    """The SPH's stable step falls by 10 % after the third sub-step of a planned step of
    5: the step still takes 5 sub-steps, the rest at the shorter step, ends early by
    what they fell short, and the outer domain gets the average over the step taken.
    A step of any other length is advanced exactly, with as many sub-steps as it needs."""
    st = _channel("auto", lambda tt: 0.01)
    h = st.sph.stable_dt()
    monkeypatch.setattr(st, "acoustic_dt", 5.5 * h)
    monkeypatch.setattr(type(st.outer), "stable_dt", lambda self: 1.0)
    limit = [h]
    monkeypatch.setattr(st.sph, "stable_dt", lambda: limit[0])
    seen, states = [], []
    step = st._sph_step

    def spy(dt, ghosts):
        seen.append(dt)
        out = step(dt, ghosts)
        states.append(out[0].copy())
        if len(seen) == 3:
            limit[0] = 0.9 * h
        return out

    monkeypatch.setattr(st, "_sph_step", spy)
    dt = st.stable_dt()
    assert dt == pytest.approx(5 * h, rel=1e-14)
    st.advance(dt)
    assert len(seen) == 5 and seen[:3] == pytest.approx([h] * 3, rel=1e-14)
    assert seen[3:] == pytest.approx([0.9 * h] * 2, rel=1e-14)
    assert st.t == pytest.approx(4.8 * h, rel=1e-13) and st.sph.t == pytest.approx(st.t)
    w = np.array(seen) / sum(seen)
    np.testing.assert_allclose(st.outer.interface["p"],
                               np.einsum("k,ks->s", w, np.array(states)), rtol=1e-13)
    # not the planned length (an output time ahead): exactly, at the stable 0.9 h
    del seen[:]
    st.advance(2.0 * h)
    assert len(seen) == 3 and sum(seen) == pytest.approx(2.0 * h, rel=1e-14)
    assert st.t == pytest.approx(6.8 * h, rel=1e-13)


def test_multirate_kh_conserves_each_fluid(kh_auto):
    st, m0, _ = kh_auto
    m = st.mass()
    for k in m0:
        assert abs(m[k] - m0[k]) <= 1e-13 * m0[k]


def test_multirate_resume_is_bitwise(tmp_path):
    scene = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 36, "t_end": 0.2,
                                      "output_dt": 0.0, "series_dt": 0.0})
    # the same checkpoint schedule (a checkpoint sets the VoF's preconditioner up afresh)
    whole = run(scene, out=tmp_path / "whole", quiet=True, checkpoint_every=1)
    stopped = tmp_path / "stopped"
    # killed after step 2 (its checkpoint): step 3 extrapolates the ghosts from the
    # outer states of steps 1 and 2, which the checkpoint must carry
    run(scene, out=stopped, quiet=True, checkpoint_every=1, max_steps=2)
    resumed = run(scene, out=stopped, quiet=True, resume=True)
    assert resumed.summary["steps"] == whole.summary["steps"] >= 3
    assert read_series(stopped / "series.csv") == read_series(tmp_path / "whole" / "series.csv")
    a, b = whole.solver.sph.particles, resumed.solver.sph.particles
    assert a.n == b.n and np.array_equal(a.x[:a.n], b.x[:b.n])
    assert np.array_equal(whole.solver.outer.vof.alpha, resumed.solver.outer.vof.alpha)


def test_acoustic_length_is_the_facet_or_the_narrower_cell_across_it():
    from hybrid.coupling.stepper import coupled_width

    facet = np.full(4, 1.0 / 12)
    # a rectangle's width is its facet length up to round-off: the length, bit for bit
    assert coupled_width(facet, facet * (1 + 1e-15)) == facet.min()
    assert coupled_width(facet, facet * (1 - 1e-15)) == facet.min()
    assert coupled_width(facet, None) == facet.min()
    # a triangle is narrower: 2/3 of an equilateral triangle's height
    tri = facet * 2.0 / 3.0 * np.sqrt(3.0) / 2.0
    assert coupled_width(facet, np.r_[facet[:3], tri[3:]]) == tri[3]


@pytest.mark.parametrize("mode_cells", ["quad", "tri"])
def test_vof_facet_width_is_twice_the_centroid_distance(mode_cells):
    """Quads of the coupled KH strip: the facet length; its triangles: a third of it
    (two triangles per square, centroids at a third of the side from the facet)."""
    from hybrid.scenes import make

    sc = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 24})
    mesh = dataclasses.replace(sc.regions.mesh, params={**sc.regions.mesh.params,
                                                         "cell": mode_cells})
    st = build(dataclasses.replace(sc, regions=dataclasses.replace(sc.regions, mesh=mesh)),
               None)
    w = st.outer.facet_width()
    h = 3.0 / 24
    expect = h if mode_cells == "quad" else 2.0 * h / 3.0
    assert w.shape == (st.n_facets,) and np.allclose(w, expect, rtol=1e-12)

"""Surface tension (Adami, Hu & Adams 2010 CSF, ``hybrid/sph/surface_tension.py``):
the two compiled passes against the dense NumPy reference, the curvature of a
particle disc, the static droplet's Laplace jump and the term's wiring (off at
``sigma = 0``, the capillary step limit)."""

import dataclasses

import numpy as np
import pytest

from hybrid.scene import capillary_dt
from hybrid.sph import build
from hybrid.sph.particles import GHOST
from hybrid.sph.surface_tension import (CAPILLARY_SAFETY, CURVATURES, NORMALS,
                                          SurfaceTension)
from helpers import box_scene, jitter
import reference as ref

SIGMA = 0.7


def _with_sigma(sc, sigma=SIGMA):
    return sc.replace(physics=dataclasses.replace(sc.physics, surface_tension=sigma))


def _rates(s):
    cap = s.particles.capacity
    drho, du, ds = np.zeros(cap), np.zeros((cap, 2)), np.zeros((cap, 2))
    s._evaluate(1e-3, drho, du, ds, np.inf)
    return drho, du, ds


def _ghost_strip(s):
    """A coupled run's ghosts: the particles of the lowest quarter of the box."""
    P = s.particles
    n = P.n
    fl = P.kind[:n] == 0
    y = P.x[:n, 1]
    P.kind[:n][fl & (y < np.quantile(y[fl], 0.25))] = GHOST


@pytest.mark.parametrize("curvature,normal,ghosts",
                         [(c, "mean", False) for c in CURVATURES]
                         + [("corrected", nm, True) for nm in NORMALS])
@pytest.mark.parametrize("periodic,rho2", [((True, True), 2.0), ((True, False), 2.0),
                                           ((False, False), 50.0)])
def test_surface_tension_matches_reference(periodic, rho2, curvature, normal, ghosts):
    """Random two-fluid particles (jittered lattice, densities perturbed), with and
    without walls, with and without a band of coupling ghosts, for each normal: colour
    gradient, normals, curvature and the acceleration added to ``du`` equal the dense
    reference to round-off."""
    # one pressure term in both scenes, so that du differs by the capillary term only
    sc = box_scene(n=14, fluids=2, mu=0.01, periodic=periodic, rho2=rho2,
                   sph_pressure="symmetric")
    s = build(_with_sigma(sc))
    s.surface_tension = SurfaceTension(SIGMA, s.kernel, s.dx, s.particles.capacity, curvature,
                                       normal)
    jitter(s, 0.2, seed=3, drho=0.01)
    if ghosts:
        _ghost_strip(s)
    P = s.particles
    n = P.n
    _, du, _ = _rates(s)
    st = s.surface_tension
    g, nh, ok, kappa, acc = ref.surface_tension_reference(
        P.x[:n], P.rho[:n], P.V[:n], P.fluid[:n], P.kind[:n], tuple(s.nl.box),
        sc.resolution.kernel, s.kernel.H, s.dx, SIGMA, curvature, normal=normal)
    if ghosts:  # the ghosts have normals of their own, and no curvature
        gh = P.kind[:n] == GHOST
        assert ok[gh].sum() > 5 and not kappa[gh].any()
    assert ok.sum() > 50
    assert np.array_equal(st.ok[:n], ok)
    assert np.abs(st.grad_c[:n] - g).max() <= 1e-12 * np.abs(g).max()
    assert np.abs(st.n_hat[:n] - nh).max() <= 1e-12
    assert np.abs(st.kappa[:n] - kappa).max() <= 1e-10 * np.abs(kappa).max()
    # the same scene without surface tension: du differs by the reference acceleration
    s0 = build(sc)
    jitter(s0, 0.2, seed=3, drho=0.01)
    if ghosts:
        _ghost_strip(s0)
    _, du0, _ = _rates(s0)
    assert np.abs(du[:n] - du0[:n] - acc).max() <= 1e-10 * np.abs(acc).max()


def test_sigma_zero_builds_nothing_and_limits():
    sc = box_scene(n=14, fluids=2, mu=0.01)
    s0 = build(sc)
    assert s0.surface_tension is None and "dt_capillary" not in s0.dt_limits()
    assert "surface_tension" not in s0.describe()["terms"]
    s = build(_with_sigma(sc))
    lim = s.dt_limits()
    rho_mean = 0.5 * (sc.fluids[0].rho0 + sc.fluids[1].rho0)
    assert lim["dt_capillary"] == CAPILLARY_SAFETY * capillary_dt(rho_mean, s.dx, SIGMA)
    assert "surface_tension" in s.describe()["terms"]


def _ring_disc(r_dx: int, extra: int = 6):
    """A particle disc on concentric rings of spacing 1 (ring k at radius k + 1/2, about
    2 pi r particles, random phase): fluid 0 inside radius ``r_dx``, fluid 1 outside."""
    xs, fl = [], []
    for k in range(r_dx + extra):
        r = k + 0.5
        m = max(1, int(round(2 * np.pi * r)))
        a = np.random.default_rng(k).uniform(0, 2 * np.pi) + 2 * np.pi * np.arange(m) / m
        xs.append(np.column_stack([r * np.cos(a), r * np.sin(a)]))
        fl += [0 if r < r_dx else 1] * m
    return np.vstack(xs), np.array(fl, np.int32)


def _disc_curvature(r_dx: int, curvature: str, ratio: float = 1.0):
    from hybrid.sph.kernels import make_kernel
    from hybrid.sph.neighbours import NeighbourList
    from hybrid.sph.particles import Particles

    x, fl = _ring_disc(r_dx)
    n = len(x)
    P = Particles(n)
    P.append(x, np.zeros_like(x), np.where(fl == 0, 1.0, 1.0 / ratio), np.ones(n), fl, 0)
    P.V[:n] = 1.0
    k = make_kernel("quintic", 3.0)
    half = np.abs(x).max() + 4.0
    nl = NeighbourList(np.array([-half, -half]), np.array([half, half]), (False, False), k.H)
    nl.build(P.x, P.kind, n)
    st = SurfaceTension(1.0, k, 1.0, P.capacity, curvature)
    st.colour(P, nl, n)
    st.add_force(P, nl, n, np.zeros((P.capacity, 2)))
    d = np.hypot(*x.T) - r_dx
    band = (np.abs(d) < 1.0) & (st.ok[:n] > 0)
    return st.kappa[:n][band] * r_dx


def test_disc_curvature():
    """Disc of radius R = 20 dx (density ratio 1), particles within dx of the interface:
    the corrected estimate gives kappa R = 1.001 (mean; 0.976 to 1.057), eq. (20) as
    printed 1.037 (1.012 to 1.094), the bias of its scalar normalisation on the
    anisotropic band of particles with a normal (docs/method/sph.md)."""
    kr = _disc_curvature(20, "corrected")
    assert len(kr) > 100
    assert abs(kr.mean() - 1.0) <= 0.005
    assert np.abs(kr - 1.0).max() <= 0.07
    ka = _disc_curvature(20, "adami")
    assert 1.02 <= ka.mean() <= 1.05
    assert np.abs(ka - 1.0).max() <= 0.11


def test_disc_curvature_at_density_ratio_1000_is_that_of_ratio_1():
    """The normals come from the mean colour, the same for both phases: at density ratio
    1000 the band of particles with a normal is two-sided and the curvature is the one
    of ratio 1 to round-off (before, only the heavy phase had normals and the corrected
    estimate read kappa R = 1.056 at R = 20 dx, docs/method/sph.md)."""
    k1 = _disc_curvature(20, "corrected")
    k1000 = _disc_curvature(20, "corrected", ratio=1000.0)
    assert len(k1000) == len(k1)
    assert np.abs(k1000 - k1).max() <= 1e-12


def _droplet(resolution: int, tmp_path, **params) -> dict:
    from hybrid.run import run
    from hybrid.scenes import make

    sc = make("static_droplet", {"mode": "sph", "resolution": resolution, **params})
    res = run(sc, out=tmp_path, quiet=True)
    return res.summary


def _series(tmp_path, t_from: float) -> np.ndarray:
    import csv

    rows = list(csv.DictReader(open(tmp_path / "series.csv")))
    return np.array([float(r["dp_error"]) for r in rows if float(r["t"]) >= t_from])


@pytest.mark.parametrize("form, gas_ca", [("auto", (0.0, 1e-3)), ("symmetric", (1e-2, 1.0))])
def test_the_hu_adams_pressure_term_balances_the_force_at_density_ratio_1000(form, gas_ca):
    """The droplet at density ratio 1000 (D = 20 dx) starts at the Laplace pressure:
    with the Hu-Adams pressure term (the default with surface tension) the gas next to
    it stays at rest to the capillary number 1.9e-4 after 20 steps; with the symmetric
    term the jump and the force do not balance at the gas particles: 3.4e-2 (measured)."""
    from hybrid.run import build_solver
    from hybrid.scenes import make

    sc = make("static_droplet", {"mode": "sph", "resolution": 20, "density_ratio": 1000.0})
    sc = sc.replace(physics=dataclasses.replace(sc.physics, sph_pressure=form))
    s = build_solver(sc)
    for _ in range(20):
        s.advance(s.stable_dt())
    P = s.particles
    n = P.n
    gas = (P.kind[:n] == 0) & (P.fluid[:n] == 1)
    ca = np.hypot(P.u[:n, 0], P.u[:n, 1])[gas].max() * sc.fluids[0].mu / sc.physics.surface_tension
    assert gas_ca[0] < ca < gas_ca[1]


def test_static_droplet_20(tmp_path):
    """Laplace's law, D = 20 dx, density ratio 1, to t = 1 (4 capillary times
    sqrt(rho D^3/sigma)), with the Hu-Adams pressure term (the default with surface
    tension): measured dp error 0.19 % at the end, at most 1.9 % over t >= 0.5;
    capillary number 1.75e-3 at the end, 2.3e-3 at most (docs/method/sph.md)."""
    s = _droplet(20, tmp_path)
    assert s["stable"]
    assert s["dp_error"] <= 0.02
    assert _series(tmp_path, 0.5).max() <= 0.03
    assert s["ca_max"] <= 4e-3
    assert s["mass"]["relative_error"]["liquid"] <= 1e-14


@pytest.mark.slow
def test_static_droplet_40(tmp_path):
    """D = 40 dx, Hu-Adams pressure term: dp error 1.3 % at the end (the project's
    target is 3 %); capillary number 2.4e-3 at the end, 4.0e-3 at most, above the
    target 1e-3 (docs/validation/static_droplet.md; with the symmetric term 0.16 %,
    2.0e-3, 4.1e-3)."""
    s = _droplet(40, tmp_path)
    assert s["stable"]
    assert s["dp_error"] <= 0.02
    assert _series(tmp_path, 0.5).max() <= 0.03
    assert s["ca_max"] <= 6e-3

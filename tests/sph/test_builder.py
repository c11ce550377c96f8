"""Building only what the scene needs, the lattice, and the protocol methods."""

import meshio
import numpy as np
import pytest

from hybrid.errors import ConfigError
from hybrid.scene import Disc, Regions
from hybrid.scenes import make
from hybrid.sph import build
from hybrid.sph.particles import FLUID, GHOST, WALL
from helpers import box_scene


def test_single_fluid_inviscid_periodic_builds_minimal_terms():
    s = build(box_scene(n=12, fluids=1, mu=0.0))
    names = s.describe()["terms"]
    for absent in ("viscous", "rif", "gravity", "walls"):
        assert absent not in names
    assert not s.terms.multi and not s.terms.viscous and not s.terms.gravity
    assert not s.has_walls
    assert s.describe()["kinds"]["wall"] == 0 and s.describe()["kinds"]["ghost"] == 0


def test_viscosity_switch_off_builds_no_viscous_kernel():
    sc = box_scene(n=12, fluids=2, mu=0.01)
    import dataclasses

    sc2 = sc.replace(physics=dataclasses.replace(sc.physics, viscosity=False))
    assert build(sc).terms.viscous and not build(sc2).terms.viscous


def test_two_fluid_and_walls_build_their_terms():
    s = build(box_scene(n=12, fluids=2, mu=0.01, gravity=(0, -1), periodic=(True, False)))
    names = s.describe()["terms"]
    for present in ("viscous", "rif", "gravity", "walls", "pressure_tic", "density_diffusion"):
        assert present in names
    P = s.particles
    w = P.kind[: P.n] == WALL
    # walls only below and above (x periodic): 3 layers of 12 on each side
    assert w.sum() == 2 * 3 * 12
    assert (P.x[: P.n][w][:, 1] < 0).sum() == 36


def test_kernels_specialised_and_cached():
    a = build(box_scene(n=12, fluids=1))
    b = build(box_scene(n=14, fluids=1))
    c = build(box_scene(n=12, fluids=2, mu=0.1))
    assert a.rates is b.rates and a.rates is not c.rates


def test_lattice_mass_velocity_and_pressure_init():
    s = build(make("taylor_green", {"nx": 20}))
    P = s.particles
    assert P.n == 400 and s.counts() == {"n_particles": 400, "n_cells": 0}
    x = P.x[: P.n]
    assert np.allclose(np.sort(np.unique(np.round(x[:, 0], 12))), (np.arange(20) + 0.5) / 20)
    assert np.allclose(P.m[: P.n], P.rho[: P.n] * s.dx**2, rtol=0, atol=1e-15)
    assert np.allclose(s.sample().p, 0.25 * (np.cos(4 * np.pi * x[:, 0]) + np.cos(4 * np.pi * x[:, 1])),
                       atol=1e-10)
    assert np.allclose(P.u[: P.n, 0], np.sin(2 * np.pi * x[:, 0]) * np.cos(2 * np.pi * x[:, 1]))


def test_disc_region_and_protocol(tmp_path):
    sc = box_scene(n=20, fluids=2, periodic=(True, True))
    sc = sc.replace(regions=Regions(sph=Disc((0.5, 0.5), 0.3)))
    s = build(sc)
    smp = s.sample()
    assert np.all(np.hypot(smp.x[:, 0] - 0.5, smp.x[:, 1] - 0.5) < 0.3)
    assert smp.alpha.shape == (len(smp.x), 2) and np.all(smp.alpha.sum(axis=1) == 1)
    assert np.allclose(smp.volume, s.dx**2)
    m = s.mass()
    assert abs(sum(m.values()) - float(np.sum(smp.rho * smp.volume))) < 1e-12
    s.write_fields(tmp_path, 3)
    mesh = meshio.read(tmp_path / "particles_00003.vtu")
    assert len(mesh.points) == s.particles.n
    for k in ("u", "rho", "p", "fluid", "kind"):
        assert k in mesh.point_data


def test_ghosts_take_part_and_append_grows():
    s = build(box_scene(n=12, fluids=1))
    P = s.particles
    cap = P.capacity
    n0 = P.n
    sl = P.append(np.array([[0.5, 0.5 + 0.01]]), np.array([[1.0, 0.0]]), np.array([1.2]),
                  np.array([s.dx**2]), np.array([0], np.int32), GHOST)
    assert P.capacity == cap and P.n == n0 + 1 and sl == slice(n0, n0 + 1)
    s.invalidate_neighbours()
    s.refresh()
    st = s.particles
    k = n0
    # the ghost is in the lists of nearby fluid particles and changes their rates
    nb = {int(j) for i in range(n0) for j in s.nl.neighbours(i)}
    assert k in nb
    P.reserve(cap * 2)
    s.invalidate_neighbours()
    s.refresh()
    s.advance(s.stable_dt())
    assert s.particles.kind[k] == GHOST and np.allclose(P.x[k], [0.5, 0.51])
    assert (P.kind[: P.n] == FLUID).sum() == n0


def test_too_many_ranks_rejected():
    """Slabs thinner than the halo width H + skin are refused, naming the limit."""
    class Comm:
        size = 20
        rank = 0

    with pytest.raises(ConfigError, match=r"ranks = 20 is not allowed.*at most 3 ranks"):
        build(box_scene(n=12), Comm())


@pytest.mark.parametrize("ratio", [1.0, 2.0])
def test_kelvin_helmholtz_sph_two_fluids_periodic(ratio):
    sc = make("kelvin_helmholtz", {"mode": "sph", "resolution": 30, "density_ratio": ratio})
    s = build(sc)
    assert s.terms.multi and s.terms.viscous and not s.has_walls
    assert s.counts()["n_particles"] == 30 * 60
    m0 = s.mass()
    assert abs(m0["inner"] - ratio * 1.0) < 1e-12 and abs(m0["outer"] - 1.0) < 1e-12
    for _ in range(20):
        s.advance(s.stable_dt())
    smp = s.sample()
    assert np.all((smp.x[:, 1] >= -1.0) & (smp.x[:, 1] < 1.0))
    assert s.mass() == m0


def test_ghost_density_set_from_outside_enters_the_next_step():
    """The coupling sets ghost densities between steps without calling refresh():
    the step must use the new ghost pressure."""
    s = build(box_scene(n=12, fluids=1))
    P = s.particles
    n0 = P.n
    P.append(np.array([[0.5, 0.51]]), np.zeros((1, 2)), np.array([1.0]),
             np.array([s.dx**2]), np.array([0], np.int32), GHOST)
    s.invalidate_neighbours()
    s.refresh()
    P.rho[n0] = 1.05  # from outside, no refresh
    s.advance(1e-4)
    from hybrid.eos import pressure

    assert P.p[n0] == pressure(1.05, 1.0, 10.0, 7.0)


def test_the_pressure_form_follows_surface_tension_unless_chosen():
    """``sph_pressure="auto"``: Hu & Adams with surface tension (without TIC), the
    symmetric form with TIC otherwise; a chosen form is built as chosen; an unknown one
    is refused."""
    import dataclasses

    from hybrid.sph.builder import terms_for

    def with_(sc, **kw):
        return sc.replace(physics=dataclasses.replace(sc.physics, **kw))

    plain = box_scene(n=12, fluids=2, mu=0.01)
    assert not terms_for(plain).hu_adams and terms_for(plain).tic
    st = with_(plain, surface_tension=0.1)
    assert terms_for(st).hu_adams and not terms_for(st).tic
    assert "pressure_hu_adams" in build(st).describe()["terms"]
    assert not terms_for(with_(st, sph_pressure="symmetric")).hu_adams
    assert terms_for(with_(plain, sph_pressure="hu_adams")).hu_adams
    with pytest.raises(ConfigError, match="sph_pressure"):
        with_(plain, sph_pressure="balanced").validate()

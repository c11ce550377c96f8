"""The benchmark entry points return the figures `hybrid bench sph` prints."""

import json

import pytest

from hybrid.sph.bench import bench, skip_bench


def test_bench_tg_fields():
    r = bench(n_particles=900, steps=3, case="tg", term_split_on=True)
    json.dumps(r)
    assert r["n_particles"] == 900 and r["steps"] == 3
    assert r["particle_steps_per_s"] > 0 and r["threads"] >= 1
    assert 20 < r["neighbour_pairs_per_particle"] < 32  # pi (H/dx)^2 = 28.3 on a lattice
    assert "viscous" not in r["terms"] and "rif" not in r["terms"]
    assert set(r["time_split_s"]) >= {"neighbours", "rates", "update"}
    assert "shifting_s" in r["term_split_s"] and "viscous_s" not in r["term_split_s"]


def test_bench_kh_and_skip():
    r = bench(n_particles=1800, steps=2, case="kh", term_split_on=False)
    assert r["n_particles"] == 30 * 60 and "viscous" in r["terms"] and "rif" in r["terms"]
    s = skip_bench(n_particles=900, steps=2)
    assert "viscous" not in s["single_fluid_inviscid"]["terms"]
    assert "viscous" in s["two_fluid_viscous"]["terms"]
    assert s["cost_ratio_two_fluid_viscous_over_single_inviscid"] > 0


@pytest.mark.mpi
def test_bench_kh_on_the_ranks_reports_ranks_and_comm():
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    r = bench(n_particles=2592, steps=3, case="kh", term_split_on=False, comm=comm)
    json.dumps(r)
    assert r["ranks"] == comm.size and r["n_particles"] == 2 * 36 * 36
    assert r["particle_steps_per_s"] > 0
    assert 20 < r["neighbour_pairs_per_particle"] < 32
    if comm.size > 1:
        assert "comm" in r["time_split_s"] and len(r["time_split_per_rank_s"]) == comm.size
        assert 0 < r["comm_fraction"] < 1
        # 2 periodic ranks: each sends both its edges, ~ 2 * 2 * 4 rows of 36 particles,
        # 7 doubles each (one update per stage, two stages)
        assert r["halo_particles"] > 0
        per_stage = r["halo_particles"] * 7 * 8
        assert 2 * per_stage <= r["bytes_per_step"] <= 2.5 * per_stage


def test_kh_wide_is_a_square_of_the_kh_lattice():
    """The weak reference: the KH box two periods wide, (2L/dx)^2 particles, the same
    terms as the KH box."""
    from hybrid.sph.bench import _kh_scene, _kh_wide_scene

    w = _kh_wide_scene(14400)
    k = _kh_scene(28800)
    assert w.resolution.dx == pytest.approx(2.0 / 120) and k.resolution.dx == pytest.approx(1 / 120)
    r = bench(n_particles=3600, steps=2, case="kh_wide", term_split_on=False)
    assert r["n_particles"] == 3600
    assert r["terms"] == bench(n_particles=1800, steps=1, case="kh", term_split_on=False)["terms"]

"""The benchmark entry points return the figures `hybrid bench sph` prints."""

import json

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

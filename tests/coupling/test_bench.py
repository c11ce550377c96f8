"""``hybrid bench coupled`` at a tiny size: the split adds up and the counts are the
scene's (the benchmark the coupled speed is reported with, docs/benchmarks.md)."""

from hybrid.coupling.bench import bench


def test_coupled_bench_reports_a_consistent_split():
    out = bench(resolution=24, steps=3)
    split = out["coupled_split_s"]
    assert set(split) == {"sph", "coupling", "outer"} and min(split.values()) > 0
    assert 0 < out["coupling_overhead"] < 1
    assert abs(sum(split.values()) + out["coupled_other_s"] - out["coupled_wall_s"]) < 1e-9
    assert out["sph_n_particles"] == 24 * 48 and out["coupled_n_particles"] == 24 * 12
    # the coupled SPH also sums over the ghosts: 3 rows (H = 3 dx) on each side of the
    # two coupled boundaries
    assert out["coupled_n_sph_rows"] == 24 * 12 + 2 * 3 * 24
    assert out["sph_n_sph_rows"] == out["sph_n_particles"]
    assert out["speedup_coupled_over_sph"] > 0 and out["n_cells"] > 0

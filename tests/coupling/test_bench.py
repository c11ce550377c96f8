"""``hybrid bench coupled`` at a tiny size: the split adds up and the counts are the
scene's (the benchmark the coupled speed is reported with, docs/benchmarks.md)."""

from hybrid.coupling.bench import bench
from hybrid.io.bench_page import coupled_row


def test_coupled_bench_reports_a_consistent_split():
    out = bench(resolution=24, steps=30)
    assert out["schemes"] == ["auto", "1"]
    for key in ("coupled", "coupled_1"):
        split = out[f"{key}_split_s"]
        assert set(split) == {"sph", "coupling", "outer"} and min(split.values()) > 0
        assert 0 < out[f"{key}_coupling_overhead"] < 1
        assert abs(sum(split.values()) + out[f"{key}_other_s"] - out[f"{key}_wall_s"]) < 1e-9
        assert out[f"{key}_sph_steps"] >= 30
        assert out[f"{key}_n_particles"] == 24 * 12
        # the coupled SPH also sums over the ghosts: 3 rows (H = 3 dx) on each side of
        # the two coupled boundaries
        assert out[f"{key}_n_sph_rows"] == 24 * 12 + 2 * 3 * 24
        assert out[f"speedup_{key}_over_sph"] > 0
    # single-rate: one VoF step per SPH step; multi-rate: several SPH steps per VoF step
    assert out["coupled_1_vof_steps"] == out["coupled_1_sph_steps"]
    assert out["coupled_vof_steps"] * 5 <= out["coupled_sph_steps"]
    assert out["sph_n_particles"] == 24 * 48 and out["sph_n_sph_rows"] == out["sph_n_particles"]
    assert out["n_cells"] > 0
    row = coupled_row("KH", out)
    assert row["speed-up per simulated time (auto / 1)"].count("x") == 2


def test_coupled_bench_takes_the_band():
    """The wider band ``L/2 ± 0.375 L`` holds 0.75 L of the height instead of 0.5 L."""
    out = bench(resolution=24, steps=5, schemes=("auto",), band_half_width=0.375)
    assert out["band_half_width"] == 0.375
    assert out["coupled_n_particles"] == 24 * 18

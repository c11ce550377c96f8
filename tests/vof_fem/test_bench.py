"""``hybrid bench vof``: the figures are there and consistent."""

import pytest

from hybrid.vof_fem.bench import bench


@pytest.mark.mpi
@pytest.mark.parametrize("case", ["kh", "vortex"])
def test_bench_reports_throughput_and_split(case):
    out = bench(n=16, steps=3, case=case)
    assert out["n_cells"] == (512 if case == "kh" else 256)
    assert out["cell_steps_per_s"] == pytest.approx(out["n_cells"] * 3 / out["wall_s"])
    parts = [out[f"{k}_s"] for k in ("reconstruction", "advection", "assembly", "solve",
                                     "momentum")]
    assert all(p >= 0 for p in parts) and sum(parts) <= out["wall_s"] * 1.01
    if case == "kh":
        assert out["ksp_iterations"] >= 3 and out["solve_s"] > 0
    else:
        assert out["ksp_iterations"] == 0 and out["solve_s"] == 0.0

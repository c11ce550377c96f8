"""The scaling study: runs parsed and interleaved, speed-ups and weak-scaling ratios from
the runs' times, the concurrent pair, the weak reference's lattice."""

import pytest


def test_scaling_parses_the_runs(monkeypatch):
    """``scaling`` keeps the fastest repeat of each configuration and forms the
    speed-up, the weak cost ratio and the hardware floor from them."""
    from hybrid.sph import scaling as S

    walls = {(1, 1000, "kh"): [2.0, 1.8], (2, 1000, "kh"): [1.2, 1.0],
             (1, 500, "kh_wide"): [1.0, 0.9]}
    pairs = [[1.1, 0.95], [0.97, 0.96]]
    calls = []

    def fake(ranks, n, steps, case="kh"):
        calls.append((ranks, n, case))
        w = walls[(ranks, n, case)].pop(0)
        return {"ranks": ranks, "n_particles": n, "steps": steps, "wall_s": w, "case": case,
                "particle_steps_per_s": n * steps / w, "load_before": 0.5}

    def fake_pair(n, steps, case="kh_wide"):
        w = pairs.pop(0)
        return {"ranks": 1, "copies": 2, "case": case, "n_particles": n, "steps": steps,
                "wall_s": max(w), "wall_s_each": w, "particle_steps_per_s": n * steps / max(w),
                "load_before": 0.25}

    monkeypatch.setattr(S, "run_ranks", fake)
    monkeypatch.setattr(S, "run_pair", fake_pair)
    r = S.scaling(n_particles=1000, steps=10, repeats=2)
    # interleaved repeat by repeat
    assert calls == [(1, 1000, "kh"), (2, 1000, "kh"), (1, 500, "kh_wide")] * 2
    assert r["strong_speedup"] == pytest.approx(1.8 / 1.0)
    # core time per particle-step: 2 ranks x 1.0 s / 1000 against 1 x 0.9 s / 500
    assert r["weak_cost_ratio"] == pytest.approx((2 * 1.0 / 1000) / (0.9 / 500))
    # the better pair is the second (its slower copy 0.97 s), against 0.9 s alone
    assert r["weak_floor_ratio"] == pytest.approx(0.97 / 0.9)
    assert r["weak_over_floor"] == pytest.approx(r["weak_cost_ratio"] / (0.97 / 0.9))
    assert r["runs"]["1_rank_N"]["wall_s_all"] == [2.0, 1.8]
    assert r["runs"]["concurrent_pair"]["wall_s_each"] == [0.97, 0.96]
    # medians of two repeats: the means
    assert r["strong_speedup_median"] == pytest.approx(1.9 / 1.1)
    assert r["weak_floor_ratio_median"] == pytest.approx(((1.1 + 0.97) / 2) / 0.95)


def test_scaling_pair_runs_two_processes_at_one_barrier():
    """Two real independent 1-rank runs: both time the same steps after the barrier."""
    from hybrid.sph.scaling import run_pair

    r = run_pair(3600, 3, "kh_wide")
    assert r["copies"] == 2 and len(r["wall_s_each"]) == 2
    assert r["n_particles"] == 3600 and r["wall_s"] == max(r["wall_s_each"]) > 0

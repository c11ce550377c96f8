"""Cached workflow runs: reused when there, resumed from a checkpoint when killed."""

import json

from hybrid.io.cache import cache_folder, run_cached
from hybrid.run import run
from hybrid.scenes import make


def test_a_cached_run_is_reused_and_a_killed_one_resumes(tmp_path):
    scene = make("taylor_green", {"nx": 16, "t_end": 0.1})
    folder = cache_folder(scene, tmp_path)
    # a run killed after its checkpoint at step 10: checkpoint on disk, no summary
    run(scene, out=folder, quiet=True, checkpoint_every=10, max_steps=15)
    (folder / "summary.json").unlink()
    said: list[str] = []
    resumed, series, cached = run_cached(scene, tmp_path, log=said.append,
                                         checkpoint_every=10)
    assert not cached and said and said[0].startswith("  resuming") and "step 10" in said[0]
    whole = run(scene, quiet=True)
    assert series == whole.series
    assert resumed["steps"] == whole.summary["steps"]
    again, series2, cached = run_cached(scene, tmp_path, log=said.append)
    assert cached and said[-1].startswith("  cached") and series2 == series
    assert again == json.loads((folder / "summary.json").read_text())

"""Results cached by scene hash and package source hash (workflows rerun only what changed).

A long run in a workflow can be given a checkpoint schedule: killed, it resumes from
its last checkpoint the next time the workflow asks for it.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from hybrid.io.series import read_series


def cache_folder(scene: Any, root: Path | str) -> Path:
    """``root/<name>-<scene hash>-<source hash>``: where ``scene``'s cached run lives.

    The source hash (:func:`hybrid.io.provenance.source_hash`) covers the package only, so
    a cached result is reused across commits that do not change the numerics.
    """
    from hybrid.io.provenance import source_hash

    return Path(root) / f"{scene.name}-{scene.hash()}-{source_hash()}"


def run_cached(scene: Any, root: Path | str, force: bool = False, quiet: bool = True,
               log: Any = print, checkpoint_every: int | None = None,
               ) -> tuple[dict[str, Any], dict[str, list[float]], bool]:
    """Run ``scene`` into :func:`cache_folder` unless a summary is there.

    With ``checkpoint_every`` the run writes its state every this many steps, and a
    folder that holds a checkpoint but no summary (a killed run) is resumed from it
    rather than started again (``force`` starts again). Returns
    ``(summary, series, cached)``; says so when a cached result is used or resumed.
    """
    from hybrid.io import checkpoint
    from hybrid.run import run

    folder = cache_folder(scene, root)
    summary_path = folder / "summary.json"
    if summary_path.exists() and not force:
        log(f"  cached: {scene.name} {dict(scene.params)} ({folder.name})")
        return (json.loads(summary_path.read_text()), read_series(folder / "series.csv"), True)
    resume = False
    if checkpoint_every and not force and (folder / "checkpoint" / "meta.json").exists():
        meta = checkpoint.read_meta(folder)
        log(f"  resuming: {scene.name} {dict(scene.params)} at step {meta['step']} "
            f"({folder.name})")
        resume = True
    result = run(scene, out=folder, quiet=quiet, checkpoint_every=checkpoint_every,
                 resume=resume)
    return result.summary, result.series, False

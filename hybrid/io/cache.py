"""Results cached by scene hash and code version (workflows rerun only what changed)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from hybrid.io.series import read_series


def run_cached(scene: Any, root: Path, force: bool = False, quiet: bool = True,
               log: Any = print) -> tuple[dict[str, Any], dict[str, list[float]], bool]:
    """Run ``scene`` into ``root/<hash>-<code version>`` unless a summary is there.

    Returns ``(summary, series, cached)``; says so when a cached result is used.
    """
    from hybrid.run import code_version, run

    folder = Path(root) / f"{scene.name}-{scene.hash()}-{code_version()}"
    summary_path = folder / "summary.json"
    if summary_path.exists() and not force:
        log(f"  cached: {scene.name} {dict(scene.params)} ({folder.name})")
        return (json.loads(summary_path.read_text()), read_series(folder / "series.csv"), True)
    result = run(scene, out=folder, quiet=quiet)
    return result.summary, result.series, False

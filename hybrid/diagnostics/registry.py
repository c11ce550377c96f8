"""Registry of a scene's own analyses (``Scene.analysis`` names them).

An analysis is a class registered with ``@analysis(name)``::

    @analysis("kh_mode")
    class KHMode:
        def __init__(self, scene, comm): ...
        def record(self, solver) -> dict[str, float]:   # one row of series.csv
        def finish(self, solver, series: dict[str, list[float]]) -> dict:  # summary.json

``record`` is called at t = 0 and at every series time; ``finish`` once at the end (also
after a failure, with what was recorded). Values must be identical on every rank
(reduce with ``comm.allreduce``).
"""

from __future__ import annotations

from typing import Any, Callable

ANALYSES: dict[str, type] = {}


def analysis(name: str) -> Callable[[type], type]:
    def deco(cls: type) -> type:
        if name in ANALYSES:
            raise RuntimeError(f"analysis {name!r} registered twice")
        ANALYSES[name] = cls
        return cls

    return deco


def build(scene: Any, comm: Any) -> list[Any]:
    from hybrid.errors import ConfigError

    out = []
    for name in scene.analysis:
        if name not in ANALYSES:
            raise ConfigError(f"analysis = {name!r} is unknown; known: {sorted(ANALYSES)}")
        out.append(ANALYSES[name](scene, comm))
    return out

"""The registry of analyses: every registered entry builds from a scene that names it,
an unknown name is refused, a name cannot be registered twice."""

from types import SimpleNamespace

import pytest

import hybrid.diagnostics  # noqa: F401  (registers every analysis)
from hybrid.diagnostics.registry import ANALYSES, analysis, build
from hybrid.errors import ConfigError


def test_the_shipped_analyses_are_registered():
    assert {"kh_mode", "tg_decay", "shape_error", "hydrostatic_pressure",
            "pressure_profile"} <= set(ANALYSES)
    for cls in ANALYSES.values():
        assert callable(getattr(cls, "record")) and callable(getattr(cls, "finish"))


def test_build_in_the_scenes_order_and_refuse_unknown():
    @analysis("_probe_a")
    class A:
        def __init__(self, scene, comm):
            self.scene, self.comm = scene, comm

    @analysis("_probe_b")
    class B(A):
        pass

    try:
        scene = SimpleNamespace(analysis=("_probe_b", "_probe_a"))
        built = build(scene, "comm")
        assert [type(b) for b in built] == [B, A] and built[0].comm == "comm"
        with pytest.raises(ConfigError, match="'nope' is unknown"):
            build(SimpleNamespace(analysis=("nope",)), None)
        with pytest.raises(RuntimeError, match="registered twice"):
            analysis("_probe_a")(A)
    finally:
        ANALYSES.pop("_probe_a", None)
        ANALYSES.pop("_probe_b", None)

"""The scene registry: every registered scene builds from its defaults into a valid,
hashable scene; ``--set`` values are typed by the scene's signature; unknown names and
keys are refused naming what is allowed."""

import pytest

import hybrid.scenes  # noqa: F401  (registers every scene)
from hybrid.errors import ConfigError
from hybrid.scenes.registry import SCENES, describe, make, parameters, parse_value


@pytest.mark.parametrize("name", sorted(SCENES))
def test_every_scene_builds_from_its_defaults(name):
    sc = make(name)
    assert sc.name == name and describe(name)
    assert sc.params == {k: p.default for k, p in parameters(name).items()}
    assert sc.hash() == make(name).hash()  # deterministic


@pytest.mark.parametrize("name", sorted(SCENES))
def test_every_key_is_typed_and_changes_the_hash(name):
    """Each numeric key parses from text to its type; changing the first one changes the
    scene's hash (the parameters are part of what identifies a result)."""
    params = parameters(name)
    for key, p in params.items():
        if isinstance(p.default, bool) or not isinstance(p.default, (int, float)):
            continue
        assert type(parse_value(name, key, str(p.default))) is type(p.default)
    key = next(k for k, p in params.items()
               if isinstance(p.default, (int, float)) and not isinstance(p.default, bool))
    p = params[key]
    bumped = p.default * 2 if p.default else (1 if isinstance(p.default, int) else 0.5)
    assert make(name, {key: bumped}).hash() != make(name).hash()


def test_unknown_scene_key_and_bad_values_are_refused():
    with pytest.raises(ConfigError, match="known scenes"):
        make("no_such_scene")
    with pytest.raises(ConfigError, match="allowed keys"):
        make("taylor_green", {"nz": 3})
    with pytest.raises(ConfigError, match="allowed keys"):
        parse_value("taylor_green", "nz", "3")
    with pytest.raises(ConfigError, match="type int"):
        parse_value("taylor_green", "nx", "3.5")

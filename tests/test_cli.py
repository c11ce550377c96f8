import json
import subprocess
import sys

import pytest

from hybrid.cli import main
from hybrid.scenes import SCENES, make, parameters, parse_value
from hybrid.errors import ConfigError


def hybrid(*args):
    return subprocess.run([sys.executable, "-m", "hybrid.cli", *args], capture_output=True,
                          text=True, timeout=120)


def test_list_names_every_scene():
    out = hybrid("list")
    assert out.returncode == 0
    for name in SCENES:
        assert name in out.stdout


def test_version():
    out = hybrid("--version")
    assert out.returncode == 0 and "hybrid" in out.stdout


def test_unknown_set_key_is_one_line_exit_2():
    out = hybrid("run", "kelvin_helmholtz", "--set", "nosuchkey=1")
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "nosuchkey" in lines[0] and "Traceback" not in out.stderr


def test_wrong_type_is_one_line_exit_2():
    out = hybrid("run", "kelvin_helmholtz", "--set", "resolution=fine")
    assert out.returncode == 2
    assert len(out.stderr.strip().splitlines()) == 1 and "int" in out.stderr


def test_bad_value_is_one_line_exit_2():
    out = hybrid("run", "kelvin_helmholtz", "--set", "mode=lattice")
    assert out.returncode == 2 and "mode" in out.stderr and "Traceback" not in out.stderr


def test_unknown_scene_exit_2():
    assert main(["run", "no_such_scene"]) == 2


def test_debug_shows_traceback():
    out = hybrid("--debug", "run", "kelvin_helmholtz", "--set", "nosuchkey=1")
    assert out.returncode != 0 and "Traceback" in out.stderr


@pytest.mark.parametrize("name", sorted(SCENES))
def test_every_scene_builds_and_validates_with_defaults(name):
    scene = make(name)
    scene.validate(check_mesh=False)
    assert set(scene.params) == set(parameters(name))


def test_parse_value_types():
    assert parse_value("kelvin_helmholtz", "resolution", "60") == 60
    assert parse_value("kelvin_helmholtz", "density_ratio", "2") == 2.0
    with pytest.raises(ConfigError):
        parse_value("kelvin_helmholtz", "density_ratio", "two")

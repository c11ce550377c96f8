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


SCENE_FILE = '''
import numpy as np
from hybrid.scene import Box, Domain, Fluid, Initial, Regions, Resolution, Scene, Time
from hybrid.scenes import scene


@scene("{name}")
def tank(t_end: float = 0.01, nx: int = 24) -> Scene:
    """A box of water at rest (a user's scene file)."""
    return Scene(name="{name}", domain=Domain((0.0, 0.0), (1.0, 1.0), (True, True)),
                 fluids=(Fluid("water", 1.0, 10.0, 7.0, 0.01),),
                 initial=Initial("water", lambda x: np.zeros((len(x), 2))),
                 regions=Regions(sph=Box((0.0, 0.0), (1.0, 1.0))),
                 resolution=Resolution(dx=1.0 / nx), time=Time(t_end=t_end))
'''


def test_run_a_scene_from_the_users_file(tmp_path):
    f = tmp_path / "case.py"
    f.write_text(SCENE_FILE.format(name="user_tank"))
    out = hybrid("run", str(f), "--set", "nx=20", "--out", str(tmp_path / "r"), "--quiet")
    assert out.returncode == 0, out.stderr
    s = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert s["scene"] == "user_tank" and s["n_particles"] == 400 and s["stable"]
    out = hybrid("run", f"{f}:user_tank", "--out", str(tmp_path / "r2"), "--quiet")
    assert out.returncode == 0, out.stderr


@pytest.mark.parametrize("text, target, match", [
    (None, "{d}/none.py", "no such Python file"),
    ("x = 1\n", "{d}/case.py", "registers no scene"),
    ("raise ValueError('boom')\n", "{d}/case.py", "fails to load: ValueError: boom"),
    (SCENE_FILE.format(name="user_tank2"), "{d}/case.py:other", "has no scene 'other'"),
])
def test_bad_scene_files_are_one_line_exit_2(tmp_path, text, target, match):
    if text is not None:
        (tmp_path / "case.py").write_text(text)
    out = hybrid("run", target.format(d=tmp_path))
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and match in lines[0], out.stderr

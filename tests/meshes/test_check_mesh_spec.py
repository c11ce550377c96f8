"""``check_mesh_spec`` as ``Scene.validate()`` calls it."""

from __future__ import annotations

import gmsh
import numpy as np
import pytest

import meshes
from hybrid.errors import ConfigError
from hybrid.scene import (
    Box, Disc, Domain, Fluid, Initial, MeshSpec, Regions, Resolution, Scene, Time,
)
from meshes import disc_hole
from meshes._session import is_initialized

DX = 1.0 / 60


def _scene(sph, spec, coupled="coupled", boundaries=None, domain=((0.0, -1.0), (1.0, 1.0))):
    return Scene(
        name="t",
        domain=Domain(domain[0], domain[1], (True, True)),
        fluids=(Fluid("water", 1.0, 10.0),),
        initial=Initial("water", lambda x: np.zeros_like(x)),
        regions=Regions(sph, spec, coupled, boundaries or {}),
        resolution=Resolution(DX),
        time=Time(1.0),
    )


KH = MeshSpec("kh_coupled_strip", {"dx": DX})
BAND = Box((0.0, 0.25), (1.0, 0.75))


def test_kh_scene_is_valid():
    _scene(BAND, KH, boundaries={"left": "periodic", "right": "periodic",
                                 "bottom": "periodic", "top": "periodic",
                                 "coupled": "coupled"}).validate()


def test_disc_scene_is_valid():
    r = disc_hole.matching_radius(0.25, DX)
    spec = MeshSpec("disc_hole", {"dx": DX, "radius": r, "center": (0.5, 0.5)})
    _scene(Disc((0.5, 0.5), r), spec, domain=((0.0, 0.0), (1.0, 1.0))).validate()


def test_unknown_builder():
    with pytest.raises(ConfigError, match=r"regions\.mesh\.builder = 'kh_strip'.*unit_square"):
        _scene(BAND, MeshSpec("kh_strip", {})).validate()


def test_missing_boundary_group():
    with pytest.raises(ConfigError, match=r"regions\.boundaries\['inlet'\].*allowed"):
        _scene(BAND, KH, boundaries={"left": "periodic", "inlet": "wall"}).validate()


def test_missing_coupled_group():
    with pytest.raises(ConfigError, match=r"regions\.coupled = 'interface'"):
        _scene(BAND, KH, coupled="interface").validate()


def test_coupled_group_must_be_a_curve():
    with pytest.raises(ConfigError, match=r"regions\.coupled = 'fluid'"):
        _scene(BAND, KH, coupled="fluid").validate()


@pytest.mark.parametrize(
    "sph",
    [Box((0.0, 0.25), (1.0, 0.7)), Box((0.0, 0.25 + 1e-6), (1.0, 0.75)), Disc((0.5, 0.5), 0.25)],
)
def test_coupled_curve_off_the_sph_boundary(sph):
    match = r"regions\.coupled = 'coupled'.*boundary of regions\.sph"
    with pytest.raises(ConfigError, match=match):
        _scene(sph, KH).validate()


def test_disc_off_centre_is_rejected():
    spec = MeshSpec("disc_hole", {"dx": DX, "radius": 0.25, "center": (0.5, 0.5)})
    with pytest.raises(ConfigError, match="boundary of regions.sph"):
        _scene(Disc((0.5, 0.5 + 1e-7), 0.25), spec, domain=((0.0, 0.0), (1.0, 1.0))).validate()


def test_bad_builder_param_is_a_config_error():
    with pytest.raises(ConfigError, match=r"regions\.mesh\.params\['nn'\]"):
        _scene(None, MeshSpec("unit_square", {"nn": 3}), coupled=None,
               domain=((0.0, 0.0), (1.0, 1.0))).validate()


def test_leaves_gmsh_as_it_found_it():
    assert not is_initialized()
    _scene(BAND, KH).validate()
    assert not is_initialized()
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("someone_else")
        gmsh.model.occ.addDisk(0, 0, 0, 1, 1)
        gmsh.model.occ.synchronize()
        with pytest.raises(ConfigError):
            _scene(BAND, MeshSpec("kh_coupled_strip", {"dx": DX, "nope": 1})).validate()
        _scene(BAND, KH).validate()
        assert is_initialized()
        assert gmsh.model.getCurrent() == "someone_else"
        assert gmsh.model.list() == ["", "someone_else"]
        assert gmsh.model.getEntities(2) == [(2, 1)]
    finally:
        gmsh.finalize()
    assert not is_initialized()


def test_check_meshes_curves_only_at_the_seed_resolution(monkeypatch):
    """What keeps the check cheap at the seed's resolution: gmsh meshes the curves
    (dimension 1), never the cells."""
    dims = []
    generate = gmsh.model.mesh.generate

    def record(dim=3):
        dims.append(dim)
        return generate(dim)

    monkeypatch.setattr(gmsh.model.mesh, "generate", record)
    _scene(BAND, MeshSpec("kh_coupled_strip", {"dx": 1.0 / 600}),
           ).replace(resolution=Resolution(1.0 / 600)).validate()
    assert dims == [1]


def test_registry_and_drawers_agree():
    assert set(meshes.BUILDERS) == set(meshes.DRAWERS) == {
        "unit_square", "periodic_box", "kh_coupled_strip", "disc_hole", "file", "rectangle", "box_hole",
        "channel_band"}

"""A user's own gmsh file as the VoF mesh: groups by name, the checks, the errors."""

from pathlib import Path

import numpy as np
import pytest

from hybrid.errors import ConfigError
from hybrid.scene import MeshSpec
from meshes import BUILDERS, DRAWERS, gmsh_model, physical_groups

SQUARE = """n = 8;
Point(1) = {0, 0, 0}; Point(2) = {1, 0, 0}; Point(3) = {1, 1, 0}; Point(4) = {0, 1, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Transfinite Curve{1, 2, 3, 4} = n + 1; Transfinite Surface{1}; Recombine Surface{1};
Physical Curve("bottom") = {1}; Physical Curve("right") = {2};
Physical Curve("top") = {3}; Physical Curve("left") = {4};
"""


def write(tmp_path: Path, name: str, text: str) -> Path:
    f = tmp_path / name
    f.write_text(text)
    return f


def test_geo_file_gives_its_named_groups_and_cells(tmp_path):
    spec = MeshSpec.file(write(tmp_path, "sq.geo", SQUARE + 'Physical Surface("fluid") = {1};'))
    assert spec.builder == "file" and len(spec.params["sha256"]) == 64
    with gmsh_model() as model:
        BUILDERS["file"](model, spec.params)
        groups = physical_groups(model)
        assert set(groups) == {"bottom", "right", "top", "left", "fluid"}
        types, tags, _ = model.mesh.getElements(2)
        assert sum(len(t) for t in tags) == 64          # 8 x 8 quadrilaterals


def test_msh_file_is_read_as_it_is(tmp_path):
    geo = write(tmp_path, "sq.geo", SQUARE + 'Physical Surface("fluid") = {1};')
    msh = tmp_path / "sq.msh"
    with gmsh_model() as model:
        BUILDERS["file"](model, {"path": str(geo)})
        import gmsh

        gmsh.write(str(msh))
        x_geo = np.sort(model.mesh.getNodes()[1])
    with gmsh_model() as model:
        BUILDERS["file"](model, MeshSpec.file(msh).params)
        assert set(physical_groups(model)) == {"bottom", "right", "top", "left", "fluid"}
        x_msh = np.sort(model.mesh.getNodes()[1])
        assert x_msh.shape == x_geo.shape and np.abs(x_msh - x_geo).max() < 1e-15


def test_file_mesh_loads_into_dolfinx(tmp_path):
    from hybrid.vof_fem.mesh import cell_areas, facet_lengths, load_mesh

    md = load_mesh(MeshSpec.file(write(tmp_path, "sq.geo",
                                       SQUARE + 'Physical Surface("fluid") = {1};')))
    assert set(md.groups) == {"bottom", "right", "top", "left", "fluid"}
    assert cell_areas(md).sum() == pytest.approx(1.0, rel=1e-14)
    assert facet_lengths(md, "left").sum() == pytest.approx(1.0, rel=1e-14)


def test_scene_hash_follows_the_file_content(tmp_path):
    f = write(tmp_path, "sq.geo", SQUARE + 'Physical Surface("fluid") = {1};')
    a = MeshSpec.file(f)
    f.write_text(SQUARE.replace("n = 8", "n = 9") + 'Physical Surface("fluid") = {1};')
    b = MeshSpec.file(f)
    assert a.params["sha256"] != b.params["sha256"]
    with pytest.raises(ConfigError, match="changed since the scene was made"):
        with gmsh_model() as model:
            DRAWERS["file"](model, a.params)


@pytest.mark.parametrize("name, text, match", [
    ("none.geo", None, "no such mesh file"),
    ("sq.stl", SQUARE, "ending in .geo or .msh"),
    ("bad.geo", "Point(1) = {0, 0, 0;\n", "gmsh cannot read it"),
    ("bad.msh", "garbage\n", "gmsh cannot read it"),
    ("nosurf.geo", SQUARE, "no physical surface"),
    ("unnamed.geo", SQUARE + "Physical Surface(7) = {1};", "has no name"),
])
def test_bad_mesh_files_are_one_clear_error(tmp_path, name, text, match):
    f = tmp_path / name if text is None else write(tmp_path, name, text)
    with pytest.raises(ConfigError, match=match):
        with gmsh_model() as model:
            DRAWERS["file"](model, {"path": str(f)})


def test_missing_group_of_a_file_mesh_is_named(tmp_path):
    from hybrid.scene import Box, Domain, Fluid, Initial, Regions, Resolution, Scene, Time

    spec = MeshSpec.file(write(tmp_path, "sq.geo", SQUARE + 'Physical Surface("fluid") = {1};'))
    sc = Scene(name="t", domain=Domain((0.0, 0.0), (1.0, 1.0), (False, False)),
               fluids=(Fluid("water", 1.0, 10.0, 7.0, 0.01),),
               initial=Initial("water", lambda x: np.zeros((len(x), 2))),
               regions=Regions(mesh=spec, boundaries={"inlet": "wall"}),
               resolution=Resolution(dx=1 / 24), time=Time(t_end=0.1))
    with pytest.raises(ConfigError, match="'inlet' is not a physical group"):
        sc.validate()

"""gmsh-only tests of the mesh builders: groups, counts, periodic node matching."""

from __future__ import annotations

import math

import numpy as np
import pytest

import meshes
from hybrid.errors import ConfigError
from meshes import disc_hole


def _mesh(name: str, params: dict) -> dict:
    """Build ``name`` and return groups, element counts and node coordinates per group."""
    with meshes.gmsh_model("test") as model:
        meshes.BUILDERS[name](model, params)
        out: dict = {"groups": meshes.physical_groups(model), "cells": {}, "nodes": {},
                     "facets": {}}
        types, tags, _ = model.mesh.getElements(2)
        out["cells"] = {int(t): len(e) for t, e in zip(types, tags)}
        for gname, (dim, tag) in out["groups"].items():
            _, x = model.mesh.getNodesForPhysicalGroup(dim, tag)
            out["nodes"][gname] = np.asarray(x).reshape(-1, 3)[:, :2]
            if dim == 1:
                n = 0
                for ent in model.getEntitiesForPhysicalGroup(dim, tag):
                    _, etags, _ = model.mesh.getElements(1, ent)
                    n += sum(len(e) for e in etags)
                out["facets"][gname] = n
    return out


TRI, QUAD = 2, 3  # gmsh element types
SIDES = {"left", "right", "bottom", "top"}


@pytest.mark.parametrize("name", sorted(set(meshes.BUILDERS) - {"file"}))
def test_every_builder_names_fluid_and_sides(name):
    """The package's own geometries (a user's file has the user's names:
    tests/meshes/test_from_file.py)."""
    m = _mesh(name, {})
    assert SIDES | {"fluid"} <= set(m["groups"])
    assert m["groups"]["fluid"][0] == 2
    assert all(m["groups"][s][0] == 1 for s in SIDES)
    assert len(m["cells"]) == 1, "one cell type (dolfinx needs it)"


@pytest.mark.parametrize("cell,etype,factor", [("quad", QUAD, 1), ("tri", TRI, 2)])
def test_unit_square_counts(cell, etype, factor):
    n = 7
    m = _mesh("unit_square", {"n": n, "cell": cell})
    assert m["cells"] == {etype: factor * n * n}
    assert all(m["facets"][s] == n for s in SIDES)


@pytest.mark.parametrize("cell,etype,factor", [("quad", QUAD, 1), ("tri", TRI, 2)])
def test_rectangle_counts_and_extent(cell, etype, factor):
    m = _mesh("rectangle", {"x0": -0.5, "x1": 1.0, "y1": 2.0, "nx": 3, "ny": 8, "cell": cell})
    assert m["cells"] == {etype: factor * 3 * 8}
    assert m["facets"] == {"left": 8, "right": 8, "bottom": 3, "top": 3}
    np.testing.assert_allclose(m["nodes"]["left"][:, 0], -0.5)
    np.testing.assert_allclose(m["nodes"]["top"][:, 1], 2.0)


def test_unit_square_unstructured_triangles():
    n = 12
    m = _mesh("unit_square", {"n": n, "cell": "tri", "structured": False})
    (etype, count), = m["cells"].items()
    assert etype == TRI
    assert 0.7 * 2 * n * n < count < 1.5 * 2 * n * n
    assert all(m["facets"][s] == n for s in SIDES)


def _assert_translates(a: np.ndarray, b: np.ndarray, shift: tuple[float, float]) -> None:
    """Node sets ``b`` == ``a + shift`` exactly (after sorting)."""
    a = a + np.asarray(shift)
    ka, kb = np.lexsort(a.T[::-1]), np.lexsort(b.T[::-1])
    assert a.shape == b.shape
    np.testing.assert_allclose(a[ka], b[kb], rtol=0, atol=1e-15)


@pytest.mark.parametrize("cell", ["quad", "tri"])
def test_periodic_box_sides_match_node_by_node(cell):
    m = _mesh("periodic_box", {"L": 2.0, "y0": -1.0, "y1": 1.5, "nx": 6, "ny": 9, "cell": cell})
    _assert_translates(m["nodes"]["left"], m["nodes"]["right"], (2.0, 0.0))
    _assert_translates(m["nodes"]["bottom"], m["nodes"]["top"], (0.0, 2.5))
    assert m["facets"]["left"] == 9 and m["facets"]["bottom"] == 6


def test_periodic_box_unstructured_sides_match():
    m = _mesh("periodic_box", {"nx": 8, "ny": 16, "cell": "tri", "structured": False})
    _assert_translates(m["nodes"]["left"], m["nodes"]["right"], (1.0, 0.0))
    _assert_translates(m["nodes"]["bottom"], m["nodes"]["top"], (0.0, 2.0))


@pytest.mark.parametrize("cell,etype,factor", [("quad", QUAD, 1), ("tri", TRI, 2)])
def test_kh_coupled_strip_layout(cell, etype, factor):
    L, dx = 2.0, 2.0 / 60
    m = _mesh("kh_coupled_strip", {"L": L, "dx": dx, "cell": cell})
    # Δx = 3 dx = L/20: 20 cells across, 25 below the band, 5 above
    assert m["cells"] == {etype: factor * 20 * 30}
    assert m["facets"]["coupled"] == 40
    assert m["facets"]["left"] == m["facets"]["right"] == 30
    y = m["nodes"]["coupled"][:, 1]
    assert set(np.unique(y)) == {0.25 * L, 0.75 * L}
    x = np.sort(m["nodes"]["coupled"][y == 0.25 * L, 0])
    np.testing.assert_allclose(x, np.arange(21) * 3 * dx, rtol=0, atol=1e-15)
    _assert_translates(m["nodes"]["left"], m["nodes"]["right"], (L, 0.0))
    _assert_translates(m["nodes"]["bottom"], m["nodes"]["top"], (0.0, 2 * L))


def test_kh_coupled_strip_rejects_cells_that_do_not_fit():
    with pytest.raises(ConfigError, match=r"regions.mesh.params\['dx'\].*whole cells"):
        _mesh("kh_coupled_strip", {"dx": 1.0 / 70})  # Δx = 3/70 does not divide L = 1


def test_disc_hole_circle_facets():
    r, dx = 0.3, 1.0 / 90
    m = _mesh("disc_hole", {"radius": r, "dx": dx, "center": (0.45, 0.55)})
    n = round(2 * math.pi * r / (3 * dx))
    assert m["facets"]["coupled"] == n
    d = np.linalg.norm(m["nodes"]["coupled"] - (0.45, 0.55), axis=1)
    np.testing.assert_allclose(d, r, rtol=0, atol=1e-14)
    assert m["cells"].keys() == {TRI}


def test_disc_hole_matching_radius_gives_exact_chords():
    dx = 1.0 / 120
    r = disc_hole.matching_radius(0.2, dx)
    n = disc_hole.facet_count(r, 3 * dx)
    assert n == round(2 * math.pi * 0.2 / (3 * dx))
    assert 2 * r * math.sin(math.pi / n) == pytest.approx(3 * dx, rel=1e-14)
    assert abs(r - 0.2) < 3 * dx


def test_box_hole_coupled_facets_are_whole_cells():
    size = 1.0 / 24
    hole = ((0.5, 0.25), (0.75, 0.75))
    m = _mesh("box_hole", {"hole": hole, "size": size})
    hx, hy = round(0.25 / size), round(0.5 / size)
    assert m["facets"]["coupled"] == 2 * (hx + hy)
    assert m["facets"]["left"] == round(1.0 / size)
    x = m["nodes"]["coupled"]
    on_side = (np.isclose(x[:, 0], 0.5) | np.isclose(x[:, 0], 0.75)
               | np.isclose(x[:, 1], 0.25) | np.isclose(x[:, 1], 0.75))
    assert on_side.all()
    # the nodes lie on the cell lattice of the hole's corner
    k = (x - (0.5, 0.25)) / size
    np.testing.assert_allclose(k, np.round(k), rtol=0, atol=1e-9)
    assert m["cells"].keys() == {TRI}


@pytest.mark.parametrize("band,cells", [((0.25, 1.25), 12 * 12), (None, 24 * 12)])
def test_channel_band_layout(band, cells):
    """The sheet's channel: whole cells of 3 dx, the band's edges coupled, y periodic."""
    dx = 1.0 / 36
    m = _mesh("channel_band", {"dx": dx, "band": band})
    assert m["cells"] == {QUAD: cells}
    assert m["facets"]["left"] == m["facets"]["right"] == 12
    if band is None:
        assert "coupled" not in m["groups"]
    else:
        assert m["facets"]["coupled"] == 24
        x = m["nodes"]["coupled"]
        assert set(np.unique(x[:, 0])) == {0.25, 1.25}
        np.testing.assert_allclose(np.sort(x[x[:, 0] == 0.25, 1]), np.arange(13) * 3 * dx,
                                   rtol=0, atol=1e-15)
    _assert_translates(m["nodes"]["bottom"], m["nodes"]["top"], (0.0, 1.0))


@pytest.mark.parametrize(
    "name,params,key",
    [
        ("unit_square", {"n": 0}, "n"),
        ("rectangle", {"y1": -1.0}, "y1"),
        ("unit_square", {"n": 2.5}, "n"),
        ("unit_square", {"cell": "hex"}, "cell"),
        ("unit_square", {"cell": "quad", "structured": False}, "structured"),
        ("unit_square", {"size": 3}, "size"),
        ("periodic_box", {"y0": 1.0, "y1": 0.0}, "y1"),
        ("disc_hole", {"radius": 0.6}, "radius"),
        ("disc_hole", {"cell": "quad"}, "cell"),
        ("disc_hole", {"radius": 0.02}, "radius"),
        ("box_hole", {"hole": ((0.5, 0.5), (1.2, 0.7))}, "hole"),
        ("box_hole", {"hole": ((0.7, 0.5), (0.5, 0.7))}, "hole"),
        ("box_hole", {"hole": 0.5}, "hole"),
        ("box_hole", {"size": 0.3}, "size"),
        ("box_hole", {"cell": "quad"}, "cell"),
        ("channel_band", {"band": (0.25, 2.5)}, "band"),
        ("channel_band", {"dx": 1.0 / 40}, "dx"),
    ],
)
def test_bad_params_name_the_field(name, params, key):
    with pytest.raises(ConfigError, match=rf"regions\.mesh\.params\['{key}'\]"):
        _mesh(name, params)

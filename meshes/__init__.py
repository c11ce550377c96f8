"""gmsh mesh builders for the VoF domain, one module per geometry.

Each builder is ``build(model, params) -> model``: it draws the geometry on the current
gmsh model, meshes it and names every physical group (cells ``fluid``; boundary curves
per side or role, the coupled interface ``coupled``). :data:`BUILDERS` is the registry
scenes refer to by name (``MeshSpec.builder``); the builder ``file`` reads a user's own
``.geo`` or ``.msh`` file (:mod:`meshes.from_file`, ``MeshSpec.file(path)``);
:func:`check_mesh_spec` is what ``Scene.validate()`` calls.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

from meshes import (box_hole, channel_band, disc_hole, from_file, kh_coupled_strip, periodic_box,
                    rectangle, unit_square)
from meshes._check import check_mesh_spec, physical_groups
from meshes._session import gmsh_model

Builder = Callable[[Any, Mapping[str, Any]], Any]
Drawer = Callable[[Any, Mapping[str, Any]], dict]

_MODULES = {m.NAME: m for m in (unit_square, periodic_box, kh_coupled_strip, disc_hole,
                                  from_file, rectangle, box_hole, channel_band)}

#: builder name -> ``build(model, params) -> model``
BUILDERS: dict[str, Builder] = {name: m.build for name, m in _MODULES.items()}

#: builder name -> ``draw(model, params) -> {group: tag}`` (geometry and groups, no mesh)
DRAWERS: dict[str, Drawer] = {name: m.draw for name, m in _MODULES.items()}

__all__ = ["BUILDERS", "DRAWERS", "check_mesh_spec", "gmsh_model", "physical_groups"]

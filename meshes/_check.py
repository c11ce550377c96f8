"""Set-up check of a scene's VoF mesh with gmsh alone (no dolfinx, no meshing of cells).

:func:`check_mesh_spec` draws the scene's mesh on a private gmsh model, meshes its
curves only (cheap even for the seed's resolution) and checks that

- ``regions.mesh.builder`` is a registered builder (and its params are valid),
- every physical group the scene names (keys of ``regions.boundaries`` and
  ``regions.coupled``) exists,
- the coupled curve's mesh nodes lie on the SPH region's boundary:
  ``|regions.sph.signed_distance(x)| <= 1e-9 * max(domain size)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hybrid.errors import ConfigError
from meshes._session import gmsh_model

#: nodes of the coupled curve may be this far (relative to the domain size) off the
#: SPH region's boundary
ON_BOUNDARY_RTOL = 1e-9


def physical_groups(model: Any) -> dict[str, tuple[int, int]]:
    """Physical group name -> (dim, tag) of the current gmsh model."""
    return {model.getPhysicalName(d, t): (d, t) for d, t in model.getPhysicalGroups()}


def _open_sides(scene: Any, model: Any, groups: dict) -> None:
    """An inlet or outlet may not lie on a side of the domain that is periodic."""
    from hybrid.scene import Inlet, Outlet

    d = scene.domain
    for name, kind in scene.regions.boundaries.items():
        if not isinstance(kind, (Inlet, Outlet)) or not any(d.periodic):
            continue
        _, coords = model.mesh.getNodesForPhysicalGroup(1, groups[name][1])
        if len(coords) == 0:
            model.mesh.generate(1)
            _, coords = model.mesh.getNodesForPhysicalGroup(1, groups[name][1])
        x = np.asarray(coords, dtype=float).reshape(-1, 3)[:, :2]
        tol = ON_BOUNDARY_RTOL * max(d.size)
        for axis in range(2):
            if not d.periodic[axis] or not len(x):
                continue
            for side in (d.lo[axis], d.hi[axis]):
                if np.all(np.abs(x[:, axis] - side) <= tol):
                    what = "an inlet" if isinstance(kind, Inlet) else "an outlet"
                    raise ConfigError(
                        f"regions.boundaries[{name!r}] = {type(kind).__name__}(...) is not "
                        f"allowed: {what} on a periodic side of the domain (axis {axis} is "
                        f"periodic in domain.periodic)")


def check_mesh_spec(scene: Any) -> None:
    """Raise :class:`ConfigError` when ``scene``'s mesh cannot serve its regions.

    Parameters
    ----------
    scene
        A :class:`hybrid.scene.Scene` with ``regions.mesh`` set.
    """
    from meshes import DRAWERS  # the registry imports this module

    reg = scene.regions
    spec = reg.mesh
    if spec is None:
        return
    if spec.builder not in DRAWERS:
        raise ConfigError(
            f"regions.mesh.builder = {spec.builder!r} is not allowed: one of {sorted(DRAWERS)}"
        )
    with gmsh_model("check") as model:
        DRAWERS[spec.builder](model, spec.params)
        groups = physical_groups(model)
        allowed = sorted(groups)
        for name in reg.boundaries:
            if name not in groups:
                raise ConfigError(
                    f"regions.boundaries[{name!r}]: {name!r} is not a physical group of "
                    f"mesh {spec.builder!r}; allowed: {allowed}"
                )
        _open_sides(scene, model, groups)
        if reg.coupled is None:
            return
        if reg.coupled not in groups or groups[reg.coupled][0] != 1:
            curves = sorted(n for n, (d, _) in groups.items() if d == 1)
            raise ConfigError(
                f"regions.coupled = {reg.coupled!r} is not allowed: a physical curve group "
                f"of mesh {spec.builder!r}, one of {curves}"
            )
        if reg.sph is None:
            return
        _, coords = model.mesh.getNodesForPhysicalGroup(1, groups[reg.coupled][1])
        if len(coords) == 0:  # not meshed yet (a builder or a .geo file): its curves only
            model.mesh.generate(1)
            _, coords = model.mesh.getNodesForPhysicalGroup(1, groups[reg.coupled][1])
    x = np.asarray(coords, dtype=float).reshape(-1, 3)[:, :2]
    dist = np.abs(np.asarray(reg.sph.signed_distance(x), dtype=float))
    tol = ON_BOUNDARY_RTOL * max(scene.domain.size)
    if dist.size == 0 or dist.max() > tol:
        worst = int(np.argmax(dist)) if dist.size else -1
        where = "no nodes"
        if dist.size:
            where = f"node at {tuple(np.round(x[worst], 12))} is {dist[worst]:.3g} away"
        raise ConfigError(
            f"regions.coupled = {reg.coupled!r} is not allowed: the coupled curve must lie on "
            f"the boundary of regions.sph = {reg.sph!r} (tolerance {tol:.3g}); {where}"
        )

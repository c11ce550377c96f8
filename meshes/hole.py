"""The hole of a VoF mesh where the SPH runs: the closed loop of its bounding curves.

:func:`hole_loop` draws a scene's mesh (a builder or a user's file, :data:`meshes.DRAWERS`),
meshes its curves only, and chains the line elements of the named physical curves into
one closed loop of mesh nodes, counter-clockwise. ``hybrid.scene.Polygon.from_mesh``
makes the SPH region from it, so the region is the mesh's hole exactly (the coupling
sees a curved interface as its mesh's polygon anyway).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from hybrid.errors import ConfigError
from meshes._check import physical_groups
from meshes._session import gmsh_model


def _edges(model: Any, groups: dict, curves: Sequence[str]) -> np.ndarray:
    """(E, 2) node tags of the line elements of ``curves``."""
    out = []
    for name in curves:
        if name not in groups or groups[name][0] != 1:
            names = sorted(n for n, (d, _) in groups.items() if d == 1)
            raise ConfigError(f"the SPH region's curve {name!r} is not a physical curve of the "
                              f"mesh; its curves: {names}")
        for ent in model.getEntitiesForPhysicalGroup(1, groups[name][1]):
            _, _, nodes = model.mesh.getElements(1, ent)
            for nn in nodes:
                out.append(np.asarray(nn, dtype=np.int64).reshape(-1, 2))
    return np.concatenate(out) if out else np.zeros((0, 2), dtype=np.int64)


def _chain(edges: np.ndarray, where: Any, curves: Sequence[str]) -> list[int]:
    """Node tags of the one closed loop ``edges`` form (``where(tag)`` locates a node)."""
    tags, count = np.unique(edges, return_counts=True)
    odd = tags[count != 2]
    if len(odd):
        pts = ", ".join(f"({x:.6g}, {y:.6g})" for x, y in (where(t) for t in odd[:3]))
        raise ConfigError(f"the SPH region does not close against the curves {list(curves)}: "
                          f"{len(odd)} open ends, at {pts}")
    nbr: dict[int, list[int]] = {}
    for a, b in edges:
        nbr.setdefault(int(a), []).append(int(b))
        nbr.setdefault(int(b), []).append(int(a))
    start = int(edges[0, 0])
    loop, prev, cur = [start], -1, start
    while True:
        a, b = nbr[cur]
        nxt = b if a == prev else a
        if nxt == start:
            break
        loop.append(nxt)
        prev, cur = cur, nxt
    if len(loop) != len(tags):
        raise ConfigError(f"the SPH region's curves {list(curves)} form several loops "
                          f"({len(loop)} of {len(tags)} nodes in the first): one hole only")
    return loop


def hole_loop(spec: Any, curves: Sequence[str] = ("coupled",)) -> np.ndarray:
    """(V, 2) the nodes of the closed loop the physical ``curves`` of ``spec`` form,
    counter-clockwise; :class:`ConfigError` if they do not close into one loop."""
    from meshes import DRAWERS

    if spec.builder not in DRAWERS:
        raise ConfigError(f"regions.mesh.builder = {spec.builder!r} is not allowed: one of "
                          f"{sorted(DRAWERS)}")
    with gmsh_model("hole") as model:
        DRAWERS[spec.builder](model, spec.params)
        groups = physical_groups(model)
        if len(model.mesh.getNodes()[0]) == 0:
            model.mesh.generate(1)
        tags, coords, _ = model.mesh.getNodes()
        xy = dict(zip(np.asarray(tags, dtype=np.int64).tolist(),
                      np.asarray(coords, dtype=float).reshape(-1, 3)[:, :2]))
        edges = _edges(model, groups, curves)
    if len(edges) < 3:
        raise ConfigError(f"the SPH region's curves {list(curves)} have {len(edges)} mesh "
                          f"edges: not a closed hole")
    loop = np.array([xy[t] for t in _chain(edges, lambda t: xy[int(t)], curves)])
    x, y = loop[:, 0], loop[:, 1]
    if np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) < 0.0:
        loop = loop[::-1]
    return loop

"""Boundary segments of the coupled interface (seed III; ``docs/method/coupling.md``).

Every facet of the mesh's coupled group is split into ``k = |facet| / dx`` equal
segments of length ``dx``; in 2D a segment's area is ``A_s = dx^(d-1) = dx``. Each
segment carries its midpoint, its unit normal pointing *into* the SPH region (oriented
with the SPH shape's signed distance), the tangent ``t = (n_y, -n_x)``, its parent
facet (local index) and the VoF cell next to that facet. A curved interface is its
mesh's polygon: segments lie on the facets (chords), so they tile the facets exactly.

Segments are built by the rank that owns the facet; ``offset`` is the global index of
the rank's first segment (facets in ascending global order on each rank).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from hybrid.errors import ConfigError
from hybrid.vof_fem import mesh as vm

#: a facet must hold an integer number of segments to this (absolute) tolerance
TILE_TOL = 1e-9
#: a coupled facet's ends and midpoint lie within this many ``dx`` of the SPH region's
#: boundary (a chord of a circle of ``n >= 8`` facets of ``3 dx`` bows by < 0.31 dx)
ON_BOUNDARY_TOL = 0.5
#: lattice positions are matched to this fraction of ``dx``
LATTICE_TOL = 1e-6


@dataclass(frozen=True)
class Segments:
    """The segments owned by this rank.

    Attributes
    ----------
    midpoint : (S, 2) segment midpoints.
    normal : (S, 2) unit normals pointing into the SPH region.
    tangent : (S, 2) unit tangents, ``(n_y, -n_x)``.
    area : (S,) segment areas ``dx^(d-1)``.
    facet : (S,) local index of the parent facet.
    cell : (S,) local index of the VoF cell adjacent to the parent facet.
    per_facet : (S,) number of segments on the parent facet.
    dx : particle spacing.
    offset : global index of this rank's first segment.
    total : number of segments on all ranks.
    """

    midpoint: np.ndarray
    normal: np.ndarray
    tangent: np.ndarray
    area: np.ndarray
    facet: np.ndarray
    cell: np.ndarray
    per_facet: np.ndarray
    dx: float
    offset: int
    total: int

    def __len__(self) -> int:
        return len(self.area)


def build_segments(meshdata: vm.MeshData, dx: float, sph: Any, group: str = "coupled") -> Segments:
    """Split the owned facets of ``group`` into segments of length ``dx``.

    Parameters
    ----------
    meshdata
        The loaded VoF mesh.
    dx
        SPH particle spacing (the segment length).
    sph
        The SPH region shape (``signed_distance(x)``, negative inside).
    group
        Physical group of the coupled facets.

    Raises
    ------
    ConfigError
        On every rank, if some facet is not an integer number of ``dx`` long
        ("segments do not tile the facets"), or the VoF cell of a facet lies on the
        SPH side of it.
    """
    comm = meshdata.comm
    facets = vm.group_facets(meshdata, group, owned=True)
    ends = vm.facet_vertices(meshdata, facets)[:, :, :2]
    chord = ends[:, 1] - ends[:, 0]
    length = np.linalg.norm(chord, axis=1)
    k_real = length / dx
    k = np.rint(k_real).astype(np.int64)
    bad = np.flatnonzero((np.abs(k_real - k) > TILE_TOL) | (k < 1))
    problem = None
    if len(bad):
        f = bad[0]
        problem = (
            f"segments do not tile the facets: the {group!r} facet at "
            f"{tuple(np.round(ends[f].mean(axis=0), 12))} is {length[f]:.15g} long, "
            f"{k_real[f]:.12g} x dx (dx = {dx!r}); facets must be an integer number of dx "
            f"long (to {TILE_TOL:g})"
        )
    tangent = chord / np.where(length > 0, length, 1.0)[:, None]
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])
    mid = 0.5 * (ends[:, 0] + ends[:, 1])
    eps = 1e-3 * length[:, None]
    into = sph.signed_distance(mid + eps * normal) < sph.signed_distance(mid - eps * normal)
    normal = np.where(into[:, None], normal, -normal)
    if problem is None and len(facets):
        off = np.maximum.reduce([np.abs(sph.signed_distance(q)) for q in
                                 (ends[:, 0], ends[:, 1], mid)]) / dx
        far = np.flatnonzero(off > ON_BOUNDARY_TOL)
        if len(far):
            problem = (
                f"regions.coupled = {group!r} is not the SPH region's boundary: the facet "
                f"at {tuple(np.round(mid[far[0]], 12))} is {off[far[0]]:.3g} dx from the "
                f"boundary of regions.sph = {sph!r} (at most {ON_BOUNDARY_TOL} dx allowed)"
            )
    cells = vm.boundary_facet_cells(meshdata, facets)
    if problem is None and len(facets):
        side = np.einsum("ij,ij->i", vm.cell_centroids(meshdata, cells) - mid, normal)
        wrong = np.flatnonzero(side >= 0)
        if len(wrong):
            problem = (
                f"regions.coupled = {group!r}: the VoF cell next to the facet at "
                f"{tuple(np.round(mid[wrong[0]], 12))} lies on the SPH side of it"
            )
    problems = [p for p in comm.allgather(problem) if p is not None]
    if problems:
        raise ConfigError(problems[0])
    seg_facet = np.repeat(np.arange(len(facets)), k)
    j = np.concatenate([np.arange(n) for n in k]) if len(k) else np.zeros(0, dtype=np.int64)
    frac = (j + 0.5) / k[seg_facet]
    midpoint = ends[seg_facet, 0] + frac[:, None] * chord[seg_facet]
    n_s = normal[seg_facet] + 0.0  # no negative zeros
    count = len(seg_facet)
    return Segments(
        midpoint=midpoint,
        normal=n_s,
        tangent=np.column_stack([n_s[:, 1], -n_s[:, 0]]),
        area=np.full(count, dx ** (meshdata.mesh.geometry.dim - 1)),
        facet=facets[seg_facet].astype(np.int32),
        cell=cells[seg_facet],
        per_facet=k[seg_facet],
        dx=float(dx),
        offset=int(comm.exscan(count) or 0),
        total=int(comm.allreduce(count)),
    )


def check_lattice_fit(seg: Segments, lo: Any, dx: float) -> None:
    """Refuse segments that do not sit on the SPH lattice ``lo + (i + 1/2) dx``.

    An interface made only of facets parallel to the lattice axes (the KH bands, boxes)
    must fit it: for a segment with normal along axis ``a`` the interface lies on a
    lattice line, ``(r_a - lo_a) / dx`` an integer, and the midpoint on a lattice
    column, ``(r_b - lo_b) / dx - 1/2`` an integer (``b`` the other axis). Then every
    column of particles meets one segment and the boundary particles' cuboids (eq. (8))
    touch it. An interface with any oblique facet (a polygonal circle) cannot fit a
    Cartesian lattice and is not checked, not even on its axis-parallel facets.

    Raises
    ------
    ConfigError
        Naming the first segment that does not fit.
    """
    lo = np.asarray(lo, float)[:2]
    axis_parallel = np.abs(np.abs(seg.normal) - 1.0).min(axis=1) < 1e-12
    if not axis_parallel.all():
        return
    for a in range(2):
        b = 1 - a
        along = np.flatnonzero(np.abs(np.abs(seg.normal[:, a]) - 1.0) < 1e-12)
        if not len(along):
            continue
        q = (seg.midpoint[along, a] - lo[a]) / dx
        c = (seg.midpoint[along, b] - lo[b]) / dx - 0.5
        miss = np.maximum(np.abs(q - np.rint(q)), np.abs(c - np.rint(c)))
        bad = np.flatnonzero(miss > LATTICE_TOL)
        if len(bad):
            i = along[bad[0]]
            raise ConfigError(
                f"the SPH lattice does not fit the coupled interface: the segment at "
                f"{tuple(np.round(seg.midpoint[i], 12))} is {miss[bad[0]]:.3g} dx off the "
                f"lattice lo + (i + 1/2) dx (lo = {tuple(lo)}, dx = {dx!r}); the interface "
                f"must lie on lattice lines and its segments on lattice columns")

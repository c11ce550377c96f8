"""Finite-volume cells and faces on a dolfinx mesh, built once.

:func:`build_fv_mesh` turns a distributed dolfinx mesh (triangles or quadrilaterals,
any ghost mode) with its facet tags into flat arrays for the Numba kernels:

- extended cells: this rank's owned cells, then halo cells (face and vertex
  neighbours of owned cells owned elsewhere, and periodic images), with their vertex
  polygons (counter-clockwise), centroids and areas, halo copies translated into the
  frame of the owned cell they touch;
- interior faces (including periodic pairs): every face touching an owned cell, once,
  oriented from the lower to the higher global cell index so that every rank computes
  the same number for a shared face; normal, length, end points, midpoint,
  centroid-to-centroid distance along the normal and the linear interpolation weight;
- boundary faces of owned cells with their facet tag (outward normal, length, midpoint,
  centroid distance);
- the cells around every vertex of every owned cell (Youngs normals);
- the :class:`~hybrid.vof_fem.halo.Halo` exchange.

The set-up gathers the cell polygons of all ranks once (a few MB for 10^5 cells) and
matches vertices by coordinates; periodic facets are paired by translated midpoints.
A periodic facet without a partner, an untagged boundary facet, or a tag the scene
names that the mesh lacks raise :class:`~hybrid.errors.ConfigError` naming the tag
and the location.

The design decisions and their measured reasons: ``docs/method/vof.md``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, NamedTuple

import numpy as np
from mpi4py import MPI

from hybrid.errors import ConfigError
from hybrid.kernel_tuple import kernel_tuple
from hybrid.vof_fem.halo import Halo

MAXNV = 4


@kernel_tuple
class BoundaryFaces(NamedTuple):
    """The boundary faces as the compiled boundary loops read them: each face's owned
    cell ``bc``, length ``blen``, outward normal ``bnx, bny`` and centroid distance
    ``bdelta`` (the :class:`FVMesh` arrays, shared)."""

    bc: np.ndarray
    blen: np.ndarray
    bnx: np.ndarray
    bny: np.ndarray
    bdelta: np.ndarray


@dataclass
class FVMesh:
    """Flat cell and face arrays of one rank (see module docstring)."""

    comm: Any
    n_own: int
    n_ext: int
    n_global: int
    gid: np.ndarray
    nvert: np.ndarray
    cvx: np.ndarray
    cvy: np.ndarray
    cx: np.ndarray
    cy: np.ndarray
    vol: np.ndarray
    # interior faces
    fo: np.ndarray
    fn: np.ndarray
    fa: np.ndarray  # (nf, 2) first end point
    fb: np.ndarray  # (nf, 2) second end point; normal = rot(b - a) points fo -> fn
    fnx: np.ndarray
    fny: np.ndarray
    flen: np.ndarray
    fmx: np.ndarray
    fmy: np.ndarray
    fdelta: np.ndarray
    fw: np.ndarray  # weight of the owner in the linear interpolation
    fe: np.ndarray  # (nf, 2) centroid-to-centroid vector over its normal part, d / (d . n)
    # boundary faces of owned cells
    bc: np.ndarray
    ba: np.ndarray
    bb: np.ndarray
    bnx: np.ndarray
    bny: np.ndarray
    blen: np.ndarray
    bmx: np.ndarray
    bmy: np.ndarray
    bdelta: np.ndarray
    be: np.ndarray  # (nb, 2) centroid-to-midpoint vector over its normal part
    btag: np.ndarray
    # vertex neighbours of owned cells: CSR over c * MAXNV + j
    vptr: np.ndarray
    vcells: np.ndarray
    # vertex keys (c * MAXNV + slot, into vptr) of each interior face's ends a and b
    fva: np.ndarray
    fvb: np.ndarray
    # cells around the end points of each interior face (swept-region candidates)
    cand_ptr: np.ndarray
    cand: np.ndarray
    halo: Halo
    groups: dict[str, int] = field(default_factory=dict)

    def boundary(self) -> BoundaryFaces:
        """The boundary-face arrays as one :class:`BoundaryFaces`."""
        return BoundaryFaces(self.bc, self.blen, self.bnx, self.bny, self.bdelta)

    def boundary_faces(self, name: str) -> np.ndarray:
        """Indices (into the boundary-face arrays) of the faces tagged ``name``."""
        if name not in self.groups:
            raise ConfigError(f"boundary group {name!r} is not in the mesh; allowed: "
                              f"{sorted(self.groups)}")
        return np.flatnonzero(self.btag == self.groups[name])


def _owned_polygons(mesh: Any) -> tuple[np.ndarray, np.ndarray]:
    """Counter-clockwise vertex polygons of the owned cells, (n, MAXNV, 2) and counts."""
    from hybrid.vof_fem import dolfinx_compat as dc

    tdim = mesh.topology.dim
    n_own = mesh.topology.index_map(tdim).size_local
    dofs = dc.cell_geometry_dofs(mesh)[:n_own]
    x = mesh.geometry.x[:, :2]
    nv = dofs.shape[1]
    if nv == 4:  # dolfinx quadrilaterals are tensor-ordered: walk 0, 1, 3, 2
        dofs = dofs[:, [0, 1, 3, 2]]
    elif nv != 3:
        raise ConfigError(f"mesh cells with {nv} geometry nodes are not supported: "
                          "affine triangles (3) or bilinear quadrilaterals (4) only")
    poly = x[dofs]  # (n, nv, 2)
    px, py = poly[..., 0], poly[..., 1]
    area = 0.5 * np.sum(px * np.roll(py, -1, axis=1) - np.roll(px, -1, axis=1) * py, axis=1)
    poly[area < 0] = poly[area < 0][:, ::-1]
    out = np.zeros((n_own, MAXNV, 2))
    out[:, :nv] = poly
    return out, np.full(n_own, nv, dtype=np.int64)


def _tagged_boundary_facets(mesh: Any, facet_tags: Any) -> tuple[np.ndarray, np.ndarray]:
    """(midpoints (k, 2), tags (k,)) of tagged facets on owned cells' physical boundary."""
    from hybrid.vof_fem import dolfinx_compat as dc

    if facet_tags is None or len(facet_tags.indices) == 0:
        return np.zeros((0, 2)), np.zeros(0, dtype=np.int64)
    tdim = mesh.topology.dim
    n_own = mesh.topology.index_map(tdim).size_local
    f2c = dc.connectivity(mesh, tdim - 1, tdim)
    facets = np.asarray(facet_tags.indices, dtype=np.int32)
    keep = np.array([len(f2c.links(f)) == 1 and f2c.links(f)[0] < n_own for f in facets],
                    dtype=bool)
    facets = facets[keep]
    tags = np.asarray(facet_tags.values)[keep].astype(np.int64)
    if len(facets) == 0:
        return np.zeros((0, 2)), tags
    geo = dc.entities_to_geometry(mesh, tdim - 1, facets, False)
    x = mesh.geometry.x[:, :2]
    mid = 0.5 * (x[geo[:, 0]] + x[geo[:, 1]])
    return mid, tags


def _allgather(comm: MPI.Comm, a: np.ndarray) -> np.ndarray:
    parts = comm.allgather(a)
    return np.concatenate(parts, axis=0) if parts else a


def build_fv_mesh(mesh: Any, facet_tags: Any, groups: Mapping[str, int],
                  kinds: Mapping[str, str], periods: list[np.ndarray],
                  comm: MPI.Comm) -> FVMesh:
    """Face and cell arrays of ``mesh`` (see module docstring).

    In the order of the module docstring: the cell polygons of all ranks gathered and
    their vertices matched by coordinates (:func:`_vertex_ids`), periodic vertices
    identified (:func:`_periodic_roots`), the extended cells with their vertex rings
    (:class:`_Extended`, :func:`_vertex_rings`), the interior and boundary faces
    (:func:`_faces`), the swept-region candidates of each face (:func:`_candidates`),
    both lists in a partition-independent order (:func:`_by_position`), the face
    geometry (:func:`_interior_geometry`, :func:`_boundary_geometry`) and the halo.

    Parameters
    ----------
    mesh : dolfinx mesh (2D).
    facet_tags : dolfinx MeshTags of facets (or None when the mesh has no boundary).
    groups : physical group name -> tag.
    kinds : group name -> boundary kind (``periodic``, ``wall``, ``slip``, ``coupled``,
        ``dirichlet``); every boundary facet must carry a tag named here.
    periods : translation vectors of the periodic directions, e.g. ``[(1, 0), (0, 2)]``.
    """
    for name in kinds:
        if name not in groups:
            raise ConfigError(f"regions.boundaries[{name!r}]: the mesh has no facet tag "
                              f"named {name!r}; its groups: {sorted(groups)}")
    tags = _Tags({int(groups[n]): k for n, k in kinds.items()},
                 {int(groups[n]): n for n in kinds}, dict(kinds))
    rank, size = comm.rank, comm.size
    poly, nvert = _owned_polygons(mesh)
    n_own = len(poly)
    counts = np.array(comm.allgather(n_own), dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(counts)])
    n_global = int(offsets[-1])
    gpoly = _allgather(comm, poly)
    gnv = _allgather(comm, nvert)
    owner_rank = np.repeat(np.arange(size), counts)
    my0 = int(offsets[rank])
    extent = float(np.ptp(gpoly[..., 0])) + float(np.ptp(gpoly[..., 1]))
    tol = 1e-9 * max(extent, 1e-300)

    valid = np.arange(MAXNV)[None, :] < gnv[:, None]
    vid, vertices, vcoord = _vertex_ids(gpoly, valid, tol)
    mid_l, tag_l = _tagged_boundary_facets(mesh, facet_tags)
    rid = _periodic_roots(comm, gpoly, gnv, vid, vertices, vcoord, mid_l, tag_l, periods,
                          tags, tol)
    ext = _Extended(my0, n_own, tol)
    vptr, vcells = _vertex_rings(ext, gpoly, gnv, rid, valid, len(vcoord))
    F, B = _faces(ext, gpoly, gnv, rid, mid_l, tag_l, tags)
    vp = np.array(vptr, dtype=np.int64)
    vc = np.array(vcells, dtype=np.int64)
    cand_ptr, cand = _candidates(vp, vc, F["base"], F["slot"], gnv[ext.cell])

    n_ext = len(ext.cell)
    gid = np.array(ext.cell, dtype=np.int64)
    shifts = np.array(ext.shift).reshape(-1, 2)
    epoly = gpoly[gid] + shifts[:, None, :]
    env = gnv[gid]
    cvx = np.ascontiguousarray(epoly[..., 0])
    cvy = np.ascontiguousarray(epoly[..., 1])
    vol, cx, cy = _centroids(cvx, cvy, env)
    qx, qy = np.round(cx / tol).astype(np.int64), np.round(cy / tol).astype(np.int64)
    vc = np.array(_by_position(vp, vc.tolist(), qx, qy), dtype=np.int64)
    cand = _by_position(cand_ptr, cand, qx, qy)

    inner = _interior_geometry(F, cx, cy)
    bound = _boundary_geometry(B, cx, cy)
    halo_cells = gid[n_own:]
    halo = Halo(comm, n_own, owner_rank[halo_cells].astype(np.int64),
                (halo_cells - offsets[owner_rank[halo_cells]]).astype(np.int64))
    return FVMesh(
        comm=comm, n_own=n_own, n_ext=n_ext, n_global=n_global, gid=gid,
        nvert=env.astype(np.int64), cvx=cvx, cvy=cvy, cx=cx, cy=cy, vol=vol,
        **inner, **bound, btag=np.array(B["tag"], dtype=np.int64),
        vptr=vp, vcells=vc,
        fva=np.array(F["va"], dtype=np.int64), fvb=np.array(F["vb"], dtype=np.int64),
        cand_ptr=np.array(cand_ptr, dtype=np.int64), cand=np.array(cand, dtype=np.int64),
        halo=halo, groups={n: int(groups[n]) for n in kinds},
    )


@dataclass(frozen=True)
class _Tags:
    """The scene's boundary kinds by facet tag, and the tags' names (for messages)."""

    kind: dict[int, str]
    name: dict[int, str]
    kinds: dict[str, str]


class _PointTable:
    """Values keyed by a point rounded to the tolerance ``tol``; a look-up also tries
    the eight neighbouring keys (a point within round-off of a key's cell border), in
    the order ``dx, dy`` in ``(0, -1, 1)``."""

    def __init__(self, tol: float, table: dict | None = None) -> None:
        self.tol = tol
        self.table = {} if table is None else table

    def get(self, pt: np.ndarray, default: Any = -1) -> Any:
        k0 = np.round(pt / self.tol).astype(np.int64)
        for dx in (0, -1, 1):
            for dy in (0, -1, 1):
                v = self.table.get((int(k0[0]) + dx, int(k0[1]) + dy))
                if v is not None:
                    return v
        return default


def _vertex_ids(gpoly: np.ndarray, valid: np.ndarray, tol: float
                ) -> tuple[np.ndarray, _PointTable, np.ndarray]:
    """Vertices by coordinates: the id of each cell's vertex slot (-1 where the cell has
    fewer vertices), the table rounded point -> id, and the id's coordinates."""
    n_global = len(gpoly)
    keys = np.round(gpoly / tol).astype(np.int64)  # (Ng, MAXNV, 2)
    flat = keys[valid]
    uniq, inv = np.unique(flat, axis=0, return_inverse=True)
    vid = np.full((n_global, MAXNV), -1, dtype=np.int64)
    vid[valid] = inv.reshape(-1)
    table = _PointTable(tol, {(int(k[0]), int(k[1])): i for i, k in enumerate(uniq)})
    vcoord = np.zeros((len(uniq), 2))
    vcoord[vid[valid]] = gpoly[valid]
    return vid, table, vcoord


def _periodic_roots(comm: MPI.Comm, gpoly: np.ndarray, gnv: np.ndarray, vid: np.ndarray,
                    vertices: _PointTable, vcoord: np.ndarray, mid_l: np.ndarray,
                    tag_l: np.ndarray, periods: list[np.ndarray], tags: _Tags,
                    tol: float) -> np.ndarray:
    """Vertex ids with periodic partners identified: each periodic facet is paired with
    the facet at its midpoint translated by a period, and its two vertices with the
    translated ones (union-find, the smaller id the root). Returns the root id of every
    cell's vertex slot (-1 where there is none)."""
    n_vert = len(vcoord)
    parent = np.arange(n_vert)

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    gmid = _allgather(comm, mid_l)
    gtag = _allgather(comm, tag_l)
    periodic_tags = {t for t, k in tags.kind.items() if k == "periodic"}
    per = np.array([t in periodic_tags for t in gtag], dtype=bool)
    pmid, ptag = gmid[per], gtag[per]
    if len(pmid) and not periods:
        raise ConfigError(f"boundary group {tags.name[int(ptag[0])]!r} is periodic but the "
                          "domain has no periodic direction (domain.periodic)")
    mids = _PointTable(tol, {tuple(np.round(m / tol).astype(np.int64)): i
                             for i, m in enumerate(pmid)})
    # facet end points: from the global polygons (the facet is an edge of its cell)
    edges = _PointTable(tol, _edge_table(gpoly, vid, gnv, tol) if len(pmid) else {})
    for i, m in enumerate(pmid):
        partner = -1
        shift = None
        for t in periods:
            for sgn in (1.0, -1.0):
                j = mids.get(m + sgn * t)
                if j >= 0:
                    partner, shift = j, sgn * t
                    break
            if partner >= 0:
                break
        if partner < 0:
            raise ConfigError(
                f"periodic boundary {tags.name[int(ptag[i])]!r}: the facet at "
                f"({m[0]:.6g}, {m[1]:.6g}) has no partner at a translated midpoint "
                f"(periods {[tuple(map(float, t)) for t in periods]}): non-conforming "
                "periodic pair")
        va, vb = edges.get(m, (-1, -1))
        if va < 0:
            raise ConfigError(f"periodic boundary {tags.name[int(ptag[i])]!r}: facet at "
                              f"({m[0]:.6g}, {m[1]:.6g}) is not an edge of a cell")
        for v in (va, vb):
            w = vertices.get(vcoord[v] + shift)
            if w < 0:
                raise ConfigError(
                    f"periodic boundary {tags.name[int(ptag[i])]!r}: vertex at "
                    f"({vcoord[v][0]:.6g}, {vcoord[v][1]:.6g}) of the facet at "
                    f"({m[0]:.6g}, {m[1]:.6g}) has no translated partner node: "
                    "non-conforming periodic pair")
            ra, rb = find(v), find(w)
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
    root = np.array([find(i) for i in range(n_vert)], dtype=np.int64)
    return np.where(vid >= 0, root[np.maximum(vid, 0)], -1)


class _Extended:
    """The extended cells of this rank: the owned ones (global ``my0 + c`` at ``c``),
    then each (global cell, periodic shift) met by :meth:`index`, numbered in the order
    met. ``cell[e]``: global index, ``shift[e]``: translation into the owned frame."""

    def __init__(self, my0: int, n_own: int, tol: float) -> None:
        self.my0, self.n_own, self.tol = my0, n_own, tol
        self.key: dict[tuple[int, int, int], int] = {}
        self.cell: list[int] = []
        self.shift: list[np.ndarray] = []
        for c in range(n_own):
            g = my0 + c
            self.key[(g, 0, 0)] = c
            self.cell.append(g)
            self.shift.append(np.zeros(2))

    def index(self, d: int, shift: np.ndarray) -> int:
        """Extended index of global cell ``d`` translated by ``shift`` (a shift within
        round-off of zero is none), added when new."""
        sk = np.round(shift / self.tol).astype(np.int64)
        if abs(sk[0]) <= 2 and abs(sk[1]) <= 2:
            sk[:] = 0
            shift = np.zeros(2)
        key = (int(d), int(sk[0]), int(sk[1]))
        e = self.key.get(key)
        if e is None:
            e = len(self.cell)
            self.key[key] = e
            self.cell.append(int(d))
            self.shift.append(np.asarray(shift, dtype=float))
        return e


def _vertex_rings(ext: _Extended, gpoly: np.ndarray, gnv: np.ndarray, rid: np.ndarray,
                  valid: np.ndarray, n_vert: int) -> tuple[list[int], list[int]]:
    """The cells around every vertex of every owned cell, as extended cells (CSR over
    ``c * MAXNV + j``): every (cell, slot) whose vertex has the same root, in the frame
    of the owned cell's vertex."""
    n_global = len(gpoly)
    cells_g = np.repeat(np.arange(n_global), MAXNV).reshape(n_global, MAXNV)
    slots_g = np.tile(np.arange(MAXNV), n_global).reshape(n_global, MAXNV)
    r_flat, c_flat, s_flat = rid[valid], cells_g[valid], slots_g[valid]
    order = np.argsort(r_flat, kind="stable")
    r_sorted, c_sorted, s_sorted = r_flat[order], c_flat[order], s_flat[order]
    rstart = np.searchsorted(r_sorted, np.arange(n_vert), side="left")
    rend = np.searchsorted(r_sorted, np.arange(n_vert), side="right")
    my0, n_own = ext.my0, ext.n_own
    vptr = [0]
    vcells: list[int] = []
    for c in range(n_own):
        g = my0 + c
        for j in range(MAXNV):
            if j < gnv[g]:
                r = rid[g, j]
                for q in range(rstart[r], rend[r]):
                    d, k = int(c_sorted[q]), int(s_sorted[q])
                    vcells.append(ext.index(d, gpoly[g, j] - gpoly[d, k]))
            vptr.append(len(vcells))
    return vptr, vcells


def _faces(ext: _Extended, gpoly: np.ndarray, gnv: np.ndarray, rid: np.ndarray,
           mid_l: np.ndarray, tag_l: np.ndarray, tags: _Tags
           ) -> tuple[dict[str, list], dict[str, list]]:
    """Interior faces ``F`` and boundary faces ``B`` of the owned cells, by root edges.

    Cell edges with the same pair of root vertices are one face: two cells, an interior
    face oriented from the lower global index to the higher, built in the frame of each
    owned member (once when both are owned in the same frame); one cell, a boundary
    face with the tag of this rank's tagged facet at its midpoint. ``F``: owner and
    neighbour (extended), end points, the owned cell it was built from and its edge
    slot, the vertex keys of its ends; ``B``: owned cell, end points, tag."""
    my0, n_own = ext.my0, ext.n_own
    n_global = len(gpoly)
    ekeys, ecell, eslot = [], [], []
    for j in range(MAXNV):
        has = gnv > j
        j1 = np.where(j + 1 < gnv, j + 1, 0)
        r0 = rid[:, j]
        r1 = rid[np.arange(n_global), j1]
        lo, hi = np.minimum(r0, r1), np.maximum(r0, r1)
        ekeys.append(np.column_stack([lo, hi])[has])
        ecell.append(np.arange(n_global)[has])
        eslot.append(np.full(int(has.sum()), j))
    ek = np.concatenate(ekeys)
    ec = np.concatenate(ecell)
    es = np.concatenate(eslot)
    order = np.lexsort((ek[:, 1], ek[:, 0]))
    ek, ec, es = ek[order], ec[order], es[order]
    same_next = np.all(ek[1:] == ek[:-1], axis=1)
    grp_start = np.concatenate([[0], np.flatnonzero(~same_next) + 1])
    grp_end = np.concatenate([grp_start[1:], [len(ek)]])
    mine = (ec >= my0) & (ec < my0 + n_own)
    local_tags = _PointTable(ext.tol, {tuple(np.round(m / ext.tol).astype(np.int64)): int(t)
                                       for m, t in zip(mid_l, tag_l)})

    F: dict[str, list] = {k: [] for k in ("fo", "fn", "a", "b", "base", "slot", "va", "vb")}
    B: dict[str, list] = {k: [] for k in ("bc", "a", "b", "tag")}
    for s0, s1 in zip(grp_start, grp_end):
        if not np.any(mine[s0:s1]):
            continue
        n_in = s1 - s0
        if n_in > 2:
            p = gpoly[ec[s0], es[s0]]
            raise ConfigError(f"mesh edge at ({p[0]:.6g}, {p[1]:.6g}) is shared by {n_in} "
                              "cells (a periodic direction needs at least 3 cells across, or "
                              "the mesh is non-manifold)")
        if n_in == 1:
            _boundary_face(B, int(ec[s0]), int(es[s0]), gpoly, gnv, local_tags, tags, my0)
            continue
        (g1, j1), (g2, j2) = (int(ec[s0]), int(es[s0])), (int(ec[s0 + 1]), int(es[s0 + 1]))
        if g1 == g2:
            p = gpoly[g1, j1]
            raise ConfigError(f"cell at ({p[0]:.6g}, {p[1]:.6g}) is its own periodic "
                              "neighbour: at least two cells across a periodic direction")
        if g1 > g2:
            (g1, j1), (g2, j2) = (g2, j2), (g1, j1)
        # oriented from g1 (lower global index) to g2; built in the frame of each owned
        # member; a face between two owned cells in the same frame is built once
        for base, bj, other in ((g1, j1, g2), (g2, j2, g1)):
            if not (my0 <= base < my0 + n_own):
                continue
            a = gpoly[base, bj]
            b = gpoly[base, (bj + 1) % gnv[base]]
            r_a = rid[base, bj]
            ko = [k for k in range(gnv[other]) if rid[other, k] == r_a][0]
            e_other = ext.index(other, a - gpoly[other, ko])
            if e_other < n_own and base == g2:
                continue  # both owned here, same frame: built from g1 already
            e_base = base - my0
            if base == g1:
                F["fo"].append(e_base)
                F["fn"].append(e_other)
            else:
                a, b = b, a
                F["fo"].append(e_other)
                F["fn"].append(e_base)
            F["a"].append(a)
            F["b"].append(b)
            F["base"].append(e_base)
            F["slot"].append(bj)
            j_next = (bj + 1) % int(gnv[base])
            F["va"].append(e_base * MAXNV + (bj if base == g1 else j_next))
            F["vb"].append(e_base * MAXNV + (j_next if base == g1 else bj))
    return F, B


def _boundary_face(B: dict[str, list], g: int, j: int, gpoly: np.ndarray, gnv: np.ndarray,
                   local_tags: _PointTable, tags: _Tags, my0: int) -> None:
    """Append edge ``j`` of owned cell ``g`` (global), an edge of no other cell, to the
    boundary faces ``B``; its tag must be one the scene names, and not periodic."""
    a = gpoly[g, j]
    b = gpoly[g, (j + 1) % gnv[g]]
    m = 0.5 * (a + b)
    t = local_tags.get(m)
    if t < 0 or t not in tags.kind:
        named = "untagged" if t < 0 else f"tag {t} not named in regions.boundaries"
        raise ConfigError(
            f"boundary facet at ({m[0]:.6g}, {m[1]:.6g}) is {named}; the scene "
            f"must name a kind for every boundary group (known: {tags.kinds})")
    if tags.kind[t] == "periodic":
        raise ConfigError(
            f"periodic boundary {tags.name[t]!r}: facet at ({m[0]:.6g}, {m[1]:.6g}) "
            "found no partner cell: non-conforming periodic pair")
    B["bc"].append(g - my0)
    B["a"].append(a)
    B["b"].append(b)
    B["tag"].append(t)


def _candidates(vp: np.ndarray, vc: np.ndarray, base: list[int], slot: list[int],
                nv_ext: np.ndarray) -> tuple[list[int], list[int]]:
    """Candidate cells of each face's swept region (CSR): the cells around its two end
    points, from the vertex rings ``vp, vc`` of the owned cell it was built from."""
    cand_ptr = [0]
    cand: list[int] = []
    for e_base, bj in zip(base, slot):
        nvb = int(nv_ext[e_base])
        ks = (e_base * MAXNV + bj, e_base * MAXNV + (bj + 1) % nvb)
        cells = sorted(set(vc[vp[ks[0]]:vp[ks[0] + 1]]) | set(vc[vp[ks[1]]:vp[ks[1] + 1]]))
        cand.extend(cells)
        cand_ptr.append(len(cand))
    return cand_ptr, cand


def _by_position(ptr: list[int] | np.ndarray, items: list[int], qx: np.ndarray,
                 qy: np.ndarray) -> list[int]:
    """Each CSR row of ``items`` (extended cells) sorted by cell centroid (``qx, qy``
    rounded to the tolerance; ``y`` first). Vertex rings and swept-region candidates
    in this partition-independent order make the sums over them (vertex velocities,
    Youngs gradients, swept pieces) run in the same order on any number of ranks, so a
    face on a partition boundary gets the same flux on both of its ranks and the serial
    one (phase mass conserved exactly)."""
    if not items:
        return items
    it = np.array(items, dtype=np.int64)
    seg = np.repeat(np.arange(len(ptr) - 1), np.diff(ptr))
    return it[np.lexsort((qx[it], qy[it], seg))].tolist()


def _interior_geometry(F: dict[str, list], cx: np.ndarray, cy: np.ndarray
                       ) -> dict[str, np.ndarray]:
    r"""Interior-face arrays of :class:`FVMesh` (``fo`` ... ``fe``): normal
    ``rot(b - a) / L``, length, midpoint, the centroid distances along the normal
    ``d_P = (m - x_P) . n``, ``d_N = (x_N - m) . n`` (both positive, else the cell is
    degenerate or inverted), ``delta = d_P + d_N``, ``e = (x_N - x_P) / delta`` and the
    owner's interpolation weight ``w = d_N / delta``."""
    fo = np.array(F["fo"], dtype=np.int64)
    fn = np.array(F["fn"], dtype=np.int64)
    fa = np.array(F["a"]).reshape(-1, 2)
    fb = np.array(F["b"]).reshape(-1, 2)
    e = fb - fa
    flen = np.hypot(e[:, 0], e[:, 1])
    fnx, fny = e[:, 1] / flen, -e[:, 0] / flen
    fmx, fmy = 0.5 * (fa[:, 0] + fb[:, 0]), 0.5 * (fa[:, 1] + fb[:, 1])
    dP = (fmx - cx[fo]) * fnx + (fmy - cy[fo]) * fny
    dN = (cx[fn] - fmx) * fnx + (cy[fn] - fmy) * fny
    if np.any(dP <= 0) or np.any(dN <= 0):
        bad = np.flatnonzero((dP <= 0) | (dN <= 0))[0]
        raise ConfigError(f"face at ({fmx[bad]:.6g}, {fmy[bad]:.6g}): a cell centroid lies "
                          "on the wrong side of the face (degenerate or inverted cell)")
    fdelta = dP + dN
    fe = np.column_stack([cx[fn] - cx[fo], cy[fn] - cy[fo]]) / fdelta[:, None]
    fw = dN / fdelta
    return dict(fo=fo, fn=fn, fa=fa, fb=fb, fnx=fnx, fny=fny, flen=flen, fmx=fmx, fmy=fmy,
                fdelta=fdelta, fw=fw, fe=fe)


def _boundary_geometry(B: dict[str, list], cx: np.ndarray, cy: np.ndarray
                       ) -> dict[str, np.ndarray]:
    """Boundary-face arrays of :class:`FVMesh` (``bc`` ... ``be``): outward normal,
    length, midpoint, the centroid distance along the normal ``delta = (m - x_P) . n``
    and ``e = (m - x_P) / delta``."""
    bc = np.array(B["bc"], dtype=np.int64)
    ba = np.array(B["a"]).reshape(-1, 2)
    bb = np.array(B["b"]).reshape(-1, 2)
    e = bb - ba
    blen = np.hypot(e[:, 0], e[:, 1]) if len(bc) else np.zeros(0)
    bnx = e[:, 1] / blen if len(bc) else np.zeros(0)
    bny = -e[:, 0] / blen if len(bc) else np.zeros(0)
    bmx = 0.5 * (ba[:, 0] + bb[:, 0]) if len(bc) else np.zeros(0)
    bmy = 0.5 * (ba[:, 1] + bb[:, 1]) if len(bc) else np.zeros(0)
    bdelta = (bmx - cx[bc]) * bnx + (bmy - cy[bc]) * bny if len(bc) else np.zeros(0)
    be = (np.column_stack([bmx - cx[bc], bmy - cy[bc]]) / bdelta[:, None] if len(bc)
          else np.zeros((0, 2)))
    return dict(bc=bc, ba=ba, bb=bb, bnx=bnx, bny=bny, blen=blen, bmx=bmx, bmy=bmy,
                bdelta=bdelta, be=be)


def _centroids(px: np.ndarray, py: np.ndarray, nv: np.ndarray):
    """Area and centroid of polygons with ``nv`` valid vertices (ccw)."""
    n, mx = px.shape
    idx = np.arange(mx)[None, :]
    nxt = np.where(idx + 1 < nv[:, None], idx + 1, 0)
    x1 = np.take_along_axis(px, nxt, axis=1)
    y1 = np.take_along_axis(py, nxt, axis=1)
    valid = idx < nv[:, None]
    cr = np.where(valid, px * y1 - x1 * py, 0.0)
    a = 0.5 * cr.sum(axis=1)
    cx = np.sum(np.where(valid, (px + x1) * cr, 0.0), axis=1) / (6.0 * a)
    cy = np.sum(np.where(valid, (py + y1) * cr, 0.0), axis=1) / (6.0 * a)
    return a, cx, cy


def _edge_table(gpoly: np.ndarray, vid: np.ndarray, nv: np.ndarray, tol: float) -> dict:
    """Rounded edge midpoint -> (vertex id, vertex id) over all cells' edges."""
    table: dict = {}
    n = len(gpoly)
    rows = np.arange(n)
    for j in range(MAXNV):
        has = nv > j
        j1 = np.where(j + 1 < nv, j + 1, 0)
        mid = 0.5 * (gpoly[rows, j] + gpoly[rows, j1])[has]
        keys = np.round(mid / tol).astype(np.int64)
        va, vb = vid[rows, j][has], vid[rows, j1][has]
        table.update({(int(k[0]), int(k[1])): (int(a), int(b))
                      for k, a, b in zip(keys, va, vb)})
    return table

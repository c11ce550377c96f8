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
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np
from mpi4py import MPI

from hybrid.errors import ConfigError
from hybrid.vof_fem.halo import Halo

MAXNV = 4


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
    tag_kind = {int(groups[n]): k for n, k in kinds.items()}
    tag_name = {int(groups[n]): n for n in kinds}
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

    # ---- vertices by coordinates
    valid = np.arange(MAXNV)[None, :] < gnv[:, None]
    keys = np.round(gpoly / tol).astype(np.int64)  # (Ng, MAXNV, 2)
    flat = keys[valid]
    uniq, inv = np.unique(flat, axis=0, return_inverse=True)
    vid = np.full((n_global, MAXNV), -1, dtype=np.int64)
    vid[valid] = inv.reshape(-1)
    key_to_vid = {(int(k[0]), int(k[1])): i for i, k in enumerate(uniq)}
    vcoord = np.zeros((len(uniq), 2))
    vcoord[vid[valid]] = gpoly[valid]

    def lookup(pt: np.ndarray) -> int:
        k0 = np.round(pt / tol).astype(np.int64)
        for dx in (0, -1, 1):
            for dy in (0, -1, 1):
                v = key_to_vid.get((int(k0[0]) + dx, int(k0[1]) + dy))
                if v is not None:
                    return v
        return -1

    # ---- periodic pairing by translated midpoints, vertices identified (union-find)
    parent = np.arange(len(uniq))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    mid_l, tag_l = _tagged_boundary_facets(mesh, facet_tags)
    gmid = _allgather(comm, mid_l)
    gtag = _allgather(comm, tag_l)
    periodic_tags = {t for t, k in tag_kind.items() if k == "periodic"}
    per = np.array([t in periodic_tags for t in gtag], dtype=bool)
    pmid, ptag = gmid[per], gtag[per]
    if len(pmid) and not periods:
        raise ConfigError(f"boundary group {tag_name[int(ptag[0])]!r} is periodic but the "
                          "domain has no periodic direction (domain.periodic)")
    mid_index = {tuple(np.round(m / tol).astype(np.int64)): i for i, m in enumerate(pmid)}

    def find_mid(pt: np.ndarray) -> int:
        k0 = np.round(pt / tol).astype(np.int64)
        for dx in (0, -1, 1):
            for dy in (0, -1, 1):
                i = mid_index.get((int(k0[0]) + dx, int(k0[1]) + dy))
                if i is not None:
                    return i
        return -1

    # facet end points: from the global polygons (the facet is an edge of its cell)
    edge_table = _edge_table(gpoly, vid, gnv, tol) if len(pmid) else {}

    def edge_lookup(pt: np.ndarray) -> tuple[int, int]:
        k0 = np.round(pt / tol).astype(np.int64)
        for dx in (0, -1, 1):
            for dy in (0, -1, 1):
                e = edge_table.get((int(k0[0]) + dx, int(k0[1]) + dy))
                if e is not None:
                    return e
        return (-1, -1)
    for i, m in enumerate(pmid):
        partner = -1
        shift = None
        for t in periods:
            for sgn in (1.0, -1.0):
                j = find_mid(m + sgn * t)
                if j >= 0:
                    partner, shift = j, sgn * t
                    break
            if partner >= 0:
                break
        if partner < 0:
            raise ConfigError(
                f"periodic boundary {tag_name[int(ptag[i])]!r}: the facet at "
                f"({m[0]:.6g}, {m[1]:.6g}) has no partner at a translated midpoint "
                f"(periods {[tuple(map(float, t)) for t in periods]}): non-conforming "
                "periodic pair")
        va, vb = edge_lookup(m)
        if va < 0:
            raise ConfigError(f"periodic boundary {tag_name[int(ptag[i])]!r}: facet at "
                              f"({m[0]:.6g}, {m[1]:.6g}) is not an edge of a cell")
        for v in (va, vb):
            w = lookup(vcoord[v] + shift)
            if w < 0:
                raise ConfigError(
                    f"periodic boundary {tag_name[int(ptag[i])]!r}: vertex at "
                    f"({vcoord[v][0]:.6g}, {vcoord[v][1]:.6g}) of the facet at "
                    f"({m[0]:.6g}, {m[1]:.6g}) has no translated partner node: "
                    "non-conforming periodic pair")
            ra, rb = find(v), find(w)
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
    root = np.array([find(i) for i in range(len(uniq))], dtype=np.int64)
    rid = np.where(vid >= 0, root[np.maximum(vid, 0)], -1)

    # ---- vertex incidence by root: (root, cell, slot)
    cells_g = np.repeat(np.arange(n_global), MAXNV).reshape(n_global, MAXNV)
    slots_g = np.tile(np.arange(MAXNV), n_global).reshape(n_global, MAXNV)
    r_flat, c_flat, s_flat = rid[valid], cells_g[valid], slots_g[valid]
    order = np.argsort(r_flat, kind="stable")
    r_sorted, c_sorted, s_sorted = r_flat[order], c_flat[order], s_flat[order]
    rstart = np.searchsorted(r_sorted, np.arange(len(uniq)), side="left")
    rend = np.searchsorted(r_sorted, np.arange(len(uniq)), side="right")

    # ---- extended cells: owned, then halo (cell, shift)
    ext_key: dict[tuple[int, int, int], int] = {}
    ext_cell: list[int] = []
    ext_shift: list[np.ndarray] = []
    for c in range(n_own):
        g = my0 + c
        ext_key[(g, 0, 0)] = c
        ext_cell.append(g)
        ext_shift.append(np.zeros(2))

    def gid_of(e: int) -> int:
        return ext_cell[e]

    def ext_index(d: int, shift: np.ndarray) -> int:
        sk = np.round(shift / tol).astype(np.int64)
        if abs(sk[0]) <= 2 and abs(sk[1]) <= 2:
            sk[:] = 0
            shift = np.zeros(2)
        key = (int(d), int(sk[0]), int(sk[1]))
        e = ext_key.get(key)
        if e is None:
            e = len(ext_cell)
            ext_key[key] = e
            ext_cell.append(int(d))
            ext_shift.append(np.asarray(shift, dtype=float))
        return e

    vptr = [0]
    vcells: list[int] = []
    for c in range(n_own):
        g = my0 + c
        for j in range(MAXNV):
            if j < gnv[g]:
                r = rid[g, j]
                for q in range(rstart[r], rend[r]):
                    d, k = int(c_sorted[q]), int(s_sorted[q])
                    vcells.append(ext_index(d, gpoly[g, j] - gpoly[d, k]))
            vptr.append(len(vcells))

    # ---- faces by root edges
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

    local_mid, local_tag = mid_l, tag_l
    local_mid_index = {tuple(np.round(m / tol).astype(np.int64)): int(t)
                       for m, t in zip(local_mid, local_tag)}

    def local_tag_at(pt: np.ndarray) -> int:
        k0 = np.round(pt / tol).astype(np.int64)
        for dx in (0, -1, 1):
            for dy in (0, -1, 1):
                t = local_mid_index.get((int(k0[0]) + dx, int(k0[1]) + dy))
                if t is not None:
                    return t
        return -1

    F = {k: [] for k in ("fo", "fn", "a", "b", "base", "slot", "va", "vb")}
    B = {k: [] for k in ("bc", "a", "b", "tag")}
    for s0, s1 in zip(grp_start, grp_end):
        if not np.any(mine[s0:s1]):
            continue
        n_in = s1 - s0
        if n_in > 2:
            p = gpoly[ec[s0], es[s0]]
            raise ConfigError(f"mesh edge at ({p[0]:.6g}, {p[1]:.6g}) is shared by {n_in} "
                              "cells (a periodic direction needs at least 3 cells across, or the mesh is "
                              "non-manifold)")
        if n_in == 1:
            g, j = int(ec[s0]), int(es[s0])
            a = gpoly[g, j]
            b = gpoly[g, (j + 1) % gnv[g]]
            m = 0.5 * (a + b)
            t = local_tag_at(m)
            if t < 0 or t not in tag_kind:
                named = "untagged" if t < 0 else f"tag {t} not named in regions.boundaries"
                raise ConfigError(
                    f"boundary facet at ({m[0]:.6g}, {m[1]:.6g}) is {named}; the scene "
                    f"must name a kind for every boundary group (known: {dict(kinds)})")
            if tag_kind[t] == "periodic":
                raise ConfigError(
                    f"periodic boundary {tag_name[t]!r}: facet at ({m[0]:.6g}, {m[1]:.6g}) "
                    "found no partner cell: non-conforming periodic pair")
            B["bc"].append(g - my0)
            B["a"].append(a)
            B["b"].append(b)
            B["tag"].append(t)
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
            e_other = ext_index(other, a - gpoly[other, ko])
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

    # candidate cells of each face's swept region: the cells around its end points
    vp = np.array(vptr, dtype=np.int64)
    vc = np.array(vcells, dtype=np.int64)
    cand_ptr = [0]
    cand: list[int] = []
    for e_base, bj in zip(F["base"], F["slot"]):
        nvb = int(gnv[gid_of(e_base)])
        ks = (e_base * MAXNV + bj, e_base * MAXNV + (bj + 1) % nvb)
        cells = sorted(set(vc[vp[ks[0]]:vp[ks[0] + 1]]) | set(vc[vp[ks[1]]:vp[ks[1] + 1]]))
        cand.extend(cells)
        cand_ptr.append(len(cand))

    n_ext = len(ext_cell)
    gid = np.array(ext_cell, dtype=np.int64)
    shifts = np.array(ext_shift).reshape(-1, 2)
    epoly = gpoly[gid] + shifts[:, None, :]
    env = gnv[gid]
    cvx = np.ascontiguousarray(epoly[..., 0])
    cvy = np.ascontiguousarray(epoly[..., 1])
    vol, cx, cy = _centroids(cvx, cvy, env)
    # vertex rings and swept-region candidates in a partition-independent order, by cell
    # centroid: sums over them (vertex velocities, Youngs gradients, swept pieces) run in
    # the same order on any number of ranks, so a face on a partition boundary gets the
    # same flux on both of its ranks and the serial one (phase mass conserved exactly)
    qx, qy = np.round(cx / tol).astype(np.int64), np.round(cy / tol).astype(np.int64)

    def by_position(ptr: list[int] | np.ndarray, items: list[int]) -> list[int]:
        if not items:
            return items
        it = np.array(items, dtype=np.int64)
        seg = np.repeat(np.arange(len(ptr) - 1), np.diff(ptr))
        return it[np.lexsort((qx[it], qy[it], seg))].tolist()

    vc = np.array(by_position(vp, vc.tolist()), dtype=np.int64)
    cand = by_position(cand_ptr, cand)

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

    halo_cells = gid[n_own:]
    halo = Halo(comm, n_own, owner_rank[halo_cells].astype(np.int64),
                (halo_cells - offsets[owner_rank[halo_cells]]).astype(np.int64))
    return FVMesh(
        comm=comm, n_own=n_own, n_ext=n_ext, n_global=n_global, gid=gid,
        nvert=env.astype(np.int64), cvx=cvx, cvy=cvy, cx=cx, cy=cy, vol=vol,
        fo=fo, fn=fn, fa=fa, fb=fb, fnx=fnx, fny=fny, flen=flen, fmx=fmx, fmy=fmy,
        fdelta=fdelta, fw=fw, fe=fe,
        bc=bc, ba=ba, bb=bb, bnx=bnx, bny=bny, blen=blen, bmx=bmx, bmy=bmy,
        bdelta=bdelta, be=be, btag=np.array(B["tag"], dtype=np.int64),
        vptr=vp, vcells=vc,
        fva=np.array(F["va"], dtype=np.int64), fvb=np.array(F["vb"], dtype=np.int64),
        cand_ptr=np.array(cand_ptr, dtype=np.int64), cand=np.array(cand, dtype=np.int64),
        halo=halo, groups={n: int(groups[n]) for n in kinds},
    )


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

"""Static ghost particles: the SPH lattice continued into the VoF side of the interface.

Ghosts sit on the SPH particles' lattice (spacing ``dx``, points
``domain.lo + (i + 1/2) dx``) outside the SPH region, in the band of width
``H = h_over_dx dx`` around it: signed distance in ``(0, H]``. With periodic domain
directions the SPH region's periodic images count (a point whose image is inside the SPH
region is a particle, not a ghost) and ghost positions are wrapped into the domain. A
ghost that would leave the domain through a non-periodic side, or that no VoF cell
contains, means the band leaves the VoF domain: a set-up error.

Every rank holds all ghost positions (they are static and few: one band of width ``H``);
each ghost belongs to the rank owning its containing cell (the lowest global cell index
when it lies on a cell boundary), which evaluates its VoF state.

Each step a ghost takes the outer domain's state (seed III.C, step 1): its fluid is the
one of largest ``alpha``, its density that fluid's EOS of ``p``
(:func:`ghost_fluid_density`), and its mass ``rho dx^2`` so that its volume stays the
lattice's ``dx^2`` when its fluid changes (:func:`set_ghost_rows`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from mpi4py import MPI

from numba import njit

from hybrid.eos import density
from hybrid.errors import ConfigError
from hybrid.vof_fem import dolfinx_compat as compat
from hybrid.vof_fem import mesh as vm

_NONE = np.iinfo(np.int64).max


@dataclass(frozen=True)
class Ghosts:
    """Ghost particles (all of them on every rank) and their VoF cells.

    Attributes
    ----------
    x : (G, 2) positions, wrapped into the domain.
    index : (G, 2) lattice indices ``(i, j)``: ``x = lo + (index + 1/2) dx``.
    distance : (G,) signed distance to the SPH region (in ``(0, H]``).
    global_cell : (G,) global index of the containing VoF cell.
    owned : indices (into ``x``) of the ghosts whose cell this rank owns.
    cell : local cell index of each owned ghost (aligned with ``owned``).
    dx, H : lattice spacing and band width.
    """

    x: np.ndarray
    index: np.ndarray
    distance: np.ndarray
    global_cell: np.ndarray
    owned: np.ndarray
    cell: np.ndarray
    dx: float
    H: float

    def __len__(self) -> int:
        return len(self.x)


def periodic_signed_distance(shape: Any, x: np.ndarray, size: tuple[float, float],
                             periodic: tuple[bool, bool]) -> np.ndarray:
    """Signed distance to ``shape`` and its images along the periodic directions."""
    shifts = [np.array([-s, 0.0, s]) if p else np.array([0.0]) for s, p in zip(size, periodic)]
    best = np.full(len(x), np.inf)
    for sx in shifts[0]:
        for sy in shifts[1]:
            best = np.minimum(best, shape.signed_distance(x + np.array([sx, sy])))
    return best


def band_lattice(shape: Any, lo: tuple[float, float], hi: tuple[float, float],
                 periodic: tuple[bool, bool], dx: float, H: float) -> tuple[np.ndarray, np.ndarray]:
    """Lattice points outside ``shape`` within ``H`` of it (no mesh involved); beyond a
    non-periodic side that the shape reaches (a wall: its wall particles are the outside
    there) none.

    Returns
    -------
    index : (G, 2) lattice indices, wrapped along periodic directions, sorted.
    distance : (G,) their signed distances.

    Raises
    ------
    ConfigError
        If the band crosses a non-periodic side of the domain that the shape does not
        reach.
    """
    lo_a, hi_a = np.asarray(lo, float), np.asarray(hi, float)
    size = hi_a - lo_a
    counts = np.rint(size / dx).astype(np.int64)
    (blo, bhi) = shape.bounds()
    first = np.floor((np.asarray(blo) - H - lo_a) / dx - 0.5).astype(np.int64) - 1
    last = np.ceil((np.asarray(bhi) + H - lo_a) / dx - 0.5).astype(np.int64) + 1
    axes = []
    for a in range(2):
        if periodic[a]:
            idx = np.arange(first[a], last[a] + 1) % counts[a]
            axes.append(np.unique(idx))
        else:
            axes.append(np.arange(first[a], last[a] + 1))
    ii, jj = np.meshgrid(axes[0], axes[1], indexing="ij")
    index = np.column_stack([ii.ravel(), jj.ravel()])
    x = lo_a + (index + 0.5) * dx
    dist = periodic_signed_distance(shape, x, tuple(size), periodic)
    keep = (dist > 0.0) & (dist <= H * (1.0 + 1e-12))
    index, dist, x = index[keep], dist[keep], x[keep]
    for a, name in enumerate("xy"):
        out = (index[:, a] < 0) | (index[:, a] >= counts[a])
        if not periodic[a] and np.any(out):
            # beyond a wall the region reaches, the wall particles are the outside
            walls = ((index[:, a] < 0) & (blo[a] <= lo_a[a] + 0.5 * dx)) | \
                    ((index[:, a] >= counts[a]) & (bhi[a] >= hi_a[a] - 0.5 * dx))
            keep = ~(out & walls)
            index, dist, x, out = index[keep], dist[keep], x[keep], out[keep]
        if not periodic[a] and np.any(out):
            p = x[np.flatnonzero(out)[0]]
            raise ConfigError(
                f"regions.sph = {shape!r}: its ghost band of width H = {H:.6g} leaves the "
                f"domain through a non-periodic {name} side (ghost at {tuple(np.round(p, 12))})"
            )
    order = np.lexsort((index[:, 1], index[:, 0]))
    return index[order], dist[order]


def build_ghosts(meshdata: vm.MeshData, shape: Any, lo: tuple[float, float],
                 hi: tuple[float, float], periodic: tuple[bool, bool], dx: float,
                 H: float) -> Ghosts:
    """Ghosts of ``shape`` in the VoF mesh ``meshdata`` (collective).

    Raises
    ------
    ConfigError
        If the band leaves the domain through a non-periodic side, or some ghost is in
        no VoF cell (the band leaves the VoF domain).
    """
    comm = meshdata.comm
    index, dist = band_lattice(shape, lo, hi, periodic, dx, H)
    x = np.asarray(lo, float) + (index + 0.5) * dx
    mesh = meshdata.mesh
    tdim = mesh.topology.dim
    imap = mesh.topology.index_map(tdim)
    n_owned = imap.size_local
    tree = compat.bounding_box_tree(mesh, tdim)
    hits = compat.colliding_cells(mesh, tree, x)
    local = np.full(len(x), -1, dtype=np.int64)
    candidate = np.full(len(x), _NONE, dtype=np.int64)
    for g, cells in enumerate(hits):
        owned_cells = cells[cells < n_owned]
        if len(owned_cells):
            glob = imap.local_to_global(owned_cells.astype(np.int32))
            m = int(np.argmin(glob))
            candidate[g] = glob[m]
            local[g] = owned_cells[m]
    global_cell = np.empty_like(candidate)
    comm.Allreduce(candidate, global_cell, op=MPI.MIN)
    missing = np.flatnonzero(global_cell == _NONE)
    if len(missing):
        p = x[missing[0]]
        raise ConfigError(
            f"regions.sph = {shape!r}: {len(missing)} ghost particle(s) of the band of width "
            f"H = {H:.6g} lie in no VoF cell (the band leaves the VoF domain), e.g. at "
            f"{tuple(np.round(p, 12))}"
        )
    owned = np.flatnonzero((candidate == global_cell) & (local >= 0))
    return Ghosts(
        x=x, index=index, distance=dist, global_cell=global_cell,
        owned=owned, cell=local[owned].astype(np.int32), dx=float(dx), H=float(H),
    )


def ghosts_for_scene(meshdata: vm.MeshData, scene: Any) -> Ghosts:
    """:func:`build_ghosts` with the scene's SPH region, domain and resolution."""
    d, r = scene.domain, scene.resolution
    return build_ghosts(meshdata, scene.regions.sph, d.lo, d.hi, d.periodic, r.dx, r.H)


@njit(cache=True)
def ghost_fluid_density(p, alpha, eos, fl_out, rho_out):
    """Per ghost: its fluid, the first largest ``alpha`` (``np.argmax``; a NaN counts as
    the largest), and its density ``rho_f(p)`` by that fluid's EOS (``eos`` an
    :class:`~hybrid.eos.EosTable`)."""
    F = alpha.shape[1]
    for g in range(p.shape[0]):
        best = 0
        for k in range(1, F):
            a = alpha[g, best]
            if a != a:
                break
            b = alpha[g, k]
            if b > a or b != b:
                best = k
        fl_out[g] = best
        rho_out[g] = density(p[g], eos.rho0[best], eos.c[best], eos.gamma[best], eos.p_b)
    return fl_out, rho_out


@njit(cache=True)
def set_ghost_rows(rows, gi, u_g, fl_g, rho_g, area, u, fluid, rho, m):
    """Ghost particle rows ``rows[j]`` take ghost ``gi[j]``'s ``u``, fluid and density,
    and the mass ``rho area`` (``P.u[rows] = u_g[gi]``, ..., ``P.m[rows] = P.rho[rows]
    area``)."""
    for j in range(rows.shape[0]):
        i = rows[j]
        g = gi[j]
        u[i, 0] = u_g[g, 0]
        u[i, 1] = u_g[g, 1]
        fluid[i] = fl_g[g]
        rho[i] = rho_g[g]
        m[i] = rho[i] * area

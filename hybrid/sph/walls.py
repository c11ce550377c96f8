r"""Solid walls with the dummy particles of Adami, Hu & Adams (2012, J. Comput. Phys.
231, 7057).

Wall particles sit on the lattice outside each non-periodic side, ``ceil(H/dx)``
layers deep. Every stage their state is extrapolated from the fluid neighbours ``f``:

.. math::

    p_w = \frac{\sum_f p_f W_{wf} + \vec g\cdot\sum_f \rho_f \vec r_{wf} W_{wf}}
               {\sum_f W_{wf}},\qquad
    \rho_w = \rho(p_w)\ \text{(EOS of the wall particle's fluid)},\qquad
    \vec u_w = 2\vec u_{wall} - \frac{\sum_f \vec u_f W_{wf}}{\sum_f W_{wf}}

(eqs. (22), (27) of Adami et al., a resting wall, ``u_wall = 0``; ``r_wf = r_w - r_f``).
The extrapolated velocity gives no-slip in the viscous term and a no-penetration
divergence in the continuity equation. A wall particle without fluid neighbours keeps
``p = p_b`` and ``u = 0``. Wall volumes stay ``dx^d``.

A **slip** side (``regions.boundaries[side] = "slip"`` in an SPH-only scene) mirrors only
the normal component, ``u_w = (-ũ_n, +ũ_t)``: no penetration, no shear (the tangential
velocity of the wall particles is the fluid's, so the viscous term sees no gradient
across the wall). A wall particle beyond two sides (a corner) mirrors the normal of
each, and beyond a no-slip side every component (:class:`WallSides`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from typing import NamedTuple

from hybrid.eos import density
from hybrid.kernel_tuple import kernel_tuple
from hybrid.scene import SIDES
from hybrid.sph.neighbours import min_image
from hybrid.sph.particles import FLUID, WALL

#: the sides in the order of :attr:`WallSides.slip`
SIDE_ORDER = tuple(SIDES)


@kernel_tuple
class WallSides(NamedTuple):
    """The domain's sides as :func:`wall_states` reads them: ``lo``, ``hi`` (2,) the
    domain's corners, ``slip`` (4,) 1.0 for a slip side, 0.0 for a no-slip one, in the
    order of :data:`SIDE_ORDER`. A wall particle is beyond the sides whose coordinate it
    passes."""

    lo: np.ndarray
    hi: np.ndarray
    slip: np.ndarray

    @staticmethod
    def of(lo, hi, slip_sides=()) -> "WallSides":
        """The sides of the box ``lo..hi`` with the named sides ``slip_sides`` slipping."""
        unknown = set(slip_sides) - set(SIDE_ORDER)
        if unknown:
            raise ValueError(f"WallSides: unknown sides {sorted(unknown)}")
        return WallSides(np.asarray(lo, float), np.asarray(hi, float),
                         np.array([1.0 if k in slip_sides else 0.0 for k in SIDE_ORDER]))


@njit(cache=True, inline="always")
def mirror_signs(x0, x1, sides):
    """``(s_x, s_y)``: the wall velocity ``u_w = (s_x ũ_x, s_y ũ_y)`` of a wall particle
    at ``(x0, x1)``: ``-1`` for the normal of each side it is beyond, and for every
    component beyond a no-slip side; else ``+1``."""
    lo = sides.lo
    hi = sides.hi
    slip = sides.slip
    bl = x0 < lo[0]
    br = x0 > hi[0]
    bb = x1 < lo[1]
    bt = x1 > hi[1]
    noslip = ((bl and slip[0] == 0.0) or (br and slip[1] == 0.0) or (bb and slip[2] == 0.0)
              or (bt and slip[3] == 0.0))
    sx = -1.0 if (bl or br or noslip) else 1.0
    sy = -1.0 if (bb or bt or noslip) else 1.0
    return sx, sy


def make_walls(domain_lo, domain_hi, periodic, dx: float, H: float) -> np.ndarray:
    """Lattice positions of the wall particles around the non-periodic sides.

    The fluid lattice has points at ``lo + (i + 1/2) dx``; wall layers continue it for
    ``ceil(H/dx)`` rows beyond each wall (corners included when both axes are walls).
    """
    lo = np.asarray(domain_lo, float)
    hi = np.asarray(domain_hi, float)
    nl = int(np.ceil(H / dx - 1e-9))
    n = np.rint((hi - lo) / dx).astype(int)
    ix = np.arange(-nl if not periodic[0] else 0, n[0] + (nl if not periodic[0] else 0))
    iy = np.arange(-nl if not periodic[1] else 0, n[1] + (nl if not periodic[1] else 0))
    gx, gy = np.meshgrid(ix, iy, indexing="ij")
    gx = gx.ravel()
    gy = gy.ravel()
    outside = (gx < 0) | (gx >= n[0]) | (gy < 0) | (gy >= n[1])
    pts = np.column_stack([lo[0] + (gx[outside] + 0.5) * dx, lo[1] + (gy[outside] + 0.5) * dx])
    return pts


@njit(cache=True, parallel=True)
def wall_states(n, parts, pairs, H2, inv_H, w_scale, w_shape, gx, gy, eos, vol, sides):
    """Adami extrapolation for every wall particle (gather over fluid neighbours):
    ``parts`` the :class:`~hybrid.sph.particles.ParticleArrays` (the walls' ``u, rho,
    p, V`` written), ``pairs`` the :class:`~hybrid.sph.neighbours.Pairs`, ``eos`` the
    :class:`~hybrid.eos.EosTable`, ``sides`` the :class:`WallSides` (slip or no-slip).

    The wall particle's volume stays the lattice volume ``vol = dx^d`` (Adami et al.
    use the wall particles' number density); only its density and pressure follow the
    fluid. A volume ``m_w/rho_w`` would make the compressed wall look less dense than
    the fluid and the shifting would pull particles into it.
    """
    # one field per statement (hybrid.sph.rates: no tuple assignment in a parallel kernel)
    x = parts.x
    u = parts.u
    rho = parts.rho
    p = parts.p
    V = parts.V
    m = parts.m
    fluid = parts.fluid
    kind = parts.kind
    start = pairs.start
    end = pairs.end
    nbr = pairs.nbr
    box = pairs.box
    lx = box[0]
    ly = box[1]
    hx = 0.5 * lx
    hy = 0.5 * ly
    for i in prange(n):
        if kind[i] != WALL:
            continue
        sw = 0.0
        sp = 0.0
        sg = 0.0
        sux = 0.0
        suy = 0.0
        for k in range(start[i], end[i]):
            j = nbr[k]
            if kind[j] != FLUID:
                continue
            dx = min_image(x[i, 0] - x[j, 0], lx, hx)
            dy = min_image(x[i, 1] - x[j, 1], ly, hy)
            r2 = dx * dx + dy * dy
            if r2 >= H2:
                continue
            w = w_scale * w_shape(math.sqrt(r2) * inv_H)
            sw += w
            sp += p[j] * w
            sg += rho[j] * (gx * dx + gy * dy) * w
            sux += u[j, 0] * w
            suy += u[j, 1] * w
        f = fluid[i]
        if sw > 0.0:
            pw = (sp + sg) / sw
            sx, sy = mirror_signs(x[i, 0], x[i, 1], sides)
            u[i, 0] = sx * sux / sw
            u[i, 1] = sy * suy / sw
        else:
            pw = eos.p_b
            u[i, 0] = 0.0
            u[i, 1] = 0.0
        p[i] = pw
        rho[i] = density(pw, eos.rho0[f], eos.c[f], eos.gamma[f], eos.p_b)
        V[i] = vol

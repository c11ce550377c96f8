r"""Surface tension: the continuum-surface-force (CSF) model of Adami, Hu & Adams,
"A new surface-tension formulation for multi-phase SPH using a reproducing divergence
approximation", J. Comput. Phys. 229 (2010) 5011–5021 (below [A10]).

Built only when ``scene.physics.surface_tension`` (``sigma``) is positive, for exactly
two fluids. Two gather passes over the Verlet rows after the rate kernel of
:mod:`hybrid.sph.rates`:

1. :func:`colour_normals` (the colour gradient, [A10] eqs. (14)–(15)): for each fluid
   (and coupling ghost) particle ``i``, with the colour ``C = 1`` for fluid 0 and ``C = 0`` for fluid 1,

   .. math::

       \nabla C_i = \frac{1}{V_i}\sum_j \left(V_i^2 + V_j^2\right) \tilde C_{ij}\,
           \nabla_i W_{ij}, \qquad
       \tilde C_{ij} = \frac{\rho_j}{\rho_i + \rho_j} C_i
           + \frac{\rho_i}{\rho_i + \rho_j} C_j ,

   the volume-weighted gradient with the density-weighted inter-particle colour, and
   the unit normal :math:`\hat n_i = \nabla \bar C_i / |\nabla \bar C_i|` (the same
   sum with the mean colour :math:`(C_i + C_j)/2` for :math:`\tilde C_{ij}`, see below)
   where the normal is well defined, :math:`|\nabla \bar C_i| > \varepsilon / h` with :math:`\varepsilon =`
   :data:`NORMAL_EPS` = 0.01 and ``h`` the particle spacing ``dx`` ([A10] sec. 3.2:
   their quintic spline's ``h``, support ``3h``, is our ``H/3 = dx``); elsewhere
   :math:`\hat n_i = 0` and the flag ``ok_i = 0``.

2. :func:`curvature_force` (the reproducing divergence, [A10] eq. (20), with the
   dimension ``d = 2``): for each fluid particle with ``ok_i = 1``,

   .. math::

       \kappa_i = -\nabla\cdot\hat n_i = -d\,
           \frac{\sum_j \phi_j\, (\hat n_i - \hat n_j)\cdot\nabla_i W_{ij}\, V_j}
                {\sum_j \phi_j\, \vec r_{ij}\cdot\nabla_i W_{ij}\, V_j},

   :math:`\vec r_{ij} = \vec x_i - \vec x_j`, summed over the neighbours with a
   well-defined normal only (:math:`\phi_j = ok_j`): the denominator is the discrete
   divergence of :math:`\vec x` over the same particles, so the estimate reproduces
   the divergence of a linear field exactly whatever the support deficiency of the
   truncated normal field (no Morris-type correction is needed); then the CSF
   acceleration ([A10] sec. 2, the surface force :math:`\sigma\kappa\nabla C` per unit
   volume of the CSF model, with :math:`|\nabla C|` as the interface delta)

   .. math::

       \left(\frac{d\vec u_i}{dt}\right)^{(s)} = \frac{\sigma\,\kappa_i\,\nabla C_i}{\rho_i}

   is *added* to ``du_i``.

   Eq. (20) reproduces a linear field only where the sums over the particles with a
   normal are isotropic; the band of such particles is narrower than the support,
   and it overestimates the curvature (``kappa R = 1.037`` on a disc of ``R = 20 dx``,
   not falling with ``dx``). The default, ``curvature="corrected"``
   (:data:`CURVATURE`), uses the same sums with the tensor normalisation

   .. math::

       \kappa_i = -\operatorname{tr}\left(G_i L_i^{-1}\right),\quad
       G_i = \sum_j \phi_j V_j (\hat n_j - \hat n_i) \otimes \nabla_i W_{ij},\quad
       L_i = \sum_j \phi_j V_j (\vec x_j - \vec x_i) \otimes \nabla_i W_{ij},

   exact for a linear field on any support (``kappa R = 1.001`` on that disc), and
   eq. (20), which is ``-d tr G / tr L``, where ``det L < DET_FLOOR (tr L)^2``;
   ``curvature="adami"`` builds eq. (20) as printed (docs/method/sph.md).

Signs: ``grad C`` points into fluid 0 on both sides of the interface, and ``kappa`` is
positive where fluid 0 is convex (a disc of fluid 0 of radius ``R``: ``kappa = 1/R``),
so the force points into fluid 0 there and raises its pressure by ``sigma/R``.
Swapping the fluids' roles flips both, so the force does not depend on which fluid is
called 0.

At large density ratios the density weighting of ``C~`` puts the force on the heavy
phase: a light particle facing heavy ones sees ``C~ ~ rho_light/rho_heavy``, so its
acceleration ``sigma kappa |grad C| / rho`` is of the heavy one's order (not
``rho_heavy/rho_light`` times it), and it balances the same share of the pressure jump
in the Hu-Adams pressure term (:mod:`hybrid.sph.rates`, ``docs/method/sph.md``). The
*normal* (and its threshold) comes from the gradient of the mean colour
``(C_i + C_j)/2`` instead, the same sums with that colour: the geometry does not depend
on the densities, and with ``C~`` only the heavy phase would pass the threshold, the
band of normals would be one-sided and the curvature biased (``kappa R = 1.056`` at
``R = 20 dx``, ratio 1000).

Other kinds. **Walls** (Adami wall particles, ``WALL``) take the colour of the particle
that sees them, ``C_j = C_i`` (so ``C~_ij = C_i``): a wall adds exactly what a
neighbour of the particle's own phase would, so a fluid particle next to a wall gets no
normal from the wall's presence (with walls left out of the sums, the truncated support
would look like an interface); a contact line then meets the wall as if the wall were
of the particle's own phase (no wetting model). Walls get no normal and take no part
in the curvature. **Coupling ghosts** (``GHOST``) enter the colour sum with the colour
of their fluid (they stand for the fluid beyond the SPH region) and get a normal as
fluid particles do, so that a fluid particle next to the coupled boundary has a whole
band of normals for its curvature; the force is computed for ``FLUID`` particles only.
A ghost's support ends at the ghost band's outer edge, where the mean colour's gradient
would point into the band wherever the ghost is of fluid 0: coupled runs take the
normal from the difference ``(C_j - C_i)/2`` instead (:data:`NORMALS`, measured in
docs/method/coupling.md). **Deactivated** particles are never neighbours.

On several ranks the normals (``n_hat``, ``ok``) of the halo rows are needed by pass 2:
:meth:`hybrid.sph.halo.Halo.swap_arrays` sends them between the passes.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
from numba import njit, prange

from hybrid.sph.neighbours import min_image
from hybrid.sph.particles import FLUID, GHOST, WALL
from hybrid.sph.rates import FASTMATH

#: the dimension ``d`` of the reproducing divergence ([A10] eq. (20))
DIM = 2
#: ``epsilon`` of the normal's threshold ``|grad C| > epsilon / h`` ([A10] sec. 3.2)
NORMAL_EPS = 0.01
#: safety factor on the capillary step ``capillary_dt(rho_mean, dx, sigma)`` of the SPH
#: step limits (Brackbill et al.'s limit is a stability bound, not a target)
CAPILLARY_SAFETY = 0.5

#: the curvature estimates: ``"adami"`` [A10] eq. (20) as printed (scalar
#: normalisation), ``"corrected"`` the same sums with the tensor normalisation
#: (see the module docstring)
CURVATURES = ("adami", "corrected")
#: the default curvature estimate (docs/method/sph.md, "Surface tension")
CURVATURE = "corrected"
#: below this ``det(L) / (tr L)^2`` the corrected estimate falls back to eq. (20)
DET_FLOOR = 1e-3

#: the colour whose gradient gives the normal: ``"mean"`` ``(C_i + C_j)/2``, or
#: ``"difference"`` ``(C_j - C_i)/2``, zero for a uniform colour on any support, which
#: coupled runs build: their ghosts' supports end at the ghost band's outer edge and
#: the particles' are uneven where they meet the ghosts' lattice (docs/method/coupling.md)
NORMALS = ("mean", "difference")
#: the normal of SPH-only runs
NORMAL = "mean"

_CACHE: dict[tuple[str, str, str], tuple[Callable, Callable]] = {}


def make_surface_tension(name: str, f_shape: Callable, curvature: str = CURVATURE,
                         normal: str = NORMAL) -> tuple[Callable, Callable]:
    """The two njit-parallel passes for kernel ``name`` (shape ``f = w'(q)/q``) and
    the curvature estimate ``curvature`` (one of :data:`CURVATURES`, compiled in),
    compiled once per process and combination.

    Signatures::

        colour_normals(n, parts, pairs, H2, inv_H, f_scale, colour_f, thresh2, grad_c,
                       n_hat, ok)
        curvature_force(n, parts, pairs, H2, inv_H, f_scale, sigma, grad_c, n_hat, ok,
                        kappa, du)

    (``parts`` the :class:`~hybrid.sph.particles.ParticleArrays`, ``pairs`` the
    :class:`~hybrid.sph.neighbours.Pairs`.)

    Rows ``[0, n)`` are written (``n_hat``, ``ok``, ``grad_c`` zero for every kind but
    ``FLUID`` and ``GHOST``; ``kappa`` zero where ``ok = 0`` and for ghosts); ``du`` is incremented for fluid rows
    with ``ok = 1`` only.
    """
    if curvature not in CURVATURES:
        raise ValueError(f"curvature = {curvature!r}: one of {CURVATURES}")
    if normal not in NORMALS:
        raise ValueError(f"normal = {normal!r}: one of {NORMALS}")
    key = (name, curvature, normal)
    if key in _CACHE:
        return _CACHE[key]
    fk = f_shape
    CORR = curvature == "corrected"
    DIFF = normal == "difference"

    @njit(parallel=True, fastmath=FASTMATH)
    def colour_normals(n, parts, pairs, H2, inv_H, f_scale, colour_f, thresh2, grad_c, n_hat,
                       ok):
        x = parts.x
        rho = parts.rho
        V = parts.V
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
            grad_c[i, 0] = 0.0
            grad_c[i, 1] = 0.0
            n_hat[i, 0] = 0.0
            n_hat[i, 1] = 0.0
            ok[i] = 0.0
            if kind[i] != FLUID and kind[i] != GHOST:
                continue
            xi = x[i, 0]
            yi = x[i, 1]
            rhoi = rho[i]
            Vi = V[i]
            Vi2 = Vi * Vi
            ci = colour_f[fluid[i]]
            # the normal's colour: (C_i + C_j)/2, or (C_j - C_i)/2 (compiled in)
            ci_n = -ci if DIFF else ci
            gx = 0.0
            gy = 0.0
            ex = 0.0
            ey = 0.0
            for k in range(start[i], end[i]):
                j = nbr[k]
                dx = min_image(xi - x[j, 0], lx, hx)
                dy = min_image(yi - x[j, 1], ly, hy)
                r2 = dx * dx + dy * dy
                if r2 >= H2:
                    continue
                F = f_scale * fk(math.sqrt(r2) * inv_H)
                Vj = V[j]
                if kind[j] == WALL:
                    cij = ci
                    cj = ci
                else:
                    rhoj = rho[j]
                    cj = colour_f[fluid[j]]
                    cij = (rhoj * ci + rhoi * cj) / (rhoi + rhoj)
                w = (Vi2 + Vj * Vj) * F
                gx += w * cij * dx
                gy += w * cij * dy
                # the geometric gradient: the same for both phases
                ex += w * 0.5 * (ci_n + cj) * dx
                ey += w * 0.5 * (ci_n + cj) * dy
            gx /= Vi
            gy /= Vi
            grad_c[i, 0] = gx
            grad_c[i, 1] = gy
            gx = ex / Vi
            gy = ey / Vi
            g2 = gx * gx + gy * gy
            if g2 > thresh2:
                inv = 1.0 / math.sqrt(g2)
                n_hat[i, 0] = gx * inv
                n_hat[i, 1] = gy * inv
                ok[i] = 1.0

    @njit(parallel=True, fastmath=FASTMATH)
    def curvature_force(n, parts, pairs, H2, inv_H, f_scale, sigma, grad_c, n_hat, ok, kappa,
                        du):
        x = parts.x
        V = parts.V
        kind = parts.kind
        rho = parts.rho
        start = pairs.start
        end = pairs.end
        nbr = pairs.nbr
        box = pairs.box
        lx = box[0]
        ly = box[1]
        hx = 0.5 * lx
        hy = 0.5 * ly
        for i in prange(n):
            kappa[i] = 0.0
            if kind[i] != FLUID or ok[i] == 0.0:
                continue
            xi = x[i, 0]
            yi = x[i, 1]
            nxi = n_hat[i, 0]
            nyi = n_hat[i, 1]
            # G_ab = sum phi_j V_j F (n_i - n_j)_a r_b,  L_ab = sum phi_j V_j F r_a r_b
            g00 = 0.0
            g01 = 0.0
            g10 = 0.0
            g11 = 0.0
            l00 = 0.0
            l01 = 0.0
            l11 = 0.0
            for k in range(start[i], end[i]):
                j = nbr[k]
                dx = min_image(xi - x[j, 0], lx, hx)
                dy = min_image(yi - x[j, 1], ly, hy)
                r2 = dx * dx + dy * dy
                if r2 >= H2:
                    continue
                FV = f_scale * fk(math.sqrt(r2) * inv_H) * V[j] * ok[j]
                ax = FV * (nxi - n_hat[j, 0])
                ay = FV * (nyi - n_hat[j, 1])
                g00 += ax * dx
                g11 += ay * dy
                l00 += FV * dx * dx
                l11 += FV * dy * dy
                if CORR:
                    g01 += ax * dy
                    g10 += ay * dx
                    l01 += FV * dx * dy
            tr = l00 + l11
            kap = 0.0
            if tr != 0.0:
                # eq. (20): -d tr(G) / tr(L)
                kap = -DIM * (g00 + g11) / tr
                if CORR:
                    det = l00 * l11 - l01 * l01
                    if det > DET_FLOOR * tr * tr:
                        # -tr(G L^-1)
                        kap = -(g00 * l11 - g01 * l01 - g10 * l01 + g11 * l00) / det
            kappa[i] = kap
            s = sigma * kap / rho[i]
            du[i, 0] += s * grad_c[i, 0]
            du[i, 1] += s * grad_c[i, 1]

    _CACHE[key] = (colour_normals, curvature_force)
    return colour_normals, curvature_force


class SurfaceTension:
    """The [A10] CSF term of one solver: its constants, work arrays and the two passes.

    Parameters
    ----------
    sigma : the surface-tension coefficient (> 0).
    kernel : the solver's :class:`~hybrid.sph.kernels.Kernel`.
    dx : the particle spacing (the ``h`` of the normal's threshold).
    capacity : rows to allocate (grown by :meth:`resize`).
    curvature, normal : one of :data:`CURVATURES`, :data:`NORMALS` (compiled in).

    Attributes
    ----------
    grad_c, n_hat : (capacity, 2) colour gradient and unit normal of the latest pass.
    ok : (capacity,) 1.0 where the normal is well defined, else 0.0.
    kappa : (capacity,) curvature (0 where ``ok = 0``).
    normal : the normal's colour, one of :data:`NORMALS`.
    colour_f : per-fluid colour (1 for fluid 0, 0 for fluid 1).
    """

    def __init__(self, sigma: float, kernel, dx: float, capacity: int,
                 curvature: str = CURVATURE, normal: str = NORMAL) -> None:
        if not sigma > 0:
            raise ValueError("SurfaceTension: sigma must be > 0")
        self.sigma = float(sigma)
        self.kernel = kernel
        self.colour_f = np.array([1.0, 0.0])
        self.thresh2 = (NORMAL_EPS / float(dx)) ** 2
        self.curvature = curvature
        self.normal = normal
        self.normals, self.force = make_surface_tension(kernel.name, kernel.f, curvature,
                                                        normal)
        self.capacity = 0
        self.resize(capacity)

    def resize(self, capacity: int) -> None:
        """(Re)allocate the work arrays for ``capacity`` rows (contents are per stage)."""
        if capacity <= self.capacity:
            return
        self.grad_c = np.zeros((capacity, 2))
        self.n_hat = np.zeros((capacity, 2))
        self.ok = np.zeros(capacity)
        self.kappa = np.zeros(capacity)
        self.capacity = capacity

    def colour(self, P, nl, rows: int) -> None:
        """Pass 1 over rows ``[0, rows)``."""
        self.resize(P.capacity)
        k = self.kernel
        self.normals(rows, P.arrays(), nl.pairs(), k.H**2, 1.0 / k.H, k.f_scale, self.colour_f,
                     self.thresh2, self.grad_c, self.n_hat, self.ok)

    def add_force(self, P, nl, rows: int, du: np.ndarray) -> None:
        """Pass 2 over rows ``[0, rows)``: curvature, and the acceleration added to
        ``du``. The normals of every neighbour (halo rows included) must be current."""
        k = self.kernel
        self.force(rows, P.arrays(), nl.pairs(), k.H**2, 1.0 / k.H, k.f_scale, self.sigma,
                   self.grad_c, self.n_hat, self.ok, self.kappa, du)

r"""Smoothing kernels with compact support ``H`` and their derived constants.

Every kernel is written as a shape function of ``q = r / H`` on ``[0, 1]``,

.. math::  W(r) = \frac{\alpha_d}{H^d}\, w(r/H),

with the normalisation :math:`\alpha_d` *computed* so that :math:`\int W\,dV = 1`,
and the standard deviation (Dehnen & Aly 2012, MNRAS 425, eq. (9))

.. math::  \sigma^2 = \frac{1}{d}\int r^2 W(r)\,dV,  \qquad h_\sigma = 2\sigma ,

also computed from the shape by Gauss–Legendre quadrature that is exact for the
piecewise polynomials used here.  Nothing per kernel is hard-coded except the shape.

The hot loops need only :math:`F(r) = W'(r)/r`, since
:math:`\nabla_i W_{ij} = F(r_{ij})\,(\vec r_i - \vec r_j)`.  ``f_shape(q)`` returns
``w'(q)/q``; a kernel's ``F(r) = alpha_d / H^(d+2) * f_shape(r/H)``.

Kernels
-------
quintic
    Quintic B-spline (Morris 1996; Schoenberg's M6), support ``3 h``:
    ``w = (1-q)^5 - 6 (2/3-q)^5_+ + 15 (1/3-q)^5_+`` (up to the factor ``3^5``).
wendland_c2
    Wendland C2 (Wendland 1995; Dehnen & Aly 2012, table 1): ``w = (1-q)^4 (1+4q)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from numba import njit

DIM = 2


# ----------------------------------------------------------------- shape functions
@njit(cache=True, inline="always")
def quintic_w(q):
    """Quintic B-spline shape ``w(q)``, ``q = r/H`` (support ``H = 3h``), branch-free."""
    a = max(1.0 - q, 0.0)
    b = max(2.0 / 3.0 - q, 0.0)
    c = max(1.0 / 3.0 - q, 0.0)
    a2 = a * a
    b2 = b * b
    c2 = c * c
    return a2 * a2 * a - 6.0 * b2 * b2 * b + 15.0 * c2 * c2 * c


@njit(cache=True, inline="always")
def quintic_f(q):
    """``w'(q)/q`` of the quintic B-spline (``q > 0``), branch-free."""
    a = max(1.0 - q, 0.0)
    b = max(2.0 / 3.0 - q, 0.0)
    c = max(1.0 / 3.0 - q, 0.0)
    a2 = a * a
    b2 = b * b
    c2 = c * c
    return (-5.0 * a2 * a2 + 30.0 * b2 * b2 - 75.0 * c2 * c2) / q


@njit(cache=True, inline="always")
def wendland_c2_w(q):
    """Wendland C2 shape ``w(q) = (1-q)^4 (1+4q)``, ``q = r/H``, branch-free."""
    a = max(1.0 - q, 0.0)
    a2 = a * a
    return a2 * a2 * (1.0 + 4.0 * q)


@njit(cache=True, inline="always")
def wendland_c2_f(q):
    """``w'(q)/q = -20 (1-q)^3`` of Wendland C2, branch-free."""
    a = max(1.0 - q, 0.0)
    return -20.0 * a * a * a


# Breakpoints of the polynomial pieces (for exact quadrature).
_PIECES = {
    "quintic": (quintic_w, quintic_f, (0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0)),
    "wendland_c2": (wendland_c2_w, wendland_c2_f, (0.0, 1.0)),
}
KERNEL_NAMES = tuple(_PIECES)


def _radial_moment(w: Callable[[float], float], breaks: tuple[float, ...], power: int) -> float:
    """``int_0^1 w(q) q^power dq`` by 12-point Gauss–Legendre per polynomial piece."""
    g, wt = np.polynomial.legendre.leggauss(12)
    total = 0.0
    for a, b in zip(breaks[:-1], breaks[1:]):
        q = 0.5 * (b - a) * g + 0.5 * (b + a)
        total += 0.5 * (b - a) * float(np.sum(wt * np.array([w(v) for v in q]) * q**power))
    return total


@dataclass(frozen=True)
class Kernel:
    """A kernel of support ``H`` with its computed constants.

    Attributes
    ----------
    name : registry name (``quintic`` or ``wendland_c2``).
    H : support radius.
    alpha : normalisation ``alpha_d`` (``W = alpha/H^d w(r/H)``), from ``int W dV = 1``.
    sigma : standard deviation ``sqrt(int r^2 W dV / d)`` (Dehnen & Aly 2012).
    h_sigma : ``2 sigma``, the length scale of density diffusion and shifting.
    w, f : the njit shape functions ``w(q)`` and ``w'(q)/q``.
    """

    name: str
    H: float
    alpha: float
    sigma: float
    w: Callable[[float], float]
    f: Callable[[float], float]

    @property
    def h_sigma(self) -> float:
        return 2.0 * self.sigma

    @property
    def w_scale(self) -> float:
        """``alpha / H^d``: ``W(r) = w_scale * w(r/H)``."""
        return self.alpha / self.H**DIM

    @property
    def f_scale(self) -> float:
        """``alpha / H^(d+2)``: ``W'(r)/r = f_scale * f(r/H)``."""
        return self.alpha / self.H ** (DIM + 2)

    def W(self, r: np.ndarray) -> np.ndarray:
        """Kernel values (NumPy, vectorised over ``r``)."""
        q = np.asarray(r, dtype=float) / self.H
        return self.w_scale * np.array([self.w(v) for v in q.ravel()]).reshape(q.shape)

    def F(self, r: np.ndarray) -> np.ndarray:
        """``W'(r)/r`` (NumPy, vectorised over ``r > 0``)."""
        q = np.asarray(r, dtype=float) / self.H
        return self.f_scale * np.array([self.f(v) for v in q.ravel()]).reshape(q.shape)


def make_kernel(name: str, H: float) -> Kernel:
    """Build kernel ``name`` with support ``H``; constants from quadrature of its shape.

    In 2D, ``int W dA = 2 pi alpha int_0^1 w(q) q dq = 1`` gives ``alpha`` and
    ``sigma^2 = (1/2) 2 pi alpha H^2 int_0^1 w(q) q^3 dq``.
    """
    if name not in _PIECES:
        from hybrid.errors import ConfigError

        raise ConfigError(f"resolution.kernel = {name!r} is not allowed: one of {KERNEL_NAMES}")
    w, f, breaks = _PIECES[name]
    m1 = _radial_moment(w, breaks, 1)
    m3 = _radial_moment(w, breaks, 3)
    alpha = 1.0 / (2.0 * np.pi * m1)
    sigma = float(np.sqrt(0.5 * 2.0 * np.pi * alpha * m3) * H)
    return Kernel(name=name, H=float(H), alpha=float(alpha), sigma=sigma, w=w, f=f)

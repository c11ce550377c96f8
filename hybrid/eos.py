r"""Barotropic (Tait) equation of state shared by the SPH and the VoF solver.

The seed's eq. (4) prints ``+ 1``; the physically meaningful law (docs/method/README.md) is

.. math::

    p(\rho) = \frac{\rho_0 c^2}{\gamma}\left[\left(\frac{\rho}{\rho_0}\right)^\gamma
              - 1\right] + p_b ,

with the background pressure :math:`p_b`. Its inverse and derivative are

.. math::

    \rho(p) = \rho_0 \left[\frac{\gamma (p - p_b)}{\rho_0 c^2} + 1\right]^{1/\gamma},
    \qquad
    \frac{dp}{d\rho} = c^2 \left(\frac{\rho}{\rho_0}\right)^{\gamma - 1}.

This equals OpenFOAM's ``adiabaticPerfectFluid`` with ``B = rho0 c^2 / gamma`` and
``p0 = 0``. Each function is ``@njit`` and accepts floats or NumPy arrays, so the same
code is called from Numba kernels and from NumPy.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from hybrid.kernel_tuple import kernel_tuple


@kernel_tuple
class EosTable(NamedTuple):
    """The Tait constants of every fluid, as the compiled kernels take them: fluid ``f``
    has ``p(rho) = rho0[f] c[f]^2 / gamma[f] ((rho / rho0[f])^gamma[f] - 1) + p_b``.

    A Numba kernel reads the fields by name (``eos.c[f]``); the arrays are shared with
    the solver that made the table, so a state restored in place keeps it current.
    """

    rho0: np.ndarray
    c: np.ndarray
    gamma: np.ndarray
    p_b: float

    @staticmethod
    def of(fluids, p_b: float) -> "EosTable":
        """The table of ``fluids`` (objects with ``rho0``, ``c``, ``gamma``)."""
        return EosTable(*(np.array([float(getattr(f, k)) for f in fluids])
                          for k in ("rho0", "c", "gamma")), float(p_b))


@njit(cache=True)
def pressure(rho, rho0, c, gamma, p_b=0.0):
    """Pressure ``p(rho)`` of the Tait law (seed eq. (4), corrected)."""
    return rho0 * c * c / gamma * ((rho / rho0) ** gamma - 1.0) + p_b


@njit(cache=True)
def density(p, rho0, c, gamma, p_b=0.0):
    """Density ``rho(p)``, the inverse of :func:`pressure`."""
    return rho0 * ((p - p_b) * gamma / (rho0 * c * c) + 1.0) ** (1.0 / gamma)


@njit(cache=True)
def dp_drho(rho, rho0, c, gamma):
    """Squared sound speed ``dp/drho = c^2 (rho/rho0)^(gamma-1)``."""
    return c * c * (rho / rho0) ** (gamma - 1.0)


@njit(cache=True)
def compressibility(rho, rho0, c, gamma):
    """``psi = drho/dp = 1 / (dp/drho)``, the VoF pressure equation's coefficient."""
    return 1.0 / (c * c * (rho / rho0) ** (gamma - 1.0))


#: largest relative density variation the speed-of-sound rule allows in each phase
DENSITY_VARIATION = 0.01


def sound_speeds(rho0: "list[float]", velocity: float, length: float, gravity: float = 0.0,
                 sigma: float = 0.0, curvature_length: float | None = None,
                 variation: float = DENSITY_VARIATION) -> list[float]:
    r"""Speed of sound of each phase such that its density varies by at most
    ``variation`` (1 % by default).

    The pressure departs from its reference by at most
    :math:`\Delta p = \max(\rho_{max} U^2,\ \rho_{max} g L,\ \sigma / R)`: the dynamic,
    the hydrostatic and the capillary (Laplace) pressure with ``R = curvature_length``
    (``length`` when not given), the densest phase setting the first two. The pressure
    is one field across the interfaces, so every phase carries all of it (a bubble sits
    in the liquid's hydrostatic pressure). With :math:`\Delta\rho/\rho \approx \Delta
    p / (\rho c^2)` (the Tait law (4) at small departures) the rule is

    .. math::

        c_k = \sqrt{\Delta p / (\rho_k\, \varepsilon)} ,

    i.e. ``10 U`` for a flow driven by its own speed at ``epsilon = 0.01`` (Monaghan's
    rule), larger where gravity or surface tension set the pressure. The capillary term
    and gravity make a light phase's sound speed ``sqrt(rho_l / rho_g)`` times the
    liquid's, as its pressure must follow the same range with a fraction of the inertia.
    Pressures stay above the cavitation limit ``p_b - rho0 c^2 / gamma`` with ``p_b = 0``
    as long as departures are below ``rho0 c^2 / gamma``, which ``variation <= 1/gamma``
    guarantees.
    """
    if not (velocity >= 0 and length > 0 and gravity >= 0 and sigma >= 0 and variation > 0):
        raise ValueError("sound_speeds: velocity, gravity, sigma >= 0 and length, "
                         "variation > 0")
    r = length if curvature_length is None else curvature_length
    rho_max = max(rho0)
    # the pressure field is shared across the interfaces: each phase must carry the
    # whole range (a bubble sits in the liquid's hydrostatic pressure)
    dp = max(rho_max * velocity**2, rho_max * gravity * length, sigma / r)
    if dp <= 0:
        raise ValueError("sound_speeds: no pressure scale (velocity, gravity and sigma are "
                         "all zero)")
    return [float((dp / (rho * variation)) ** 0.5) for rho in rho0]

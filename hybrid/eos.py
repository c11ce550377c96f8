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

from numba import njit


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

r"""Continuity equation (seed eq. (1)): ALE density rate.

.. math::

    \frac{d\rho_i}{dt} = -\rho_i \sum_j V_j (\vec u_j - \vec u_i)\cdot\nabla_i W_{ij}
      + \vec{\delta u}_i \cdot \sum_{j\in\chi} V_j (\rho_j - \rho_i)\nabla_i W_{ij}
      + \delta\, h_\sigma D_i^\rho ,

with ``V_j = m_j / rho_j``.  The second term is the ALE correction for the shifting
velocity (the density gradient seen by a particle moving with ``u + du``); the last is
the density diffusion of Ferrari et al. (2009, Comput. Fluids 38, 1203), written in the
delta-SPH form of Molteni & Colagrossi (2009, Comput. Phys. Commun. 180, 861) and scaled
with ``h_sigma = 2 sigma`` (Dehnen & Aly 2012) as the seed prescribes:

.. math::

    D_i^\rho = 2 c_\chi \sum_{j\in\chi} V_j (\rho_j-\rho_i)
               \frac{\vec r_{ji}\cdot\nabla_i W_{ij}}{|\vec r_{ij}|^2}
             = -2 c_\chi \sum_{j\in\chi} V_j (\rho_j-\rho_i) F_{ij},

``F_ij = W'(r_ij)/r_ij`` and ``c_chi`` the reference sound speed of fluid ``chi`` of
particle ``i``. Both the ALE correction and the diffusion run over neighbours ``j`` of
the same fluid ``chi`` only (seed, after eq. (2)); ``delta = 0.1``.

The pair sums are accumulated in the fused neighbour loop (:mod:`hybrid.sph.rates`);
:func:`density_rate` assembles them.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def density_rate(rho_i, div_u, dsx, dsy, grad_rho_x, grad_rho_y, dif, diff_coef):
    """Assemble eq. (1).

    Parameters
    ----------
    rho_i : density of particle ``i``.
    div_u : ``sum_j V_j (u_j - u_i) . grad W_ij``.
    dsx, dsy : shifting velocity ``du_i``.
    grad_rho_x, grad_rho_y : ``sum_{j in chi} V_j (rho_j - rho_i) grad W_ij``.
    dif : ``sum_{j in chi} V_j (rho_j - rho_i) F_ij``.
    diff_coef : ``delta h_sigma c_chi``.
    """
    return -rho_i * div_u + dsx * grad_rho_x + dsy * grad_rho_y - 2.0 * diff_coef * dif

r"""Shifting velocity (seed eq. (3)): concentration gradient plus repulsive interface force.

.. math::

    \vec{\delta u}_i = -\varepsilon \frac{h_\sigma^2}{\delta t}\left(
        \sum_j V_j \nabla_i W_{ij}
        + \varepsilon_{RIF} \sum_{j\notin\chi} V_j\nabla_i W_{ij}\right),

the particle-concentration gradient of Lind et al. (2012, J. Comput. Phys. 231, 1499)
and the repulsive interface force of Grenier et al. (2009, J. Comput. Phys. 228, 8380);
``epsilon = 0.5``, ``epsilon_RIF = 0.01``.  Particles move with ``u + du``.

The shift per step is limited: ``|du| dt <= SHIFT_CAP * dx`` (the direction is kept),
so a particle never jumps more than a tenth of the spacing in one step.
"""

from __future__ import annotations

import math

from numba import njit

#: largest shift per step, as a fraction of the particle spacing ``dx``.
SHIFT_CAP = 0.1


@njit(cache=True, inline="always")
def shift_velocity(gcx, gcy, rfx, rfy, coef, eps_rif, umax):
    """Eq. (3) with the cap: ``coef = epsilon h_sigma^2 / dt``, ``umax = SHIFT_CAP dx/dt``."""
    sx = -coef * (gcx + eps_rif * rfx)
    sy = -coef * (gcy + eps_rif * rfy)
    s2 = sx * sx + sy * sy
    if s2 > umax * umax:
        f = umax / math.sqrt(s2)
        sx *= f
        sy *= f
    return sx, sy

"""Eq. (1) assembled from pair sums: compression raises the density, the ALE term is the
advection of the density gradient by the shift, and the diffusion pulls a particle
towards its neighbours' density."""

import numpy as np
import pytest

from hybrid.sph.continuity import density_rate
from hybrid.sph.kernels import make_kernel


def test_compression_and_the_ale_term():
    assert density_rate(1.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1) == 0.0  # at rest
    assert density_rate(1.2, -0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1) == pytest.approx(0.6)
    # moving along du through a density gradient g changes rho by du . g
    assert density_rate(1.0, 0.0, 0.3, -0.2, 2.0, 1.0, 0.0, 0.1) == pytest.approx(0.4)


@pytest.mark.parametrize("excess", [0.02, -0.05])
def test_diffusion_relaxes_a_particle_to_its_neighbours(excess):
    """A particle denser (lighter) than its lattice neighbours: ``dif`` from the quintic
    kernel makes its rate negative (positive), proportional to the excess."""
    dx, H = 0.1, 0.3
    k = make_kernel("quintic", H)
    g = np.arange(-4, 5) * dx
    x = np.array([(a, b) for a in g for b in g if (a, b) != (0.0, 0.0)])
    r = np.linalg.norm(x, axis=1)
    near = r < H
    V = dx * dx
    rho_i, rho_j = 1.0 + excess, 1.0
    dif = float(np.sum(V * (rho_j - rho_i) * k.F(r[near])))
    rate = density_rate(rho_i, 0.0, 0.0, 0.0, 0.0, 0.0, dif, 0.1 * k.h_sigma * 10.0)
    assert np.sign(rate) == -np.sign(excess)
    rate2 = density_rate(1.0 + 2 * excess, 0.0, 0.0, 0.0, 0.0, 0.0, 2 * dif,
                         0.1 * k.h_sigma * 10.0)
    assert rate2 == pytest.approx(2 * rate, rel=1e-12)

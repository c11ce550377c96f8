"""Eq. (2) assembled from pair sums: the symmetric pressure branch and the viscous term
conserve the momentum of a pair exactly; the harmonic mean of viscosities; the TIC
switch."""

import numpy as np
import pytest

from hybrid.sph.kernels import make_kernel
from hybrid.sph.momentum import acceleration, harmonic_mean, tic_sign


def test_harmonic_mean():
    assert harmonic_mean(0.0, 0.0) == 0.0 and harmonic_mean(3.0, 3.0) == 3.0
    assert harmonic_mean(1.0, 0.0) == 0.0  # an inviscid partner: no shear across
    a, b = 0.01, 1.0
    assert harmonic_mean(a, b) == harmonic_mean(b, a)
    assert a < harmonic_mean(a, b) < 2 * a


def test_tic_sign():
    assert tic_sign(0.0) == 1.0 and tic_sign(2.0) == 1.0 and tic_sign(-1e-300) == -1.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_pair_conserves_momentum(seed):
    """Particles i, j only: with ``F^p = p_i + p_j`` and the viscous pair term,
    ``m_i a_i + m_j a_j = (m_i + m_j) g`` (the pair forces cancel), and the pressure
    pushes the pair apart when ``p_i + p_j > 0``."""
    rng = np.random.default_rng(seed)
    k = make_kernel("quintic", 0.3)
    xi, xj = rng.uniform(0, 1, 2), None
    xj = xi + rng.normal(size=2) * 0.05
    r = xj - xi
    d = np.linalg.norm(r)
    gw_ij = -float(k.F(np.array([d]))[0]) * r  # grad_i W_ij = F_ij (x_i - x_j)
    mi, mj, rhoi, rhoj = rng.uniform(0.5, 2, 4)
    Vi, Vj = mi / rhoi, mj / rhoj
    pi, pj = rng.uniform(0.1, 3, 2)
    ui, uj = rng.normal(size=2), rng.normal(size=2)
    mu = harmonic_mean(0.01, 0.03)
    Fij = float(k.F(np.array([d]))[0])
    g = (0.0, -9.81)
    zero = (0.0,) * 6  # no shifting: T and du vanish
    ai = acceleration(*zero[:4], 0.0, 0.0, *(Vj * (pi + pj) * gw_ij), rhoi,
                      *(mu * (Vi ** 2 + Vj ** 2) * Fij * (ui - uj)), mi, *g)
    aj = acceleration(*zero[:4], 0.0, 0.0, *(Vi * (pi + pj) * -gw_ij), rhoj,
                      *(mu * (Vi ** 2 + Vj ** 2) * Fij * (uj - ui)), mj, *g)
    total = mi * np.array(ai) + mj * np.array(aj)
    np.testing.assert_allclose(total, (mi + mj) * np.array(g), rtol=1e-12, atol=1e-12)
    ap = acceleration(*zero[:4], 0.0, 0.0, *(Vj * (pi + pj) * gw_ij), rhoi, 0.0, 0.0, mi,
                      0.0, 0.0)
    assert np.dot(ap, r) < 0.0  # i is pushed away from j


def test_the_ale_term_is_the_convective_derivative_along_the_shift():
    """``T`` of a linear field ``u = A x`` is ``A`` (an exact gradient): the term is
    ``A du``."""
    A = np.array([[0.3, -1.0], [2.0, 0.5]])
    du = np.array([0.2, -0.7])
    ax, ay = acceleration(*A.ravel(), *du, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0)
    np.testing.assert_allclose([ax, ay], A @ du, rtol=1e-15)

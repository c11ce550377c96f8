"""Kernel constants, moments and lattice identities."""

import numpy as np
import pytest
from scipy.integrate import quad

from hybrid.sph.kernels import KERNEL_NAMES, make_kernel
import reference as ref


@pytest.mark.parametrize("name", KERNEL_NAMES)
def test_normalisation_and_sigma_against_quadrature(name):
    H = 0.37
    k = make_kernel(name, H)
    pieces = [0, H / 3, 2 * H / 3, H] if name == "quintic" else [0, H]

    def integral(f):
        return sum(quad(f, a, b, epsabs=1e-15, epsrel=1e-14)[0] for a, b in zip(pieces[:-1], pieces[1:]))

    mass = integral(lambda r: 2 * np.pi * r * float(k.W(np.array(r))))
    assert abs(mass - 1.0) < 1e-10
    var = integral(lambda r: 2 * np.pi * r * r * r * float(k.W(np.array(r)))) / 2.0
    assert abs(np.sqrt(var) - k.sigma) < 1e-10 * H
    assert k.h_sigma == 2 * k.sigma
    # first gradient moment int x dW/dx dA = -1 (integration by parts)
    mom = integral(lambda r: np.pi * r * r * r * float(k.F(np.array(r))))
    assert abs(mom + 1.0) < 1e-10


@pytest.mark.parametrize("name", KERNEL_NAMES)
def test_kernel_matches_independent_formula(name):
    H = 0.3
    k = make_kernel(name, H)
    r = np.linspace(1e-4, 1.2 * H, 301)
    assert np.allclose(k.W(r), ref.W(name, r, H), rtol=1e-12, atol=1e-12 / H**2)
    assert np.allclose(k.F(r), ref.dWdr(name, r, H) / r, rtol=1e-10, atol=1e-10 / H**4)
    # F = W'/r against a central difference of W
    h = 1e-6 * H
    fd = (k.W(r + h) - k.W(r - h)) / (2 * h) / r
    assert np.allclose(k.F(r), fd, rtol=1e-5, atol=1e-6 * np.abs(k.F(r)).max())


def _lattice_sums(k, dx):
    m = int(np.ceil(k.H / dx)) + 1
    g = np.arange(-m, m + 1) * dx
    X, Y = np.meshgrid(g, g, indexing="ij")
    r = np.hypot(X, Y)
    rs = np.where(r > 0, r, 1.0)
    F = np.where(r > 0, k.F(rs), 0.0)
    V = dx * dx
    pu = np.sum(k.W(r)) * V
    grad = np.array([np.sum(F * X), np.sum(F * Y)]) * V
    # sum V (x_j - x_i) (x) grad_i W_ij with x_i = 0: x_j - x_i = (X, Y), grad_i W = -F (X, Y)
    M = -np.array([[np.sum(F * X * X), np.sum(F * X * Y)],
                   [np.sum(F * Y * X), np.sum(F * Y * Y)]]) * V
    return pu, grad, M


@pytest.mark.parametrize("name", KERNEL_NAMES)
def test_lattice_identities(name):
    """Exact on a lattice: zero gradient sum, symmetric moment; H = 3 dx consistency
    errors at the level measured for radial kernels (quintic 6e-5 / 8e-4, Wendland
    5e-3 / 2.6e-3), falling with H/dx."""
    dx = 0.1
    errs = []
    for hdx in (3.0, 6.0):
        k = make_kernel(name, hdx * dx)
        pu, grad, M = _lattice_sums(k, dx)
        assert np.all(np.abs(grad) < 1e-10 / dx)
        assert abs(M[0, 1]) < 1e-10 and abs(M[1, 0]) < 1e-10
        assert abs(M[0, 0] - M[1, 1]) < 1e-10
        errs.append((abs(pu - 1.0), abs(M[0, 0] - 1.0)))
    tol = {"quintic": (1e-4, 1e-3), "wendland_c2": (6e-3, 3e-3)}[name]
    assert errs[0][0] < tol[0] and errs[0][1] < tol[1]
    assert errs[1][0] < errs[0][0] and errs[1][1] < errs[0][1]

"""Fused passes of the pressure-coupled step against their NumPy twins, bit for bit."""

import numpy as np

from hybrid import eos
from hybrid.vof_fem import flow_kernels as fk


def _compressibility_reference(alpha, rho_k, fluids):
    out = np.zeros_like(alpha)
    fr = (alpha, 1.0 - alpha) if len(fluids) == 2 else (np.ones_like(alpha),)
    for k, (r0, c, g) in enumerate(fluids):
        r = rho_k[k]
        out += fr[k] * eos.compressibility(r, r0, c, g) / r
    return out


def test_mixture_compressibility_equals_numpy():
    rng = np.random.default_rng(0)
    n = 5000
    alpha = rng.uniform(0, 1, n)
    alpha[:10] = [0, 1, 0, 1, 0.5, 0, 1, 0, 1, 0]
    for fluids in ([(1.0, 10.0, 7.15), (2.0, 14.1, 7.0)], [(1000.0, 40.0, 7.0)]):
        rho_k = np.array([f[0] * (1 + 1e-3 * rng.standard_normal(n)) for f in fluids])
        const = [np.array([f[a] for f in fluids]) for a in range(3)]
        out = fk.mixture_compressibility(alpha, rho_k, *const, len(fluids) == 2, np.empty(n))
        assert np.array_equal(out, _compressibility_reference(alpha, rho_k, fluids))


def _faces(rng, n_own=300, n_ext=340, nf=900, nb=40):
    fo = rng.integers(0, n_ext, nf)
    fn = rng.integers(0, n_ext, nf)
    bc = rng.integers(0, n_own, nb)
    return fo, fn, bc


def test_courant_max_equals_bincounts():
    rng = np.random.default_rng(1)
    n = 300
    fo, fn, bc = _faces(rng, n_own=n)
    vol = rng.uniform(0.5, 1.5, 340)
    phi = rng.normal(size=len(fo))
    work = [np.zeros(n) for _ in range(3)]
    for b in (bc, bc[:0]):
        bphi = rng.normal(size=len(b))
        own_o, own_n = np.flatnonzero(fo < n), np.flatnonzero(fn < n)
        ap = np.abs(phi)
        s = (np.bincount(fo[own_o], weights=ap[own_o], minlength=n)
             + np.bincount(fn[own_n], weights=ap[own_n], minlength=n))
        if len(b):
            s += np.bincount(b, weights=np.abs(bphi), minlength=n)
        ref = float((0.5 * s / vol[:n]).max())
        assert fk.courant_max(phi, fo, fn, b, bphi, vol, n, *work) == ref
    phi[3] = np.nan
    fo[3] = 7
    assert np.isnan(fk.courant_max(phi, fo, fn, bc[:0], bphi[:0], vol, n, *work))


def test_state_checks_agree_with_numpy_tests():
    rng = np.random.default_rng(2)
    n, ne = 200, 230
    rho0 = np.array([1.0, 2.0])
    for case in range(6):
        p = rng.normal(size=ne)
        u = rng.normal(size=(ne, 2))
        rho_k = rho0[:, None] * rng.uniform(0.9, 1.1, (2, ne))
        if case == 1:
            p[5] = np.inf
        elif case == 2:
            u[7, 1] = np.nan
        elif case == 3:
            rho_k[1, 9] = np.nan
        elif case == 4:
            rho_k[0, 11] = 0.5
        elif case == 5:
            rho_k[1, 220] = 0.5  # a halo cell: not checked
        ref = (np.isfinite(p[:n]).all() and np.isfinite(u[:n]).all()
               and np.isfinite(rho_k[:, :n]).all()
               and all((rho_k[k, :n] / rho0[k]).min() >= 0.8
                       and (rho_k[k, :n] / rho0[k]).max() <= 1.2 for k in range(2)))
        assert fk.flow_state_ok(p, u, rho_k, rho0, 0.8, 1.2, n) == ref
        assert ref == (case in (0, 5))
    a = rng.uniform(0, 1, ne)
    assert fk.alpha_ok(a, n, 1e-10)
    for v in (np.nan, -2e-10, 1 + 2e-10):
        b = a.copy()
        b[4] = v
        assert not fk.alpha_ok(b, n, 1e-10)
    b = a.copy()
    b[n + 1] = np.nan
    assert fk.alpha_ok(b, n, 1e-10)


def _boundary_reference(bphi, dt, bc, alpha, b_alpha, p, b_p, b_has_p, given, b_mass, fluids,
                        pb, mk):
    """The NumPy code the kernel replaced (Flow._boundary_mass before)."""
    bv = bphi * dt
    inflow = bv < 0.0
    nk = len(fluids)
    if nk == 2:
        a = np.where(inflow, b_alpha, alpha[bc])
        fr = (a, 1.0 - a)
    else:
        fr = (np.ones(len(bv)),)
    pbv = np.where(inflow & b_has_p, b_p, p[bc])
    out = np.zeros((len(bv), nk))
    for k, (r0, c, g) in enumerate(fluids):
        rk = eos.density(pbv, r0, c, g, pb)
        out[:, k] = fr[k] * rk * bv
    out[given] = b_mass[given]
    for k in range(nk):
        np.subtract.at(mk[k], bc, out[:, k])
    return out


def test_boundary_masses_equal_numpy():
    rng = np.random.default_rng(4)
    n_ext, nb = 120, 50
    bc = rng.integers(0, 100, nb)
    for fluids in ([(1.0, 10.0, 7.15), (2.0, 14.1, 7.0)], [(1000.0, 40.0, 7.0)]):
        const = [np.array([f[a] for f in fluids]) for a in range(3)]
        nk = len(fluids)
        bphi = rng.normal(size=nb)
        alpha = rng.uniform(0, 1, n_ext)
        b_alpha = rng.uniform(0, 1, nb)
        p = 3.0 + 0.1 * rng.normal(size=n_ext)
        b_p = 3.0 + 0.1 * rng.normal(size=nb)
        b_has_p = rng.uniform(size=nb) < 0.5
        given = rng.uniform(size=nb) < 0.3
        b_mass = rng.normal(size=(nb, nk))
        mk = rng.uniform(1, 2, (nk, n_ext))
        mk_ref = mk.copy()
        out = fk.boundary_masses(bphi, 0.01, bc, alpha, b_alpha, p, b_p, b_has_p, given,
                                 b_mass, nk == 2, *const, 3.0, mk, np.empty((nb, nk)))
        ref = _boundary_reference(bphi, 0.01, bc, alpha, b_alpha, p, b_p, b_has_p, given,
                                  b_mass, fluids, 3.0, mk_ref)
        assert np.array_equal(out, ref)
        assert np.array_equal(mk, mk_ref)

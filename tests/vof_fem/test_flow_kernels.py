"""Fused passes of the pressure-coupled step against their NumPy twins, bit for bit."""

import numpy as np

from hybrid import eos
from hybrid.eos import EosTable
from hybrid.vof_fem import flow_kernels as fk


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
                                 b_mass, nk == 2, EosTable(*const, 3.0), mk, np.empty((nb, nk)))
        ref = _boundary_reference(bphi, 0.01, bc, alpha, b_alpha, p, b_p, b_has_p, given,
                                  b_mass, fluids, 3.0, mk_ref)
        assert np.array_equal(out, ref)
        assert np.array_equal(mk, mk_ref)


def test_negative_gather_and_clip_equal_numpy():
    rng = np.random.default_rng(8)
    m = rng.normal(size=3000)
    m[::7] = -1e-19 * rng.uniform(size=len(m[::7]))
    n = 2800
    buf = np.empty(n)
    k = fk.gather_negative(m, n, buf)
    ref = m[:n][m[:n] < 0.0]
    assert k == len(ref) and np.array_equal(buf[:k], ref)
    assert float(-buf[:k].sum()) == float(-ref.sum())
    c = m.copy()
    fk.clip_negative(c, n)
    r = m.copy()
    r[:n][r[:n] < 0.0] = 0.0
    assert np.array_equal(c, r) and (c[n:] < 0).any()


def test_predictor_and_correction_passes_equal_numpy():
    rng = np.random.default_rng(11)
    n, ne, nf, nb = 300, 340, 700, 50
    u = rng.normal(size=(ne, 2))
    H0, H1, acc = (rng.normal(size=(n, 2)) for _ in range(3))
    dt = 0.021
    ref1 = u.copy()
    ref1[:n] = u[:n] + dt * (H0 + acc)
    ref2 = u.copy()
    ref2[:n] = u[:n] + 0.5 * dt * (H0 + H1)
    assert np.array_equal(fk.heun_stage(u, H0, acc, dt, n, np.empty_like(u)), ref1)
    assert np.array_equal(fk.heun_stage(u, H0, H1, 0.5 * dt, n, np.empty_like(u)), ref2)
    x = ref2.copy()
    ref3 = ref2.copy()
    ref3[:n] = ref2[:n] + dt * acc
    fk.add_scaled(x, acc, dt, n)
    assert np.array_equal(x, ref3)
    # boundary velocities of the momentum terms
    has_u = rng.uniform(size=nb) < 0.5
    b_u = rng.normal(size=(nb, 2))
    bc = rng.integers(0, n, nb)
    dirichlet = rng.uniform(size=nb) < 0.5
    bu_ref = np.where(has_u[:, None], b_u, u[bc])
    buv_ref = np.where(dirichlet[:, None], bu_ref, 0.0)
    bu, buv = np.empty((nb, 2)), np.empty((nb, 2))
    fk.boundary_velocities(has_u, b_u, u, bc, dirichlet, bu, buv)
    assert np.array_equal(bu, bu_ref) and np.array_equal(buv, buv_ref)
    assert np.array_equal(np.signbit(buv), np.signbit(buv_ref))


def test_first_not_above_equals_flatnonzero():
    rng = np.random.default_rng(12)
    x = rng.normal(size=500)
    for case in range(4):
        y = x.copy() + 10.0
        if case == 1:
            y[77] = -1.0
        elif case == 2:
            y[300] = np.nan
        elif case == 3:
            y[400], y[20] = 0.0, -5.0
        below = np.flatnonzero(~(y > 0.0))
        assert fk.first_not_above(y, 0.0) == (int(below[0]) if len(below) else -1)


def test_eos_and_mixture_equal_numpy():
    """The Tait density as Flow._eos computes it (base by the kernel, NumPy's power in
    place) against the expression it replaced; the mixture density likewise."""
    rng = np.random.default_rng(13)
    n = 5003
    for r0, c, g in ((1.0, 10.0, 7.0), (2.0, 14.1, 7.15), (1000.0, 40.0, 1.4)):
        pb = 0.37
        p = pb + r0 * c * c * rng.normal(0.0, 0.01, n)
        p[:5] = [np.nan, pb - 2 * r0 * c * c / g, pb - r0 * c * c / g, np.inf, pb]
        base = (p - pb) * g / (r0 * c * c) + 1.0
        with np.errstate(invalid="ignore"):
            ref = r0 * np.where(base > 0, base, np.nan) ** (1.0 / g)
        buf, out = np.empty(n), np.empty(n)
        fk.eos_base(p, pb, g, r0 * c * c, buf)
        with np.errstate(invalid="ignore"):
            np.power(buf, 1.0 / g, out=buf)
        np.multiply(buf, r0, out=out)
        assert np.array_equal(out, ref, equal_nan=True)
        assert np.isnan(out[:3]).all() and np.isfinite(out[5:]).all()
    a = rng.uniform(0, 1, n)
    x0, x1 = rng.normal(size=n), rng.normal(size=n)
    ref = np.empty(n)
    np.add(a * x0, (1.0 - a) * x1, out=ref)
    assert np.array_equal(fk.mixture(a, x0, x1, np.empty(n)), ref)

"""Pressure equation: its fused kernels against their NumPy twins bit for bit, the
PETSc matrix against a dense reference and filled two ways."""

import numpy as np
from mpi4py import MPI

from hybrid import eos
from hybrid.vof_fem import momentum as mo
from hybrid.vof_fem import pressure as pr
from hybrid.vof_fem.faces import BoundaryFaces
from vof_meshes import kh_solver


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
        zero = pr.zero_term_range(*const)
        assert np.all(zero[0] == 0.5 * const[0]) and np.all(zero[1] == 2.0 * const[0])
        out = pr.mixture_compressibility(pr.Mixture(alpha, rho_k, *const, len(fluids) == 2,
                                                    *zero), np.empty(n))
        assert np.array_equal(out, _compressibility_reference(alpha, rho_k, fluids))


def test_absent_phase_skip_keeps_the_bits():
    """Pure cells with the absent phase's density inside, outside and NaN of the
    zero-term range; constants whose range is empty (0 psi / rho would be NaN)."""
    rng = np.random.default_rng(9)
    n = 3000
    alpha = rng.uniform(0, 1, n)
    alpha[: n // 2] = rng.integers(0, 2, n // 2)
    for fluids in ([(1.0, 10.0, 7.0), (1.0, 10.0, 7.0)], [(1.0, 10.0, 7.15), (2.0, 14.1, 900.0)]):
        const = [np.array([f[a] for f in fluids]) for a in range(3)]
        rho_k = const[0][:, None] * rng.uniform(0.5, 3.0, (2, n))
        rho_k[:, :20] = np.nan
        rho_k[0, 20:40] = 1e-3
        zero = pr.zero_term_range(*const)
        out = pr.mixture_compressibility(pr.Mixture(alpha, rho_k, *const, True, *zero),
                                         np.empty(n))
        with np.errstate(all="ignore"):
            ref = _compressibility_reference(alpha, rho_k, fluids)
        assert np.array_equal(out, ref, equal_nan=True)
    # gamma = 900: psi(rho0 / 2) / rho ~ 1e268, beyond the margin: no skipping there
    assert zero[0][1] == np.inf and zero[0][0] == 0.5


def test_pressure_rhs_equals_numpy():
    rng = np.random.default_rng(10)
    n, ne, nb = 400, 450, 60
    for fluids in ([(1.0, 10.0, 7.15), (2.0, 14.1, 7.0)], [(1000.0, 40.0, 7.0)]):
        two = len(fluids) == 2
        const = [np.array([f[a] for f in fluids]) for a in range(3)]
        alpha = rng.uniform(0, 1, ne)
        alpha[::3] = rng.integers(0, 2, len(alpha[::3]))
        rho_k = const[0][:, None] * (1 + 1e-3 * rng.standard_normal((len(fluids), ne)))
        vol = rng.uniform(0.5, 1.5, ne)
        p, pconv, div = rng.normal(size=ne), rng.normal(size=n), rng.normal(size=n)
        bc = rng.integers(0, n, nb)
        dirp = rng.uniform(size=nb) < 0.5
        bcoef, b_p = rng.normal(size=nb), rng.normal(size=nb)
        dt = 0.013
        # reference: Flow.advance before the kernel
        C = _compressibility_reference(alpha, rho_k, fluids)[:n]
        cdiag = C * vol[:n] / dt
        rhs = cdiag * p[:n] - C * vol[:n] * pconv - div
        np.add.at(rhs, bc[dirp], bcoef[dirp] * b_p[dirp])
        o_cdiag, o_rhs = np.empty(n), np.empty(n)
        mix = pr.Mixture(alpha, rho_k, *const, two, *pr.zero_term_range(*const))
        pr.pressure_rhs(mix, vol, dt, p, pconv, div, bc, dirp, bcoef, b_p, n, o_cdiag, o_rhs)
        assert np.array_equal(o_cdiag, cdiag) and np.array_equal(o_rhs, rhs)


def _boundary_case(rng, nb=60, n_ext=90):
    kind = rng.integers(0, 3, nb)  # wall, slip, Dirichlet (2)
    return dict(kind=kind, has_p=rng.uniform(size=nb) < 0.6, has_u=rng.uniform(size=nb) < 0.6,
                b_u=rng.normal(size=(nb, 2)), ut=rng.normal(size=(n_ext, 2)),
                bc=rng.integers(0, 70, nb), blen=rng.uniform(0.5, 1, nb),
                bnx=rng.normal(size=nb), bny=rng.normal(size=nb), bgn=rng.normal(size=nb),
                rho=rng.uniform(1, 2, n_ext), bdelta=rng.uniform(0.1, 0.2, nb),
                b_p=rng.normal(size=nb), p=rng.normal(size=n_ext))


def test_boundary_fluxes_equal_numpy():
    """The two boundary passes of Flow.advance against the NumPy code they replaced."""
    D, dt = 2, 0.01
    for seed in range(3):
        q = _boundary_case(np.random.default_rng(seed))
        kind, bc, blen, bnx, bny, bgn = (q[k] for k in ("kind", "bc", "blen", "bnx", "bny",
                                                          "bgn"))
        rho, bdelta, ut = q["rho"], q["bdelta"], q["ut"]
        nb = len(bc)
        # reference (Flow.advance before the kernels)
        dirp = q["has_p"] & (kind == D)
        bphis = np.zeros(nb)
        ub = np.where(q["has_u"][:, None], q["b_u"], ut[bc])
        dirich = kind == D
        bphis[dirich] = blen[dirich] * (bnx[dirich] * ub[dirich, 0] + bny[dirich] * ub[dirich, 1])
        bphis[dirp] += dt * blen[dirp] * bgn[dirp]
        bcoef = np.zeros(nb)
        bcoef[dirp] = dt * blen[dirp] / (rho[bc[dirp]] * bdelta[dirp])
        bacc = np.zeros(nb)
        wall = kind != D
        uw = ut[bc[wall]]
        bacc[wall] = -(bnx[wall] * uw[:, 0] + bny[wall] * uw[:, 1]) / dt
        bacc[dirp] = bgn[dirp] - (q["b_p"][dirp] - q["p"][bc[dirp]]) / (rho[bc[dirp]] * bdelta[dirp])
        bphi = np.zeros(nb)
        dn = (kind == D) & ~dirp
        bphi[dn] = bphis[dn]
        bphi[dirp] = bphis[dirp] + dt * blen[dirp] * (bacc[dirp] - bgn[dirp])
        # kernels
        o_bphis, o_bcoef, o_dirp = np.empty(nb), np.empty(nb), np.empty(nb, dtype=np.bool_)
        faces = BoundaryFaces(bc, blen, bnx, bny, bdelta)
        pr.predicted_boundary(kind, D, q["has_p"], q["has_u"], q["b_u"], ut, faces, bgn, rho, dt,
                              o_bphis, o_bcoef, o_dirp)
        o_bacc, o_bphi = np.empty(nb), np.full(nb, np.nan)
        pr.corrected_boundary(kind, D, o_dirp, ut, faces, bgn, q["b_p"], q["p"], rho, dt,
                              o_bphis, o_bacc, o_bphi)
        assert np.array_equal(o_dirp, dirp) and dirp.any() and (dirich & ~dirp).any()
        for a, b in ((o_bphis, bphis), (o_bcoef, bcoef), (o_bacc, bacc), (o_bphi, bphi)):
            assert np.array_equal(a, b)


def test_corrected_fluxes_equal_numpy():
    rng = np.random.default_rng(11)
    ne, nf, dt = 340, 700, 0.021
    fo, fn = rng.integers(0, ne, nf), rng.integers(0, ne, nf)
    p, rho_f = rng.normal(size=ne), rng.uniform(1, 2, nf)
    fdelta, gn = rng.uniform(0.1, 0.2, nf), rng.normal(size=nf)
    phis, flen = rng.normal(size=nf), rng.uniform(0.5, 1, nf)
    af_ref = gn - (p[fn] - p[fo]) / (rho_f * fdelta)
    phi_ref = phis + dt * flen * (af_ref - gn)
    af, phi = np.empty(nf), np.empty(nf)
    pr.corrected_fluxes(p, rho_f, fo, fn, fdelta, gn, phis, flen, dt, af, phi)
    assert np.array_equal(af, af_ref) and np.array_equal(phi, phi_ref)


def test_pressure_matrix_matches_dense_reference():
    sc, s = kh_solver(6, 2.0, comm=MPI.COMM_SELF, cell="tri")
    fv, fl = s.fv, s.flow
    n = fv.n_own
    dt = 0.01
    rho_f = np.zeros(len(fv.fo))
    mo.face_interp(fl.rho, fv.fo, fv.fn, fv.fw, rho_f)
    coef = np.zeros(len(fv.fo))
    pr.face_coefficients(fv.fo, fv.fn, fv.flen, fv.fdelta, rho_f, dt, coef)
    cdiag = fl._compressibility()[:n] * fv.vol[:n] / dt
    fl.pressure.assemble(coef, cdiag, np.zeros(0, dtype=np.int64), np.zeros(0))
    dense = np.diag(cdiag)
    own = {g: i for i, g in enumerate(fv.gid[:n])}
    for f in range(len(fv.fo)):
        o, q = fv.fo[f], fv.fn[f]
        go, gq = own[fv.gid[o]], own[fv.gid[q]]
        if o < n:
            dense[go, go] += coef[f]
            dense[go, gq] -= coef[f]
        if q < n:
            dense[gq, gq] += coef[f]
            dense[gq, go] -= coef[f]
    A = fl.pressure.A
    x = A.createVecRight()
    y = A.createVecLeft()
    v = np.random.default_rng(0).normal(size=n)
    x.array[:] = v
    A.mult(x, y)
    np.testing.assert_allclose(y.array, dense @ v, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(dense, dense.T, atol=1e-14)


def test_pressure_matrix_direct_values_equal_set_values():
    """One rank: the matrix on our value array equals the one filled by
    setValuesLocalCSR, entry for entry and in its solution; a row with one global
    column twice keeps the general path."""
    sc, s = kh_solver(6, 2.0, comm=MPI.COMM_SELF, cell="tri")
    fv = s.fv
    n = fv.n_own
    rng = np.random.default_rng(3)
    coef = rng.uniform(0.5, 2.0, len(fv.fo))
    cdiag = rng.uniform(0.1, 1.0, n)
    bc_cell = np.array([0, 5, 5], dtype=np.int64)
    bcoef = rng.uniform(0.1, 1.0, 3)
    rhs = rng.normal(size=n)
    out = []
    for direct in (True, False):
        ps = pr.PressureSystem(fv, direct=direct)
        assert ps.direct == direct
        for _ in range(2):  # refilled: the second fill must replace, not add
            ps.assemble(coef, cdiag, bc_cell, bcoef)
        indptr, cols, vals = ps.A.getValuesCSR()
        out.append((indptr, cols, vals, ps.solve(rhs, np.zeros(n), 0, 0.0)))
    for a, b in zip(*out):
        assert np.array_equal(a, b)
    ps = pr.PressureSystem(fv)
    gcols = fv.gid[ps.cols].copy()
    gcols[ps.indptr[0] + 1] = gcols[ps.indptr[0]]
    assert not ps._direct_pattern(gcols)

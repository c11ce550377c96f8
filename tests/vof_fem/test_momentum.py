"""Momentum kernels (gradients, convection, viscosity, reconstruction, traced face
points) against plain loops and least-squares references."""

import numpy as np
from mpi4py import MPI

from hybrid.vof_fem import momentum as mo
from vof_meshes import kh_solver


def _random_state(s, seed=1):
    rng = np.random.default_rng(seed)
    fv = s.fv
    u = np.zeros((fv.n_ext, 2))
    u[: fv.n_own] = rng.normal(size=(fv.n_own, 2))
    fv.halo.update(u)
    return u


def test_momentum_kernels_match_references():
    sc, s = kh_solver(8, 2.0, comm=MPI.COMM_SELF, cell="tri")
    fv, fl = s.fv, s.flow
    n = fv.n_own
    u = _random_state(s)
    # least-squares gradient
    grad = np.zeros((fv.n_ext, 2, 2))
    mo.ls_gradient(u, fv.fo, fv.fn, fv.cx, fv.cy, fl.ls_minv, n, grad)
    for c in range(0, n, 7):
        rows, rhs = [], []
        for f in np.flatnonzero((fv.fo == c) | (fv.fn == c)):
            o = fv.fn[f] if fv.fo[f] == c else fv.fo[f]
            rows.append([fv.cx[o] - fv.cx[c], fv.cy[o] - fv.cy[c]])
            rhs.append(u[o] - u[c])
        ref = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)[0].T
        np.testing.assert_allclose(grad[c], ref, rtol=1e-8, atol=1e-10)
    fv.halo.update(grad)
    # convection (linear upwind) and viscosity against plain loops
    phi = np.random.default_rng(2).normal(size=len(fv.fo)) * 0.01
    out = np.zeros((n, 2))
    mo.convection(u, grad, phi, fv.fo, fv.fn, fv.fmx, fv.fmy, fv.cx, fv.cy, fv.vol, n,
                  fv.bc, np.zeros(len(fv.bc)), np.zeros((len(fv.bc), 2)), out)
    ref = np.zeros((n, 2))
    mu_f = np.full(len(fv.fo), 0.3)
    rho = 1.0 + np.arange(fv.n_ext) % 3
    vis = np.zeros((n, 2))
    mo.viscosity(u, mu_f, rho, fv.fo, fv.fn, fv.flen, fv.fdelta, fv.vol, n,
                 mo.ViscousFaces(fv.bc, np.zeros(0), np.zeros(0), np.zeros(0),
                                 np.zeros((0, 2)), np.zeros(0, dtype=bool)), vis)
    vref = np.zeros((n, 2))
    for f in range(len(fv.fo)):
        o, q = fv.fo[f], fv.fn[f]
        up = o if phi[f] >= 0 else q
        xf = np.array([fv.fmx[f], fv.fmy[f]])
        uf = u[up] + grad[up] @ (xf - np.array([fv.cx[up], fv.cy[up]]))
        d = 0.3 * fv.flen[f] / fv.fdelta[f] * (u[q] - u[o])
        if o < n:
            ref[o] -= phi[f] * (uf - u[o]) / fv.vol[o]
            vref[o] += d / (rho[o] * fv.vol[o])
        if q < n:
            ref[q] += phi[f] * (uf - u[q]) / fv.vol[q]
            vref[q] -= d / (rho[q] * fv.vol[q])
    np.testing.assert_allclose(out, ref, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(vis, vref, rtol=1e-12, atol=1e-12)
    # reconstruction is exact for uniform fields (a_f = A . e_f on these triangles)
    A = np.array([0.7, -1.3])
    acc_f = fv.fe @ A
    racc = np.zeros((n, 2))
    mo.reconstruct(acc_f, fv.fo, fv.fn, fv.fnx, fv.fny, fv.flen, fv.bc, fv.bnx, fv.bny,
                   fv.blen, fv.bnx * A[0] + fv.bny * A[1], fl.r_minv, n, racc)
    np.testing.assert_allclose(racc, np.broadcast_to(A, racc.shape), atol=1e-13)


def test_traced_face_points_equal_numpy():
    from hybrid.run import build_solver
    from hybrid.scenes import make

    s = build_solver(make("kelvin_helmholtz", {"mode": "vof", "resolution": 24}))
    fv = s.fv
    rng = np.random.default_rng(6)
    u = rng.normal(size=(fv.n_ext, 2))
    faces = np.sort(rng.choice(len(fv.fo), 40, replace=False)).astype(np.int64)
    dt = 0.01
    fm = np.column_stack([fv.fmx, fv.fmy])
    va, vb = np.zeros((40, 2)), np.zeros((40, 2))
    mo.vertex_velocity(u, fv.vol, fv.vptr, fv.vcells, fv.fva[faces], va)
    mo.vertex_velocity(u, fv.vol, fv.vptr, fv.vcells, fv.fvb[faces], vb)
    w = fv.fw[faces][:, None]
    vm = w * u[fv.fo[faces]] + (1.0 - w) * u[fv.fn[faces]]
    ref = (fv.fa[faces] - dt * va, fv.fb[faces] - dt * vb, fm[faces] - dt * vm)
    out = tuple(np.empty((40, 2)) for _ in range(3))
    mo.traced_face_points(faces, fv.fva, fv.fvb, fv.fa, fv.fb, fm, fv.fw, fv.fo, fv.fn, u,
                          fv.vol, (fv.vptr, fv.vcells), dt, out)
    for a, b in zip(out, ref):
        assert np.array_equal(a, b)


def _ls_gradient_loop(q, fo, fn, cx, cy, minv, n):
    """Plain-Python least-squares gradients, face by face (the sums in face order)."""
    K = q.shape[1]
    out = np.zeros((len(q), K, 2))
    for f in range(len(fo)):
        o, s = int(fo[f]), int(fn[f])
        dx, dy = cx[s] - cx[o], cy[s] - cy[o]
        for k in range(K):
            dq = q[s, k] - q[o, k]
            for c in (o, s):
                if c < n:
                    out[c, k, 0] += dx * dq
                    out[c, k, 1] += dy * dq
    for c in range(n):
        for k in range(K):
            bx, by = out[c, k, 0], out[c, k, 1]
            out[c, k, 0] = minv[c, 0, 0] * bx + minv[c, 0, 1] * by
            out[c, k, 1] = minv[c, 1, 0] * bx + minv[c, 1, 1] * by
    return out[:n]


def test_ls_gradient_equals_the_face_loop():
    """The unrolled two-column path (velocities) and the general one, bit for bit."""
    from hybrid.run import build_solver
    from hybrid.scenes import make

    s = build_solver(make("kelvin_helmholtz", {"mode": "vof", "resolution": 12}))
    fv, fl = s.fv, s.flow
    n = fv.n_own
    rng = np.random.default_rng(14)
    for K in (2, 1, 4):
        q = rng.normal(size=(fv.n_ext, K))
        out = np.full((fv.n_ext, K, 2), np.nan)
        mo.ls_gradient(q, fv.fo, fv.fn, fv.cx, fv.cy, fl.ls_minv, n, out)
        ref = _ls_gradient_loop(q, fv.fo, fv.fn, fv.cx, fv.cy, fl.ls_minv, n)
        assert np.array_equal(out[:n], ref)


def test_convection_and_viscosity_equal_the_face_loops():
    """Both components per face (the loads shared) against plain-Python loops over
    faces and components, bit for bit."""
    from hybrid.run import build_solver
    from hybrid.scenes import make

    s = build_solver(make("kelvin_helmholtz", {"mode": "vof", "resolution": 12}))
    fv = s.fv
    n, nf, nb = fv.n_own, len(fv.fo), len(fv.bc)
    rng = np.random.default_rng(15)
    u, grad = rng.normal(size=(fv.n_ext, 2)), rng.normal(size=(fv.n_ext, 2, 2))
    phi, mu_f, rho = rng.normal(size=nf), rng.uniform(1, 2, nf), rng.uniform(1, 2, fv.n_ext)
    bc = rng.integers(0, n, 30)
    bphi, bu, bmu = rng.normal(size=30), rng.normal(size=(30, 2)), rng.uniform(1, 2, 30)
    blen, bdelta, bvisc = rng.uniform(0.5, 1, 30), rng.uniform(0.1, 0.2, 30), rng.uniform(size=30) < 0.5
    start = rng.normal(size=(n, 2))
    conv, visc = start.copy(), start.copy()
    mo.convection(u, grad, phi, fv.fo, fv.fn, fv.fmx, fv.fmy, fv.cx, fv.cy, fv.vol, n, bc,
                  bphi, bu, conv)
    mo.viscosity(u, mu_f, rho, fv.fo, fv.fn, fv.flen, fv.fdelta, fv.vol, n,
                 mo.ViscousFaces(bc, bmu, blen, bdelta, bu, bvisc), visc)
    rc, rv = start.copy(), start.copy()
    for f in range(nf):
        o, q, ph = int(fv.fo[f]), int(fv.fn[f]), phi[f]
        up = o if ph >= 0.0 else q
        rx, ry = fv.fmx[f] - fv.cx[up], fv.fmy[f] - fv.cy[up]
        w = mu_f[f] * fv.flen[f] / fv.fdelta[f]
        for k in range(2):
            uf = u[up, k] + grad[up, k, 0] * rx + grad[up, k, 1] * ry
            d = w * (u[q, k] - u[o, k])
            if o < n:
                rc[o, k] -= ph * (uf - u[o, k]) / fv.vol[o]
                rv[o, k] += d / (rho[o] * fv.vol[o])
            if q < n:
                rc[q, k] += ph * (uf - u[q, k]) / fv.vol[q]
                rv[q, k] -= d / (rho[q] * fv.vol[q])
    for j in range(30):
        c = bc[j]
        for k in range(2):
            if bphi[j] < 0.0:
                rc[c, k] -= bphi[j] * (bu[j, k] - u[c, k]) / fv.vol[c]
            if bvisc[j]:
                rv[c, k] += bmu[j] * blen[j] / bdelta[j] * (bu[j, k] - u[c, k]) / (rho[c] * fv.vol[c])
    assert np.array_equal(conv, rc) and np.array_equal(visc, rv)


def test_viscosity_transpose_matches_its_reference():
    import vof_reference as vref

    from hybrid.vof_fem import momentum as mo

    rng = np.random.default_rng(11)
    n_ext, n_own, nf = 24, 20, 50
    fo = rng.integers(0, n_ext, nf)
    fn = (fo + rng.integers(1, n_ext, nf)) % n_ext
    grad = rng.normal(size=(n_ext, 2, 2))
    mu_f, fw = rng.uniform(0.1, 10, nf), rng.uniform(0.3, 0.7, nf)
    th = rng.uniform(0, 2 * np.pi, nf)
    flen, vol, rho = rng.uniform(0.5, 1, nf), rng.uniform(0.5, 1, n_ext), rng.uniform(1, 1000, n_ext)
    out = np.zeros((n_own, 2))
    mo.viscosity_transpose(grad, mu_f, rho, fo, fn, fw, np.cos(th), np.sin(th), flen, vol,
                           n_own, out)
    ref = vref.viscosity_transpose_reference(grad, mu_f, rho, fo, fn, fw, np.cos(th),
                                             np.sin(th), flen, vol, n_own)
    np.testing.assert_allclose(out, ref, rtol=1e-12, atol=1e-14)


def test_viscosity_transpose_of_a_rigid_rotation_balances_the_laplacian_part():
    """``u = (-y, x)`` (rigid rotation): ``grad u + grad u^T = 0``, so the full viscous
    stress vanishes; the transposed part is minus the Laplacian part face by face."""
    from vof_meshes import rectangle

    from hybrid.vof_fem import momentum as mo
    from hybrid.vof_fem.faces import build_fv_mesh

    mesh, tags, groups = rectangle(6, "quad", comm=MPI.COMM_SELF)
    fv = build_fv_mesh(mesh, tags, groups, {k: "wall" for k in groups}, [], MPI.COMM_SELF)
    u = np.column_stack([-fv.cy, fv.cx])
    n = fv.n_own
    minv = np.zeros((n, 2, 2))
    mo.ls_matrices(fv.fo, fv.fn, fv.cx, fv.cy, n, minv)
    grad = np.zeros((fv.n_ext, 2, 2))
    mo.ls_gradient(u, fv.fo, fv.fn, fv.cx, fv.cy, minv, n, grad)
    mu_f = np.full(len(fv.fo), 2.0)
    rho = np.ones(fv.n_ext)
    lap = np.zeros((n, 2))
    nb = len(fv.bc)
    mo.viscosity(u, mu_f, rho, fv.fo, fv.fn, fv.flen, fv.fdelta, fv.vol, n,
                 mo.ViscousFaces(fv.bc, np.zeros(nb), fv.blen, fv.bdelta, np.zeros((nb, 2)),
                                 np.zeros(nb, bool)), lap)
    tr = np.zeros((n, 2))
    mo.viscosity_transpose(grad, mu_f, rho, fv.fo, fv.fn, fv.fw, fv.fnx, fv.fny, fv.flen,
                           fv.vol, n, tr)
    assert np.max(np.abs(lap)) > 1.0  # the wall cells: not a trivial zero
    np.testing.assert_allclose(lap + tr, 0.0, atol=1e-10)


def test_face_harmonic_is_the_weighted_harmonic_mean():
    from hybrid.vof_fem import momentum as mo

    q = np.array([10.0, 0.1, 2.0, 0.0])
    fo, fn = np.array([0, 1, 2]), np.array([1, 2, 3])
    fw = np.array([0.5, 0.3, 0.5])
    out = np.empty(3)
    mo.face_harmonic(q, fo, fn, fw, out)
    np.testing.assert_allclose(out[:2], [1 / (0.5 / 10 + 0.5 / 0.1), 1 / (0.3 / 0.1 + 0.7 / 2)],
                               rtol=1e-15)
    assert out[2] == 0.0

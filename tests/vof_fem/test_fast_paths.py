"""Fast paths of the prescribed-velocity step against their slow references: faces
near the interface only, distinct end points, bounding sweeps over the faces of the
cells out of [0, 1], the violation, and the whole step (same bits)."""

import numpy as np
from mpi4py import MPI

from hybrid.vof_fem import advection as adv
from hybrid.vof_fem.plic import FULL, MIXED
from hybrid.vof_fem.solver import VoFSolver

COMM = MPI.COMM_SELF


def _vortex(n=24, cell="quad", steps=5):
    import hybrid.scenes as S
    from vof_meshes import rectangle

    mesh, tags, groups = rectangle(n, cell, comm=COMM)
    s = VoFSolver(S.make("single_vortex", {"n": n}), COMM, mesh, tags, groups)
    for _ in range(steps):
        s.advance(s.stable_dt())
    return s


def test_split_and_listed_faces_match_face_fluxes():
    for cell in ("quad", "tri"):
        s = _vortex(cell=cell)
        fv = s.fv
        vflux, ab, bb, mb = s._prescribed_geometry(s.stable_dt())
        plic = s.recon(s.alpha)
        full = np.zeros(len(fv.fo))
        adv.face_fluxes(s.swept, ab, bb, mb, vflux, s.alpha, plic, full)
        out = np.full(len(fv.fo), np.nan)
        faces = np.empty(len(fv.fo), dtype=np.int64)
        k = adv.split_faces(fv.cand_ptr, fv.cand, plic, vflux, out, faces)
        faces = faces[:k]
        # reference of the split: the faces with a mixed candidate or two kinds of cells
        flags = [set(plic[fv.cand[fv.cand_ptr[f]:fv.cand_ptr[f + 1]], 0]) for f in
                 range(len(fv.fo))]
        ref = [f for f, fl in enumerate(flags) if MIXED in fl or len(fl) > 1]
        np.testing.assert_array_equal(faces, ref)
        pure = np.setdiff1d(np.arange(len(fv.fo)), faces)
        np.testing.assert_array_equal(
            out[pure], [vflux[f] if flags[f] == {FULL} else 0.0 for f in pure])
        assert np.all(np.isnan(out[faces])) and 0 < k < len(fv.fo) // 2
        adv.face_fluxes_listed(faces, s.swept, ab[faces], bb[faces], mb[faces], vflux, s.alpha,
                               plic, out)
        np.testing.assert_array_equal(out, full)


def test_face_end_points_against_unique():
    rng = np.random.default_rng(1)
    n_ends, nf = 50, 80
    end_a = rng.integers(0, n_ends, nf)
    end_b = rng.integers(0, n_ends, nf)
    faces = np.sort(rng.choice(nf, 30, replace=False))
    slot = np.full(n_ends, -1, dtype=np.int64)
    ends = np.empty(n_ends, dtype=np.int64)
    ia = np.empty(len(faces), dtype=np.int64)
    ib = np.empty(len(faces), dtype=np.int64)
    k = adv.face_end_points(faces, end_a, end_b, slot, ends, ia, ib)
    assert sorted(ends[:k]) == sorted(set(end_a[faces]) | set(end_b[faces]))
    np.testing.assert_array_equal(ends[ia], end_a[faces])
    np.testing.assert_array_equal(ends[ib], end_b[faces])
    assert np.all(slot == -1)


def test_cell_faces_csr():
    fo = np.array([0, 0, 1, 2, 3])
    fn = np.array([1, 2, 3, 3, 0])
    ptr, faces = adv.cell_faces(fo, fn, 5)
    for c in range(5):
        ref = sorted(f for f in range(len(fo)) if c in (fo[f], fn[f]))
        assert faces[ptr[c]:ptr[c + 1]].tolist() == ref


def test_violation_against_numpy():
    rng = np.random.default_rng(2)
    a = rng.uniform(-0.1, 1.2, 40)
    assert adv.violation(a, 30) == max(np.max(a[:30] - 1.0), np.max(-a[:30]))
    a[3] = np.nan
    assert np.isnan(adv.violation(a, 30))
    assert adv.violation(a, 0) == -np.inf


def test_bound_sweep_is_bound_transfer_bit_for_bit():
    for cell in ("quad", "tri"):
        s = _vortex(16, cell, steps=0)
        fv = s.fv
        n = fv.n_own
        rng = np.random.default_rng(3)
        alpha = np.clip(rng.uniform(-0.1, 1.1, fv.n_ext), 0.0, 1.0)
        bad = rng.choice(fv.n_ext, 25, replace=False)
        alpha[bad] += rng.choice([-1.0, 1.0], 25) * rng.uniform(1e-17, 1e-2, 25)
        ref = np.zeros(n)
        adv.bound_transfer(alpha, fv.vol, fv.nvert, fv.fo, fv.fn, n, ref)
        alpha[:3] = [1e-310, -3e-320, 0.3]  # subnormal products alpha V
        ref = np.zeros(n)
        adv.bound_transfer(alpha, fv.vol, fv.nvert, fv.fo, fv.fn, n, ref)
        for exact, tiny in (adv.exact_rescale(fv.vol), (np.zeros(fv.n_ext, bool), 0.0)):
            a = alpha.copy()
            worst = adv.bound_sweep(a, fv.vol, exact, tiny, 1.0 / fv.nvert, fv.fo, fv.fn, n,
                                    s._cf_ptr, s._cf, s._fmark, s._cmark, s._cells, s._work)
            np.testing.assert_array_equal(a[:n], ref)
            np.testing.assert_array_equal(a[n:], alpha[n:])
            assert (worst > 0) == (adv.violation(a, n) > 0)
            assert not s._fmark.any() and not s._cmark.any()
        assert adv.exact_rescale(fv.vol)[0].all()  # structured: areas 2^-k


def test_exact_rescale_flags_powers_of_two():
    exact, tiny = adv.exact_rescale(np.array([0.25, 0.3, 1.0, 2.0 ** -20]))
    assert exact.tolist() == [True, False, True, True]
    assert tiny == 2.0 ** -1002


def test_prescribed_step_matches_the_all_faces_step():
    """The step tracing the faces near the interface only against tracing all faces
    (``_prescribed_geometry`` + ``advect``): the same bits after 30 steps."""
    fast, slow = _vortex(32, steps=0), _vortex(32, steps=0)
    dt = fast.stable_dt()
    for _ in range(30):
        fast.advance(dt)
        vflux, ab, bb, mb = slow._prescribed_geometry(dt)
        slow.advect(vflux, ab, bb, mb)
        slow.t += dt
    np.testing.assert_array_equal(fast.alpha, slow.alpha)
    u = fast.prescribed.velocity(np.column_stack([fast.fv.cx, fast.fv.cy])) * \
        fast.prescribed.g(fast.t)
    np.testing.assert_array_equal(fast.u, u)  # evaluated when read, at the current t


def test_pack_planes_against_numpy():
    from hybrid.vof_fem.plic import pack_planes

    rng = np.random.default_rng(4)
    flag = rng.integers(0, 3, 12)
    nrm = rng.normal(size=(9, 2))
    s = rng.normal(size=9)
    plic = np.full((12, 4), -7.0)
    pack_planes(flag, nrm, s, 9, plic)
    np.testing.assert_array_equal(plic[:9], np.column_stack([flag[:9], nrm, s]))
    assert np.all(plic[9:] == -7.0)


def test_clipped_area_fast_paths_match_clip():
    from hybrid.vof_fem.polygon import MAXV, clip, clipped_area, signed_area

    rng = np.random.default_rng(5)
    qx, qy = np.empty(MAXV), np.empty(MAXV)
    kinds = set()
    for _ in range(400):
        m = int(rng.integers(3, 6))
        ang = np.sort(rng.uniform(0, 2 * np.pi, m))
        px, py = np.cos(ang) + rng.normal(), np.sin(ang) + rng.normal()
        th = rng.uniform(0, 2 * np.pi)
        nx, ny = np.cos(th), np.sin(th)
        proj = nx * px + ny * py
        s = rng.choice([rng.uniform(proj.min() - 1, proj.max() + 1), proj.max(), proj.min()])
        k = clip(px, py, m, nx, ny, s, qx, qy)
        ref = signed_area(qx, qy, k) if k >= 3 else 0.0
        assert clipped_area(px, py, m, nx, ny, s, qx, qy) == ref  # bit for bit
        n_in = int(np.sum(nx * px + ny * py - s <= 0.0))
        kinds.add("outside" if n_in == 0 else "inside" if n_in == m else "cut")
    assert kinds == {"outside", "inside", "cut"}

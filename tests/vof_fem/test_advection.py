"""Geometric advection: fluxes against the slow reference, exact translation of
straight interfaces, conservation, bounds, and the single-vortex / Zalesak errors."""

import numpy as np
import pytest
from mpi4py import MPI

from hybrid.scene import (Domain, Fluid, Initial, MeshSpec, PrescribedFlow, Regions, Resolution,
                          Scene, Time)
import vof_reference as vref
from hybrid.vof_fem import advection as adv
from hybrid.vof_fem.solver import VoFSolver

COMM = MPI.COMM_WORLD
U, V = 1.0, 0.5
TRANSLATION = PrescribedFlow(
    stream=lambda x: -U * x[..., 1] + V * x[..., 0],
    velocity=lambda x: np.broadcast_to(np.array([U, V]), x.shape).copy(),
    g=lambda t: 1.0, G=lambda t: float(t))
BAND = (0.3, 0.55)


def _band(x):
    return np.where((x[:, 1] > BAND[0]) & (x[:, 1] < BAND[1]), "band", "rest")


def _translation_scene(n):
    return Scene(
        name="test_translation", domain=Domain((0, 0), (1, 1), (True, True)),
        fluids=(Fluid("band", 1.0, 10.0, 1.0), Fluid("rest", 1.0, 10.0, 1.0)),
        initial=Initial(fluid=_band, velocity=lambda x: np.zeros((len(x), 2))),
        regions=Regions(mesh=MeshSpec("periodic_box", {}),
                        boundaries={k: "periodic" for k in ("left", "right", "bottom", "top")}),
        resolution=Resolution(dx=1 / n), time=Time(t_end=1.0, courant=0.5),
        prescribed_flow=TRANSLATION)


def _solver(scene, n, cell="quad", comm=COMM):
    from vof_meshes import rectangle

    mesh, tags, groups = rectangle(n, cell, comm=comm)
    return VoFSolver(scene, comm, mesh, tags, groups)


def _run(s, t_end):
    while s.t < t_end - 1e-12 * t_end:
        s.advance(min(s.stable_dt(), t_end - s.t))


def _e1(s, a0):
    n = s.fv.n_own
    return s.comm.allreduce(float(np.sum(np.abs(s.alpha[:n] - a0) * s.fv.vol[:n])))


def test_prescribed_mode_follows_the_scene_field():
    """The mode is the scene's declared flow, whatever the scene is called."""
    import hybrid.scenes as S

    sc = S.make("single_vortex", {"n": 8}).replace(name="renamed")
    s = _solver(sc, 8, comm=MPI.COMM_SELF)
    assert s.prescribed is sc.prescribed_flow and s.flow is None


def test_face_fluxes_match_reference():
    import hybrid.scenes as S

    s = _solver(S.make("single_vortex", {"n": 24}), 24, "tri", MPI.COMM_SELF)
    for _ in range(5):
        s.advance(s.stable_dt())
    vflux, ab, bb, mb = s._prescribed_geometry(s.stable_dt())
    plic = s.recon(s.alpha)
    fv = s.fv
    out = np.zeros(len(fv.fo))
    adv.face_fluxes(adv.swept_mesh(fv), ab, bb, mb, vflux, s.alpha, plic, out)
    ref = vref.face_fluxes_reference(fv, ab, bb, mb, vflux, s.alpha, plic)
    assert np.count_nonzero((out != 0) & (out != vflux)) > 50  # geometry was exercised
    np.testing.assert_allclose(out, ref, rtol=0, atol=1e-15)


def test_bound_transfer_matches_reference_and_conserves():
    from vof_meshes import rectangle

    from hybrid.vof_fem.faces import build_fv_mesh

    mesh, tags, groups = rectangle(8, "quad", comm=MPI.COMM_SELF)
    fv = build_fv_mesh(mesh, tags, groups, {k: "wall" for k in groups}, [], MPI.COMM_SELF)
    rng = np.random.default_rng(3)
    alpha = np.clip(rng.uniform(-0.2, 1.2, fv.n_ext), -0.05, 1.05)
    out = np.zeros(fv.n_own)
    adv.bound_transfer(alpha, fv.vol, fv.nvert, fv.fo, fv.fn, fv.n_own, out)
    ref = alpha[: fv.n_own] * fv.vol[: fv.n_own]
    for f in range(len(fv.fo)):
        o, q = fv.fo[f], fv.fn[f]
        ao, aq = alpha[o], alpha[q]
        wo, wq = 1 / fv.nvert[o], 1 / fv.nvert[q]
        t = 0.0
        if ao > 1 and aq < 1:
            t += min((ao - 1) * fv.vol[o] * wo, (1 - max(aq, 0)) * fv.vol[q] * wq)
        if aq > 1 and ao < 1:
            t -= min((aq - 1) * fv.vol[q] * wq, (1 - max(ao, 0)) * fv.vol[o] * wo)
        if ao < 0 and aq > 0:
            t -= min(-ao * fv.vol[o] * wo, min(aq, 1) * fv.vol[q] * wq)
        if aq < 0 and ao > 0:
            t += min(-aq * fv.vol[q] * wq, min(ao, 1) * fv.vol[o] * wo)
        ref[o] -= t
        ref[q] += t
    np.testing.assert_allclose(out, ref / fv.vol[: fv.n_own], atol=1e-15)
    assert np.sum(out * fv.vol) == pytest.approx(np.sum(alpha * fv.vol), rel=1e-14)
    assert out.max() - 1 < alpha.max() - 1 and -out.min() < -alpha.min()


def _band_fraction(fv, shift_y):
    """Exact band fraction after a translation by ``shift_y`` (mod 1), all cells."""
    from vof_reference import area_reference, clip_reference

    out = np.zeros(fv.n_own)
    for c in range(fv.n_own):
        nv = fv.nvert[c]
        poly = np.column_stack([fv.cvx[c, :nv], fv.cvy[c, :nv]])
        a = 0.0
        for k in (-1, 0, 1):
            lo, hi = BAND[0] + shift_y + k, BAND[1] + shift_y + k
            piece = clip_reference(poly, np.array([0.0, 1.0]), hi)
            if len(piece):
                piece = clip_reference(piece, np.array([0.0, -1.0]), -lo)
            a += area_reference(piece) if len(piece) else 0.0
        out[c] = a / fv.vol[c]
    return out


@pytest.mark.mpi
@pytest.mark.parametrize("cell", ["quad", "tri"])
def test_straight_band_translates_exactly(cell):
    s = _solver(_translation_scene(16), 16, cell)
    s.alpha[: s.fv.n_own] = _band_fraction(s.fv, 0.0)  # exact, not sub-sampled
    s.fv.halo.update(s.alpha)
    t_end = 0.3
    _run(s, t_end)
    exact = _band_fraction(s.fv, V * t_end)
    err = COMM.allreduce(float(np.abs(s.alpha[: s.fv.n_own] - exact).max()), op=MPI.MAX)
    assert err < 1e-8
    assert s.clip_count == 0


@pytest.mark.mpi
def test_single_vortex_32_conserves_and_stays_bounded():
    import hybrid.scenes as S

    sc = S.make("single_vortex", {"n": 32})
    s = _solver(sc, 32)
    a0 = s.alpha[: s.fv.n_own].copy()
    v0 = s.volume()
    _run(s, sc.time.t_end)
    e1 = _e1(s, a0)
    assert abs(s.volume() - v0) / v0 <= 1e-12
    lo = COMM.allreduce(float(s.alpha[: s.fv.n_own].min()), op=MPI.MIN)
    hi = COMM.allreduce(float(s.alpha[: s.fv.n_own].max()), op=MPI.MAX)
    assert lo >= -1e-10 and hi <= 1 + 1e-10
    assert s.clip_count == 0
    # measured 0.0529 serially (see the test below and docs/method/vof.md)
    assert 0.045 < e1 < 0.060


@pytest.mark.mpi
def test_single_vortex_steps_match_serial():
    """Bitwise the serial run over 40 steps.

    Every sum over a cell's neighbours (vertex rings, swept-region candidates, LVIRA
    stencils) runs in centroid order, the same on any partition. Before that, 2 ranks
    differed from serial by 1.2e-8 from step 13 on (LVIRA's minimiser ends anywhere in
    the flat misfit valley of a sliver cell, so round-off moved it). Later in the period
    the runs still part (measured: bitwise to step 50, 1.3e-8 at 100, O(1) in single
    cells of the thin filament at 150): see docs/method/vof.md.
    """
    import hybrid.scenes as S

    sc = S.make("single_vortex", {"n": 32})
    par, ser = _solver(sc, 32), _solver(sc, 32, comm=MPI.COMM_SELF)
    dt = ser.stable_dt()
    for _ in range(40):
        par.advance(dt)
        ser.advance(dt)

    def fields(s):
        n = s.fv.n_own
        return np.column_stack([s.fv.cx[:n], s.fv.cy[:n], s.alpha[:n]])

    a = np.concatenate(COMM.allgather(fields(par)))
    b = fields(ser)
    key = lambda v: np.lexsort((np.round(v[:, 0], 9), np.round(v[:, 1], 9)))
    np.testing.assert_array_equal(a[key(a)], b[key(b)])
    assert par.volume() == pytest.approx(ser.volume(), rel=1e-13)


def test_single_vortex_64_quads_error_and_order():
    import hybrid.scenes as S

    errs = {}
    for n in (32, 64):
        sc = S.make("single_vortex", {"n": n})
        s = _solver(sc, n, comm=MPI.COMM_SELF)
        a0 = s.alpha[: s.fv.n_own].copy()
        _run(s, sc.time.t_end)
        errs[n] = _e1(s, a0)
    # issue target (isoAdvector's figure) 8.8e-3 at 64x64; measured 6.78e-3
    assert errs[64] <= 8.8e-3
    assert np.log2(errs[32] / errs[64]) > 2.5


@pytest.mark.slow
def test_single_vortex_128_and_256_quads():
    import hybrid.scenes as S

    errs = {}
    for n in (64, 128, 256):
        sc = S.make("single_vortex", {"n": n})
        s = _solver(sc, n, comm=MPI.COMM_SELF)
        a0 = s.alpha[: s.fv.n_own].copy()
        _run(s, sc.time.t_end)
        errs[n] = _e1(s, a0)
        # bounding residuals are clipped only below 1e-6 per cell (29 cells at 256^2,
        # 8.5e-16 of volume, in the measured run): negligible against E1
        assert abs(s.clip_volume) < 1e-12
    assert errs[128] <= 1.5e-3  # issue target; measured 8.5e-4
    assert np.log2(errs[64] / errs[128]) > 2.0
    assert errs[256] < errs[128] / 2.5


@pytest.mark.slow
def test_single_vortex_triangles_16000_cells():
    import hybrid.scenes as S

    n = 90  # 2 * 90^2 = 16,200 triangles
    sc = S.make("single_vortex", {"n": n, "cell": "tri"})
    s = _solver(sc, n, "tri", comm=MPI.COMM_SELF)
    a0 = s.alpha[: s.fv.n_own].copy()
    _run(s, sc.time.t_end)
    assert _e1(s, a0) <= 3.4e-3


@pytest.mark.slow
def test_zalesak_error_falls_with_resolution():
    import hybrid.scenes as S

    errs = []
    for n in (32, 64, 128):
        sc = S.make("zalesak", {"n": n})
        s = _solver(sc, n, comm=MPI.COMM_SELF)
        a0 = s.alpha[: s.fv.n_own].copy()
        v0 = s.volume()
        _run(s, sc.time.t_end)
        errs.append(_e1(s, a0))
        assert abs(s.volume() - v0) / v0 <= 1e-12
    assert errs[0] > errs[1] > errs[2]


def test_run_single_vortex_writes_summary_and_xdmf(tmp_path):
    """Through hybrid.run with the gmsh mesh builder: summary keys and XDMF output."""
    import json

    import hybrid.scenes as S
    from hybrid.run import run

    sc = S.make("single_vortex", {"n": 16})
    res = run(sc, out=tmp_path, comm=MPI.COMM_SELF, quiet=True)
    summ = json.loads((tmp_path / "summary.json").read_text())
    for key in ("E1", "volume_error", "alpha_min", "alpha_max", "clip_count"):
        assert key in summ
    assert summ["stable"] and summ["volume_error"] < 1e-12
    assert summ["E1"] == pytest.approx(res.summary["E1"])
    xdmf = sorted((tmp_path / "fields").glob("*.xdmf"))
    assert xdmf and "alpha" in xdmf[-1].read_text()
    # the DG-0 values are written in dolfinx's cell order: the first moment of alpha
    # from the file's own topology and geometry is the solver's (a wrong dof map fails)
    import h5py

    with h5py.File(xdmf[-1].with_suffix(".h5"), "r") as h5:
        top = h5["/Mesh/mesh/topology"][()]
        geo = h5["/Mesh/mesh/geometry"][()]
        alpha = np.ravel(list(h5["/Function/alpha"].values())[-1][()])
    poly = geo[top]  # XDMF quadrilaterals are in perimeter (VTK) order
    x, y = poly[..., 0], poly[..., 1]
    area = 0.5 * np.abs(np.sum(x * np.roll(y, -1, 1) - np.roll(x, -1, 1) * y, axis=1))
    xc = poly.mean(axis=1)
    sv = res.solver
    n = sv.fv.n_own
    mom = np.sum((sv.alpha[:n] * sv.fv.vol[:n])[:, None]
                 * np.column_stack([sv.fv.cx[:n], sv.fv.cy[:n]]), axis=0)
    np.testing.assert_allclose(np.sum((alpha * area)[:, None] * xc, axis=0), mom, rtol=1e-12)

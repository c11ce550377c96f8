"""Polygon clipping, PLIC plane constants and normals: fast kernels against slow
references, and exactness for straight lines."""

import numpy as np
import pytest
from mpi4py import MPI

import vof_reference as vref
from hybrid.vof_fem import plic
from hybrid.vof_fem.polygon import MAXV, clip, signed_area

RNG = np.random.default_rng(7)


def _random_convex(m):
    ang = np.sort(RNG.uniform(0, 2 * np.pi, m))
    r = RNG.uniform(0.5, 1.5)
    return np.column_stack([r * np.cos(ang), r * np.sin(ang)]) + RNG.normal(size=2)


def test_clip_matches_reference():
    qx, qy = np.empty(MAXV), np.empty(MAXV)
    for _ in range(200):
        poly = _random_convex(RNG.integers(3, 6))
        n = RNG.normal(size=2)
        s = float(n @ poly.mean(axis=0)) + RNG.normal() * 0.5
        k = clip(poly[:, 0].copy(), poly[:, 1].copy(), len(poly), n[0], n[1], s, qx, qy)
        ref = vref.clip_reference(poly, n, s)
        assert k == len(ref)
        if k:
            np.testing.assert_allclose(np.column_stack([qx[:k], qy[:k]]), ref, atol=1e-14)
            assert abs(signed_area(qx, qy, k) - vref.area_reference(ref)) < 1e-14


def test_clip_signed_area_of_self_intersecting_polygon():
    """A bow-tie's two lobes have opposite orientation; clipping keeps the signs."""
    bow = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]])
    qx, qy = np.empty(MAXV), np.empty(MAXV)
    left = clip(bow[:, 0].copy(), bow[:, 1].copy(), 4, 1.0, 0.0, 0.5, qx, qy)
    a_left = signed_area(qx, qy, left)
    right = clip(bow[:, 0].copy(), bow[:, 1].copy(), 4, -1.0, 0.0, -0.5, qx, qy)
    a_right = signed_area(qx, qy, right)
    assert a_left == pytest.approx(0.25, abs=1e-15)
    assert a_right == pytest.approx(-0.25, abs=1e-15)


@pytest.mark.parametrize("m", [3, 4])
def test_plane_constant_matches_bisection_reference(m):
    for _ in range(100):
        poly = _random_convex(m)
        poly -= poly.mean(axis=0)
        n = RNG.normal(size=2)
        n /= np.linalg.norm(n)
        target = RNG.uniform(1e-6, 1 - 1e-6) * vref.area_reference(poly)
        s = plic.plane_constant(poly[:, 0].copy(), poly[:, 1].copy(), m, n[0], n[1], target)
        s_ref = vref.plane_constant_reference(poly, n, target)
        assert s == pytest.approx(s_ref, abs=1e-12)
        area = vref.area_reference(vref.clip_reference(poly, n, s))
        assert area == pytest.approx(target, rel=1e-12, abs=1e-15)


def _line_alpha(fv, n, s):
    """Exact fraction of each extended cell in ``n . x <= s``."""
    out = np.zeros(fv.n_ext)
    for c in range(fv.n_ext):
        nv = fv.nvert[c]
        poly = np.column_stack([fv.cvx[c, :nv], fv.cvy[c, :nv]])
        out[c] = vref.area_reference(vref.clip_reference(poly, n, s)) / fv.vol[c]
    return out


@pytest.mark.mpi
@pytest.mark.parametrize("cell", ["quad", "tri"])
@pytest.mark.parametrize("angle", [0.3, 1.1, 2.5, 4.0])
def test_straight_line_is_reconstructed_exactly(cell, angle):
    from vof_meshes import rectangle

    from hybrid.vof_fem.faces import build_fv_mesh
    from hybrid.vof_fem.reconstruction import Reconstruction

    mesh, tags, groups = rectangle(12, cell)
    fv = build_fv_mesh(mesh, tags, groups, {k: "wall" for k in groups}, [], MPI.COMM_WORLD)
    n = np.array([np.cos(angle), np.sin(angle)])
    s = float(n @ np.array([0.52, 0.47]))
    alpha = _line_alpha(fv, n, s)
    rec = Reconstruction(fv, "lvira", xtol=1e-10)
    p = rec(alpha)
    mixed = np.flatnonzero(p[: fv.n_own, 0] == plic.MIXED)
    assert MPI.COMM_WORLD.allreduce(len(mixed)) > 10
    # interior mixed cells (the full stencil sees the same line) recover it exactly
    for c in mixed:
        np.testing.assert_allclose(p[c, 1:3], n, atol=1e-7)
        s_abs = p[c, 3] + p[c, 1] * fv.cx[c] + p[c, 2] * fv.cy[c]
        assert s_abs == pytest.approx(s, abs=1e-8)


def test_youngs_and_lvira_cost_match_references():
    from vof_meshes import rectangle

    from hybrid.vof_fem.faces import build_fv_mesh
    from hybrid.vof_fem.reconstruction import Reconstruction

    mesh, tags, groups = rectangle(10, "tri", comm=MPI.COMM_SELF)
    fv = build_fv_mesh(mesh, tags, groups, {k: "wall" for k in groups}, [], MPI.COMM_SELF)
    x, y = fv.cx, fv.cy
    alpha = np.clip(0.5 + (0.3 - np.hypot(x - 0.5, y - 0.5)) * 10, 0, 1)
    rec = Reconstruction(fv, "youngs")
    p = rec(alpha)
    mx = fv.cvx.shape[1]
    checked = 0
    for c in np.flatnonzero(p[:, 0] == plic.MIXED)[:20]:
        nv = fv.nvert[c]
        poly = np.column_stack([fv.cvx[c, :nv], fv.cvy[c, :nv]])
        vc = [fv.vcells[fv.vptr[c * mx + j]:fv.vptr[c * mx + j + 1]] for j in range(nv)]
        np.testing.assert_allclose(p[c, 1:3], vref.youngs_reference(alpha, fv.vol, poly, vc),
                                   atol=1e-13)
        stencil = rec.scells[rec.sptr[c]:rec.sptr[c + 1]]
        for th in (0.1, 1.7, -2.2):
            fast = plic._lvira_cost(th, c, alpha, fv.vol, fv.nvert, fv.cvx, fv.cvy, fv.cx,
                                    fv.cy, rec.sptr, rec.scells, fv.cvx[c] - fv.cx[c],
                                    fv.cvy[c] - fv.cy[c], np.empty(MAXV), np.empty(MAXV),
                                    np.empty(MAXV), np.empty(MAXV))
            ref = vref.lvira_cost_reference(th, c, alpha, fv, stencil)
            assert fast == pytest.approx(ref, rel=1e-9, abs=1e-14)
        checked += 1
    assert checked == 20

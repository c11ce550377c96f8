"""PLIC plane constants, Youngs normals and the LVIRA misfit: fast kernels against
slow references."""

import numpy as np
import pytest
from mpi4py import MPI

import vof_reference as vref
from hybrid.vof_fem import plic
from hybrid.vof_fem.polygon import MAXV

RNG = np.random.default_rng(7)


def _random_convex(m):
    ang = np.sort(RNG.uniform(0, 2 * np.pi, m))
    r = RNG.uniform(0.5, 1.5)
    return np.column_stack([r * np.cos(ang), r * np.sin(ang)]) + RNG.normal(size=2)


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
            st = plic.Stencil(alpha, fv.vol, fv.nvert, fv.cvx, fv.cvy, fv.cx, fv.cy, rec.sptr,
                              rec.scells)
            work = (fv.cvx[c] - fv.cx[c], fv.cvy[c] - fv.cy[c], np.empty(MAXV), np.empty(MAXV),
                    np.empty(MAXV), np.empty(MAXV))
            fast = plic._lvira_cost(th, c, st, work)
            ref = vref.lvira_cost_reference(th, c, alpha, fv, stencil)
            assert fast == pytest.approx(ref, rel=1e-9, abs=1e-14)
        checked += 1
    assert checked == 20

"""Curvature fitted to the volume fractions: the polygon-in-circle area against a slow
reference, circles recovered exactly on quadrilaterals and triangles, serially and on
2 ranks, a film through the walls unmoved by round-off, and the capillary face
acceleration against its NumPy twin."""

import numpy as np
import pytest
from mpi4py import MPI

import vof_reference as vref
from hybrid.vof_fem import curvature as cu
from hybrid.vof_fem.polygon import clipped_area


def _area(poly, centre, r):
    return cu.disc_area(np.ascontiguousarray(poly[:, 0]), np.ascontiguousarray(poly[:, 1]),
                        len(poly), centre[0], centre[1], r)


@pytest.mark.parametrize("centre, r", [((0.3, 0.2), 0.5), ((0.5, 0.5), 0.3),
                                       ((1.4, 0.6), 1.0), ((0.55, 0.45), 0.2),
                                       ((0.5, 0.5), 2.0)])
def test_disc_area_matches_the_clipped_polygon_reference(centre, r):
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    tri = np.array([[0.1, 0.0], [1.0, 0.3], [0.4, 0.9]])
    for poly in (square, tri):
        ref = vref.disc_area_reference(poly, centre, r)
        # the reference (800-gons) is good to about 1e-8 where the circle crosses an edge
        assert _area(poly, centre, r) == pytest.approx(ref, abs=5e-8)


def test_a_nearly_flat_circle_loses_nothing_to_cancellation():
    """Radius 1e7 cells: the area is the half-plane's to the sagitta (1e-8 of the cell)."""
    sq = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]) - 0.5
    qx, qy = np.empty(8), np.empty(8)
    bx, by, be = np.empty(24), np.empty(24), np.empty(24, dtype=np.bool_)
    n = np.array([np.cos(0.4), np.sin(0.4)])
    vx, vy = np.ascontiguousarray(sq[:, 0]), np.ascontiguousarray(sq[:, 1])
    line = clipped_area(vx, vy, 4, n[0], n[1], 0.1, qx, qy)
    for kappa in (1e-7, -1e-7, 1e-5):
        a = cu.model_area(vx, vy, 4, 1.0, n[0], n[1], 0.1, kappa, 1.0, qx, qy, bx, by, be)
        assert a == pytest.approx(line, abs=2.0 * abs(kappa))


def _disc_fractions(fv, centre, r):
    out = np.zeros(fv.n_ext)
    for c in range(fv.n_ext):
        m = fv.nvert[c]
        vx, vy = np.ascontiguousarray(fv.cvx[c, :m]), np.ascontiguousarray(fv.cvy[c, :m])
        out[c] = min(1.0, abs(cu.disc_area(vx, vy, m, centre[0], centre[1], r)) / fv.vol[c])
    out[np.abs(out - 1.0) < 1e-12] = 1.0
    return out


@pytest.mark.mpi
@pytest.mark.parametrize("cell", ["quad", "tri"])
@pytest.mark.parametrize("r, kappa_sign", [(0.3, 1.0), (0.21, -1.0)])
def test_a_circle_is_recovered_exactly(cell, r, kappa_sign):
    """Exact fractions of a circle (fluid 0 inside, or outside: negative curvature): the
    fit gives 1/r in every mixed cell, to the solver tolerance, on any partition."""
    from vof_meshes import rectangle

    from hybrid.vof_fem.faces import build_fv_mesh
    from hybrid.vof_fem.reconstruction import Reconstruction

    mesh, tags, groups = rectangle(40, cell)
    fv = build_fv_mesh(mesh, tags, groups, {k: "wall" for k in groups}, [], MPI.COMM_WORLD)
    centre = (0.503, 0.488)
    alpha = _disc_fractions(fv, centre, r)
    if kappa_sign < 0:
        alpha = 1.0 - alpha
    plic = Reconstruction(fv)(alpha)
    sptr, scells = cu.vertex_stencil(fv)
    kappa = np.zeros(fv.n_ext)
    cu.fit_curvatures(alpha, fv.vol, fv.nvert, fv.cvx, fv.cvy, fv.cx, fv.cy, plic, sptr,
                      scells, fv.n_own, kappa, np.zeros((fv.n_own, 3)))
    mixed = plic[: fv.n_own, 0] == 1
    assert MPI.COMM_WORLD.allreduce(int(mixed.sum())) > 40
    np.testing.assert_allclose(kappa[: fv.n_own][mixed], kappa_sign / r, rtol=1e-8)
    assert np.all(kappa[: fv.n_own][~mixed] == 0.0)


def test_a_straight_line_has_no_curvature():
    from vof_meshes import rectangle

    from hybrid.vof_fem.faces import build_fv_mesh
    from hybrid.vof_fem.reconstruction import Reconstruction

    mesh, tags, groups = rectangle(16, "quad")
    fv = build_fv_mesh(mesh, tags, groups, {k: "wall" for k in groups}, [], MPI.COMM_WORLD)
    n = np.array([np.cos(0.7), np.sin(0.7)])
    s = float(n @ np.array([0.5, 0.47]))
    alpha = np.zeros(fv.n_ext)
    for c in range(fv.n_ext):
        poly = np.column_stack([fv.cvx[c, :fv.nvert[c]], fv.cvy[c, :fv.nvert[c]]])
        alpha[c] = vref.area_reference(vref.clip_reference(poly, n, s)) / fv.vol[c]
    plic = Reconstruction(fv)(alpha)
    sptr, scells = cu.vertex_stencil(fv)
    kappa = np.zeros(fv.n_ext)
    cu.fit_curvatures(alpha, fv.vol, fv.nvert, fv.cvx, fv.cvy, fv.cx, fv.cy, plic, sptr,
                      scells, fv.n_own, kappa, np.zeros((fv.n_own, 3)))
    assert np.max(np.abs(kappa)) * (1.0 / 16) < 1e-7


def test_a_film_crossing_the_walls_stays_flat_under_round_off():
    """A flat film 0.8 cells thick across the box, through the side walls, its fractions
    changed by 1e-14 (the round-off a pressure solve leaves): the wall cells' stencils
    have two columns, which do not determine the circle's tilt and bend, and their
    curvature stays flat (``kappa h`` below 1e-7) instead of following the round-off
    (it reached 2e-3)."""
    from vof_meshes import rectangle

    from hybrid.vof_fem.faces import build_fv_mesh
    from hybrid.vof_fem.reconstruction import Reconstruction

    mesh, tags, groups = rectangle(16, "quad")
    fv = build_fv_mesh(mesh, tags, groups, {k: "wall" for k in groups}, [], MPI.COMM_WORLD)
    h = 1.0 / 16
    lo, hi = 0.5 - 0.4 * h, 0.5 + 0.4 * h
    alpha = np.clip((np.minimum(fv.cy + h / 2, hi) - np.maximum(fv.cy - h / 2, lo)) / h,
                    0.0, 1.0)
    wall = np.abs(fv.cx[: fv.n_own] - 0.5) > 0.5 - h
    sptr, scells = cu.vertex_stencil(fv)
    rng = np.random.default_rng(3)
    for _ in range(4):
        a = alpha * (1.0 + 1e-14 * rng.standard_normal(fv.n_ext))
        plic = Reconstruction(fv)(a)
        kappa = np.zeros(fv.n_ext)
        cu.fit_curvatures(a, fv.vol, fv.nvert, fv.cvx, fv.cvy, fv.cx, fv.cy, plic, sptr,
                          scells, fv.n_own, kappa, np.zeros((fv.n_own, 3)))
        assert np.count_nonzero((plic[: fv.n_own, 0] == 1) & wall) == 4
        assert np.max(np.abs(kappa[: fv.n_own])) * h < 1e-7


def test_capillary_acceleration_matches_its_numpy_twin():
    rng = np.random.default_rng(3)
    nc, nf = 30, 60
    fo = rng.integers(0, nc, nf)
    fn = (fo + rng.integers(1, nc, nf)) % nc
    alpha = rng.choice([0.0, 1.0, 0.3, 0.8, 0.05], nc)
    mixed = (alpha > 0) & (alpha < 1)
    plic = np.zeros((nc, 4))
    plic[:, 0] = np.where(mixed, 1, np.where(alpha >= 1, 2, 0))
    kappa = np.where(mixed, rng.normal(5, 1, nc), 0.0)
    rho_f = rng.uniform(0.5, 2, nf)
    fdelta = rng.uniform(0.01, 0.02, nf)
    out = np.empty(nf)
    cu.capillary_acceleration(fo, fn, alpha, kappa, plic, rho_f, fdelta, 0.7, out)
    ref = vref.capillary_acceleration_reference(fo, fn, alpha, kappa, mixed, rho_f, fdelta,
                                                0.7)
    np.testing.assert_allclose(out, ref, rtol=1e-14, atol=1e-14)


def test_disc_area_is_exact_where_the_circle_runs_through_grid_vertices():
    """r = 10 h about a vertex passes through the vertices (6, 8) h, (10, 0) h ... and
    touches edges there: the cells' areas sum to pi r^2 and the slivers match the
    reference."""
    h = 1.0 / 40
    total = 0.0
    for i in range(8, 32):
        for j in range(8, 32):
            poly = np.array([[i * h, j * h], [(i + 1) * h, j * h], [(i + 1) * h, (j + 1) * h],
                             [i * h, (j + 1) * h]])
            a = _area(poly, (0.5, 0.5), 0.25)
            total += a
            if (i, j) in ((20, 10), (26, 12), (9, 19)):
                ref = vref.disc_area_reference(poly, (0.5, 0.5), 0.25, 3000)
                assert a == pytest.approx(ref, abs=1e-7 * h * h)
    assert total == pytest.approx(np.pi * 0.25**2, rel=1e-13)


def test_the_interface_length_of_a_circle_is_its_perimeter():
    from hybrid import vof_fem
    from hybrid.scenes import make

    for res in (40, 80):
        S = vof_fem.build(make("rising_bubble", {"resolution": res}).validate(), MPI.COMM_SELF)
        assert S.interface_length() == pytest.approx(2 * np.pi * 0.25, rel=1e-7)

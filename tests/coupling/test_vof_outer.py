"""The VoF as the outer domain: ghost states against the all-cells reconstruction."""

import numpy as np

from hybrid.vof_fem.momentum import ls_gradient


def reference_ghost_states(outer, x):
    """The reconstruction with gradients over all cells and a fresh nearest-cell query."""
    vof = outer.vof
    fv = vof.fv
    _, c = outer._tree.query(x)
    r = x - outer.centroids[c]
    g = np.zeros((fv.n_ext, 2, 2))
    ls_gradient(np.ascontiguousarray(vof.u), fv.fo, fv.fn, fv.cx, fv.cy, vof.flow.ls_minv,
                fv.n_own, g)
    gu = g[: fv.n_own].copy()
    pa = np.column_stack([vof.p, vof.alpha])
    ls_gradient(pa, fv.fo, fv.fn, fv.cx, fv.cy, vof.flow.ls_minv, fv.n_own, g)
    gpa = g[: fv.n_own].copy()
    u = vof.u[c] + np.einsum("gij,gj->gi", gu[c], r)
    p = vof.p[c] + np.einsum("gj,gj->g", gpa[c, 0], r)
    a0 = np.clip(vof.alpha[c] + np.einsum("gj,gj->g", gpa[c, 1], r), 0.0, 1.0)
    return p, u, np.column_stack([a0, 1.0 - a0])


def test_ghost_states_equal_the_all_cells_reconstruction(coupled):
    P = coupled.sph.particles
    outer = coupled.outer
    xg = P.x[coupled.ghosts]
    for x in (xg, xg, outer.centroids[::7] + 0.01):  # cached, cached, new points
        fast = outer.ghost_states(x)
        ref = reference_ghost_states(outer, x)
        for a, b in zip(fast, ref):
            assert np.array_equal(a, b)
    # the ghosts' cells are one row along each coupled boundary (2 x L/(3 dx) = 16 of
    # the 96 cells at L/24), not the whole mesh
    outer.ghost_states(xg)
    assert len(outer._ghost_cache[3].cells) == 2 * 24 // 3 < outer.vof.fv.n_own

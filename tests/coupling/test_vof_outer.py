"""The VoF as the outer domain: ghost states against the all-cells reconstruction."""

import numpy as np

from coupling.reference import reference_ghost_states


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

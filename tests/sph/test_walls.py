"""Wall particles continue the fluid lattice for ``ceil(H / dx)`` layers beyond every
non-periodic side, corners included."""

import numpy as np
import pytest

from hybrid.sph.walls import make_walls


@pytest.mark.parametrize("periodic", [(False, False), (True, False), (False, True),
                                      (True, True)])
def test_layers_beyond_the_walls(periodic):
    lo, hi, dx, H = (0.0, -1.0), (2.0, 1.0), 0.1, 0.3
    w = make_walls(lo, hi, periodic, dx, H)
    nl, nx, ny = 3, 20, 20
    ex = 0 if periodic[0] else nl
    ey = 0 if periodic[1] else nl
    assert len(w) == (nx + 2 * ex) * (ny + 2 * ey) - nx * ny
    inside = ((w[:, 0] > lo[0]) & (w[:, 0] < hi[0]) & (w[:, 1] > lo[1]) & (w[:, 1] < hi[1]))
    assert not inside.any()
    idx = (w - np.array(lo)) / dx - 0.5
    np.testing.assert_allclose(idx, np.round(idx), atol=1e-9)  # on the fluid lattice
    if len(w):
        # no layer deeper than H beyond the walls
        gap = np.maximum(np.maximum(lo[0] - w[:, 0], w[:, 0] - hi[0]),
                         np.maximum(lo[1] - w[:, 1], w[:, 1] - hi[1]))
        assert gap.max() < H and gap.min() > 0.0
    assert len(np.unique(np.round(w / dx, 6), axis=0)) == len(w)

"""Cell averages of an initial condition: pure cells exact, cut cells within the
sub-grid's resolution of the exact fraction, fractions summing to one."""

import numpy as np
import pytest

import vof_reference as vref
from hybrid.scene import Initial
from hybrid.vof_fem.initial import SUB, cell_fractions
from hybrid.vof_fem.faces import MAXNV


def _cells(n, cell):
    """Cells of an ``n x n`` grid of the unit square (ccw), as ``cvx, cvy, nvert``."""
    h = 1.0 / n
    polys = []
    for i in range(n):
        for j in range(n):
            a, b, c, d = ((i * h, j * h), ((i + 1) * h, j * h), ((i + 1) * h, (j + 1) * h),
                          (i * h, (j + 1) * h))
            polys += [[a, b, c, d]] if cell == "quad" else [[a, b, c], [a, c, d]]
    nc = len(polys)
    cvx, cvy = np.zeros((nc, MAXNV)), np.zeros((nc, MAXNV))
    nvert = np.array([len(p) for p in polys], dtype=np.int64)
    for k, p in enumerate(polys):
        cvx[k, :len(p)] = [q[0] for q in p]
        cvy[k, :len(p)] = [q[1] for q in p]
    return cvx, cvy, nvert


def _exact(cvx, cvy, nvert, nrm, s):
    out = np.zeros(len(nvert))
    for c, nv in enumerate(nvert):
        poly = np.column_stack([cvx[c, :nv], cvy[c, :nv]])
        out[c] = vref.area_reference(vref.clip_reference(poly, nrm, s)) / \
            vref.area_reference(poly)
    return out


@pytest.mark.parametrize("cell", ["quad", "tri"])
def test_half_plane_fractions(cell):
    """Water below the line n . x = s: cells off the line are exactly pure, cut cells
    (where the line leaves more than a sliver) within 1 / SUB of the exact fraction,
    and the fractions of the two fluids add up to one."""
    nrm = np.array([-0.35, 1.0]) / np.hypot(0.35, 1.0)
    s = 0.41
    initial = Initial(fluid=lambda x: np.where(x @ nrm <= s, "water", "air"),
                      velocity=lambda x: 0.0 * x)
    cvx, cvy, nvert = _cells(10, cell)
    cells = np.arange(len(nvert))
    frac = cell_fractions(initial, ["water", "air"], cvx, cvy, nvert, cells)
    exact = _exact(cvx, cvy, nvert, nrm, s)
    np.testing.assert_allclose(frac.sum(axis=1), 1.0, rtol=0, atol=1e-14)
    pure = (exact == 0.0) | (exact == 1.0)
    assert np.array_equal(frac[pure, 0], exact[pure])
    cut = (exact > 0.15) & (exact < 0.85)
    assert cut.sum() >= 5
    np.testing.assert_allclose(frac[cut, 0], exact[cut], rtol=0, atol=1.0 / SUB)
    # a listed subset is the same cells' rows
    sub = cells[::3]
    np.testing.assert_array_equal(cell_fractions(initial, ["water", "air"], cvx, cvy, nvert,
                                                 sub), frac[sub])


def test_uniform_fluid_is_one_hot():
    cvx, cvy, nvert = _cells(3, "quad")
    initial = Initial(fluid="air", velocity=lambda x: 0.0 * x)
    frac = cell_fractions(initial, ["water", "air"], cvx, cvy, nvert, np.arange(9))
    assert np.array_equal(frac, np.tile([0.0, 1.0], (9, 1)))
    one = cell_fractions(Initial(fluid=lambda x: np.full(len(x), "water", dtype=object),
                                 velocity=lambda x: 0.0 * x), ["water"], cvx, cvy, nvert,
                         np.arange(9))
    assert np.array_equal(one, np.ones((9, 1)))

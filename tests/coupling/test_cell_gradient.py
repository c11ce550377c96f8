"""Least-squares gradients on the ghosts' cells only against the VoF's full operator,
and the linear reconstruction kernel against the NumPy formula."""

import numpy as np

from hybrid.coupling.cell_gradient import CellSubset, linear_states, ls_gradient_cells
from hybrid.vof_fem.momentum import ls_gradient


def test_subset_gradient_equals_full_operator(coupled):
    vof = coupled.outer.vof
    fv = vof.fv
    rng = np.random.default_rng(2)
    q = rng.normal(size=(fv.n_ext, 3))
    full = np.zeros((fv.n_ext, 3, 2))
    ls_gradient(q, fv.fo, fv.fn, fv.cx, fv.cy, vof.flow.ls_minv, fv.n_own, full)
    cells = rng.choice(fv.n_own, 37, replace=True)
    sub = CellSubset(cells, fv.fo, fv.fn, fv.n_ext)
    out = np.zeros((len(sub.cells), 3, 2))
    ls_gradient_cells(q, fv.fo, fv.fn, fv.cx, fv.cy, vof.flow.ls_minv, sub.cells, sub.faces,
                      sub.slot, out)
    assert len(sub.cells) < 37 or len(np.unique(cells)) == 37
    assert np.array_equal(out, full[sub.cells])
    assert np.array_equal(out[sub.where(cells)], full[cells])
    assert np.abs(out).max() > 0


def test_linear_states_kernel_equals_numpy_formula(coupled):
    """The fused kernel against the two gradient calls and the einsum formula, on a
    random field (NaN alpha kept as np.clip keeps it)."""
    vof = coupled.outer.vof
    fv = vof.fv
    rng = np.random.default_rng(5)
    u = rng.normal(size=(fv.n_ext, 2))
    p = rng.normal(size=fv.n_ext)
    a = rng.uniform(-0.2, 1.2, size=fv.n_ext)
    a[3] = np.nan
    c = np.concatenate([[3], rng.choice(fv.n_own, 40)])
    r = rng.normal(scale=0.01, size=(len(c), 2))
    sub = CellSubset(c, fv.fo, fv.fn, fv.n_ext)
    row = sub.where(c)
    gu = np.zeros((len(sub.cells), 2, 2))
    gpa = np.zeros((len(sub.cells), 2, 2))
    args = (fv.fo, fv.fn, fv.cx, fv.cy, vof.flow.ls_minv, sub.cells, sub.faces, sub.slot)
    ls_gradient_cells(u, *args, gu)
    ls_gradient_cells(np.column_stack([p, a]), *args, gpa)
    ref_u = u[c] + np.einsum("gij,gj->gi", gu[row], r)
    ref_p = p[c] + np.einsum("gj,gj->g", gpa[row, 0], r)
    ref_a = np.clip(a[c] + np.einsum("gj,gj->g", gpa[row, 1], r), 0.0, 1.0)
    out_p, out_u, out_a = np.empty(len(c)), np.empty((len(c), 2)), np.empty(len(c))
    linear_states(u, p, a, *args[:5], args[5:], c, row, r, np.zeros((len(sub.cells), 4, 2)),
                  (out_p, out_u, out_a))
    assert np.array_equal(out_u, ref_u)
    assert np.array_equal(out_p, ref_p)
    assert np.array_equal(out_a, ref_a, equal_nan=True)
    assert np.isnan(out_a[0]) and (out_a[1:] == 0).any() and (out_a[1:] == 1).any()

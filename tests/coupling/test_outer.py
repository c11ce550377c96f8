"""The outer domain's side of the coupling: per-facet data from the segments, and the
analytic outer flow's bookkeeping."""

import numpy as np

from hybrid.coupling.outer import facet_data, uniform_outer


def test_facet_data_equals_bincounts():
    rng = np.random.default_rng(2)
    S, nf, F = 240, 80, 2
    seg_facet = np.repeat(np.arange(nf), 3)[rng.permutation(S)].astype(np.int64)
    per = np.bincount(seg_facet, minlength=nf).astype(float)
    p_s, u_s = rng.normal(size=S), rng.normal(size=(S, 2))
    a_s, dm_s = rng.uniform(0, 1, (S, F)), rng.normal(size=(S, F))
    dm = np.zeros((nf, F))
    np.add.at(dm, seg_facet, dm_s)
    pf = np.bincount(seg_facet, weights=p_s, minlength=nf) / per
    uf = np.column_stack([np.bincount(seg_facet, weights=u_s[:, a], minlength=nf)
                          for a in range(2)]) / per[:, None]
    af = np.column_stack([np.bincount(seg_facet, weights=a_s[:, k], minlength=nf)
                          for k in range(F)]) / per[:, None]
    out = facet_data(seg_facet, per, p_s, u_s, a_s, dm_s, np.empty(nf),
                           np.empty((nf, 2)), np.empty((nf, F)), np.empty((nf, F)))
    for a, b in zip(out, (pf, uf, af, dm)):
        assert np.array_equal(a, b)


def test_field_outer_gives_up_what_it_is_told_at_the_step():
    outer = uniform_outer(0.0, (1.0, 0.0), (1.0,), m0=np.array([2.0]))
    outer.set_interface(np.zeros(3), np.zeros((3, 2)), np.ones((3, 1)),
                        np.array([[0.1], [0.2], [-0.05]]))
    assert np.array_equal(outer.mass(), [2.0])  # not before the step
    outer.advance(0.1)
    assert np.allclose(outer.mass(), [1.75], rtol=1e-15) and outer.t == 0.1
    assert outer.facet_alpha() is None and np.array_equal(outer.net_inflow(), [0.0])
    assert len(outer.sample().x) == 0 and outer.counts() == {"n_cells": 0}

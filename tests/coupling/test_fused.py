"""Fused passes of the coupled stepper against the NumPy code they replace, bit for bit."""

import numpy as np

from hybrid.coupling import fused
from hybrid.eos import density, pressure
from hybrid.sph.state import eos_pass_kind

RHO0 = np.array([1.0, 2.0])
C = np.array([10.0, 14.0])
GAMMA = np.array([7.0, 7.15])
PB = 0.3


def test_ghost_fluid_density_equals_argmax_and_eos():
    rng = np.random.default_rng(0)
    G = 500
    a0 = rng.uniform(0, 1, G)
    a0[:4] = [0.5, 0.0, 1.0, np.nan]
    alpha = np.column_stack([a0, 1.0 - a0])
    alpha[4, 1] = np.nan
    p = PB + 0.5 * rng.normal(size=G)
    fl, rho = fused.ghost_fluid_density(p, alpha, RHO0, C, GAMMA, PB, np.empty(G, np.int32),
                                        np.empty(G))
    fl_ref = np.argmax(alpha, axis=1).astype(np.int32)  # the stepper's _ghost_fluid
    rho_ref = np.asarray(density(p, RHO0[fl_ref], C[fl_ref], GAMMA[fl_ref], PB), float)
    assert np.array_equal(fl, fl_ref) and fl[0] == 0 and fl[4] == 1
    assert np.array_equal(rho, rho_ref)
    # one fluid
    fl1, rho1 = fused.ghost_fluid_density(p, np.ones((G, 1)), RHO0[:1], C[:1], GAMMA[:1], PB,
                                          np.empty(G, np.int32), np.empty(G))
    assert not fl1.any() and np.array_equal(rho1, density(p, RHO0[0], C[0], GAMMA[0], PB))


def test_refresh_fluid_rows_equals_the_full_eos_pass():
    rng = np.random.default_rng(1)
    n, first = 400, 370
    fluid = rng.integers(0, 2, n).astype(np.int32)
    kind = rng.integers(0, 3, n).astype(np.int32)
    rho = RHO0[fluid] * (1 + 0.01 * rng.normal(size=n))
    m = rng.uniform(0.5, 1.5, n)
    p = pressure(rho, RHO0[fluid], C[fluid], GAMMA[fluid], PB)  # the SPH's final EOS
    p[first:] = np.nan  # appended rows: no pressure yet
    V = np.full(n, np.nan)
    p_ref, V_ref = p.copy(), V.copy()
    eos_pass_kind(n, 0, rho, m, p_ref, V_ref, fluid, kind, RHO0, C, GAMMA, PB)
    fused.refresh_fluid_rows(n, first, 0, rho, m, p, V, fluid, kind, RHO0, C, GAMMA, PB)
    assert np.array_equal(p, p_ref, equal_nan=True) and np.array_equal(V, V_ref, equal_nan=True)
    assert np.isfinite(p[first:][kind[first:] == 0]).all()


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
    out = fused.facet_data(seg_facet, per, p_s, u_s, a_s, dm_s, np.empty(nf),
                           np.empty((nf, 2)), np.empty((nf, F)), np.empty((nf, F)))
    for a, b in zip(out, (pf, uf, af, dm)):
        assert np.array_equal(a, b)


def test_segment_densities_equal_column_stack_of_eos():
    rng = np.random.default_rng(7)
    S = 300
    p_s = PB + 0.5 * rng.normal(size=S)
    for F in (1, 2):
        ref = np.column_stack([density(p_s, RHO0[k], C[k], GAMMA[k], PB) for k in range(F)])
        out = fused.segment_densities(p_s, RHO0[:F], C[:F], GAMMA[:F], PB, np.empty((S, F)))
        assert np.array_equal(out, ref)
    # a strided column (the stepper's p_s is a column of the Shepard output)
    cols = rng.normal(size=(S, 5))
    cols[:, 0] = p_s
    out = fused.segment_densities(cols[:, 0], RHO0, C, GAMMA, PB, np.empty((S, 2)))
    assert np.array_equal(out, np.column_stack([density(p_s, RHO0[k], C[k], GAMMA[k], PB)
                                                for k in range(2)]))


def test_set_ghost_rows_equals_fancy_assignment():
    rng = np.random.default_rng(8)
    N, G = 900, 120
    u, fluid = rng.normal(size=(N, 2)), rng.integers(0, 2, N).astype(np.int32)
    rho, m = rng.uniform(1, 2, N), rng.uniform(1, 2, N)
    rows = np.arange(10, 10 + G // 2)
    gi = rng.choice(G, len(rows), replace=False)
    u_g, fl_g = rng.normal(size=(G, 2)), rng.integers(0, 2, G).astype(np.int32)
    rho_g = rng.uniform(1, 2, G)
    area = 0.013
    ref = [a.copy() for a in (u, fluid, rho, m)]
    ref[0][rows] = u_g[gi]
    ref[1][rows] = fl_g[gi]
    ref[2][rows] = rho_g[gi]
    ref[3][rows] = ref[2][rows] * area
    fused.set_ghost_rows(rows, gi, u_g, fl_g, rho_g, area, u, fluid, rho, m)
    for a, b in zip((u, fluid, rho, m), ref):
        assert np.array_equal(a, b)

"""Surface tension across the coupled boundary: the ghosts' phase pressures and the
VoF's boundary capillary force against NumPy references, and the static droplet that
straddles the coupled boundary (``static_droplet``, ``mode="coupled"``)."""

import numpy as np
import pytest

from hybrid.vof_fem.curvature import boundary_capillary_acceleration
from hybrid.vof_fem.plic import MIXED
from coupling.reference import reference_ghost_states


@pytest.fixture(scope="module")
def droplet():
    """The coupled droplet at D = 20 dx (L/48, cells of 3 dx) after two steps."""
    from hybrid.run import build_solver
    from hybrid.scenes import make

    st = build_solver(make("static_droplet", {"mode": "coupled", "resolution": 20}).validate())
    for _ in range(2):
        st.advance(st.stable_dt())
    return st


def test_the_ghosts_take_their_own_phase_s_pressure(droplet):
    outer = droplet.outer
    x = droplet.sph.particles.x[droplet.ghosts]
    fast = outer.ghost_states(x)
    ref = reference_ghost_states(outer, x)
    for a, b in zip(fast, ref):
        assert np.abs(a - b).max() <= 1e-12 * max(1.0, np.abs(b).max())
    # the jump is where the ghosts are: liquid ghosts near the Laplace pressure 5, gas near 0
    p, _, a = fast
    liquid = a[:, 0] >= 0.5
    assert liquid.any() and (~liquid).any()
    assert np.median(p[liquid]) == pytest.approx(5.0, abs=0.25)
    assert np.median(p[~liquid]) == pytest.approx(0.0, abs=0.25)


def test_the_boundary_capillary_force_matches_its_formula(droplet):
    """``bgn_b + sigma kappa_c (alpha_b - alpha_c) / (rho_c delta_b)`` on coupled faces
    of mixed cells, ``bgn_b`` elsewhere; random prescribed fractions."""
    flow = droplet.outer.vof.flow
    fv, bd = flow.fv, flow.bd
    nb = len(fv.bc)
    rng = np.random.default_rng(5)
    alpha_b = rng.random(nb)
    bgn = rng.normal(size=nb)
    out = np.empty(nb)
    boundary_capillary_acceleration(fv.bc, flow._bcoupled, alpha_b, flow.S.alpha, flow.kappa,
                                    flow._plic, flow.rho, fv.bdelta, flow.sigma, bgn, out)
    c = fv.bc
    mixed = flow._bcoupled & (flow._plic[c, 0] == MIXED)
    ref = bgn + np.where(mixed, flow.sigma * flow.kappa[c] * (alpha_b - flow.S.alpha[c])
                         / (flow.rho[c] * fv.bdelta), 0.0)
    assert mixed.sum() >= 2  # the two crossing points' cells
    assert np.abs(out - ref).max() <= 1e-12 * np.abs(ref).max()
    # only the coupled group's faces
    coupled = np.zeros(nb, dtype=bool)
    coupled[bd.group_faces["coupled"]] = True
    assert np.array_equal(flow._bcoupled, coupled)


def test_the_coupled_droplet_holds_laplace_s_jump(tmp_path):
    """D = 20 dx to t = 0.1, density ratio 1. Measured (docs/method/coupling.md): jump
    error 4.1 % at the end, 7.5 % at most, capillary number 7.8e-3 at most, mass drift
    2.5e-16; without the boundary's capillary force 15.3 % at the end. The bounds are
    about twice the measured values."""
    import csv

    from hybrid.run import run
    from hybrid.scenes import make

    res = run(make("static_droplet", {"mode": "coupled", "resolution": 20, "t_end": 0.1,
                                      "series_dt": 0.01}), out=tmp_path, quiet=True)
    s = res.summary
    assert s["stable"]
    assert s["dp_error"] <= 0.1
    rows = list(csv.DictReader(open(tmp_path / "series.csv")))
    assert max(float(r["dp_error"]) for r in rows) <= 0.16
    assert s["ca_max"] <= 0.015
    assert max(abs(v) for v in s["mass_drift"].values()) <= 1e-12

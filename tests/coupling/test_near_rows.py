"""The rows near the coupled interface kept between steps (``hybrid.coupling.near_rows``):
the set holds every row the interface kernels read, is built afresh when rows move or
change, and a coupled run that uses it equals the run over all rows bit for bit."""

import numpy as np
import pytest

from coupling.layouts import DX, interface, oblique_channel
from hybrid.coupling.cells import periodic_images
from hybrid.coupling.near_rows import NearRows, moved_beyond
from hybrid.sph.particles import FLUID, Particles

PERIOD = np.array([1.0, 0.0])
RADIUS = 3 * DX


def cloud(seed, n=600):
    rng = np.random.default_rng(seed)
    P = Particles(n + 20)
    P.append(rng.uniform(0.0, 1.0, (n, 2)), np.zeros((n, 2)), np.ones(n), np.ones(n),
             np.zeros(n, np.int32), FLUID)
    return P


def within(x, r, radius):
    """Rows of ``x`` within ``radius`` of a point of ``r`` (brute force)."""
    d = np.linalg.norm(x[:, None, :] - r[None, :, :], axis=2).min(axis=1)
    return set(np.flatnonzero(d < radius))


def test_moved_beyond_matches_numpy_with_minimum_images():
    rng = np.random.default_rng(1)
    xb = rng.uniform(0, 1, (300, 2))
    x = xb + rng.normal(0, 0.01, (300, 2))
    x0 = xb + rng.normal(0, 0.01, (300, 2))
    x[:5, 0] += 1.0  # across the periodic side: not a move
    x0[7, 1] += 0.5
    for margin in (0.005, 0.02, 0.05):
        d = x - xb
        d[:, 0] -= np.rint(d[:, 0])
        ref = np.count_nonzero((np.sum(d**2, 1) > margin**2)
                               | (np.sum((x0 - xb) ** 2, 1) > margin**2))
        assert moved_beyond(x, x0, xb, 300, PERIOD, margin**2) == ref


def test_the_set_holds_every_row_near_a_segment_and_stands_while_rows_stay():
    r = interface(False)[0]
    images = periodic_images(r, (1.0, 0.0))
    P = cloud(2)
    near = NearRows(images, RADIUS, DX)
    x_old = P.x[: P.n] - 0.2 * DX
    rows = near.get(P, P.n, x_old, PERIOD)
    assert near.builds == 1
    assert within(P.x[: P.n], images, RADIUS) <= set(rows)
    assert within(x_old, images, RADIUS) <= set(rows)
    # exactly the rows within radius + margin at the build
    assert set(rows) == within(P.x[: P.n], images, RADIUS + DX)
    rng = np.random.default_rng(3)
    for _ in range(5):  # small moves: the same set, and it still holds every near row
        x_old = P.x[: P.n].copy()
        P.x[: P.n] += rng.uniform(-0.12, 0.12, (P.n, 2)) * DX
        got = near.get(P, P.n, x_old, PERIOD)
        assert got is rows and near.builds == 1
        assert within(P.x[: P.n], images, RADIUS) <= set(got)
    P.x[3, 0] += 1.0  # across the periodic side
    assert near.get(P, P.n, P.x[: P.n], PERIOD) is rows and near.builds == 1


@pytest.mark.parametrize("change", ["move", "append", "remove"])
def test_the_set_is_built_afresh_when_rows_move_or_change(change):
    r = interface(False)[0]
    images = periodic_images(r, (1.0, 0.0))
    P = cloud(4)
    near = NearRows(images, RADIUS, DX)
    near.get(P, P.n, P.x[: P.n], PERIOD)
    if change == "move":
        P.x[10] += 1.5 * DX
    elif change == "append":
        P.append(np.array([[0.5, 0.26]]), np.zeros((1, 2)), np.ones(1), np.ones(1),
                 np.zeros(1, np.int32), FLUID)
    else:
        from hybrid.coupling.particle_count import compact

        remove = np.zeros(P.n, bool)
        remove[int(near.rows[0])] = True
        compact(P, remove)
    rows = near.get(P, P.n, P.x[: P.n], PERIOD)
    assert near.builds == 2
    assert set(rows) == within(P.x[: P.n], images, RADIUS + DX)


def test_a_row_that_moved_more_than_the_margin_within_the_step_takes_all_rows():
    P = cloud(5)
    near = NearRows(periodic_images(interface(False)[0], (1.0, 0.0)), RADIUS, DX)
    x_old = P.x[: P.n].copy()
    x_old[0, 1] += 2 * DX
    assert near.get(P, P.n, x_old, PERIOD) is None


def test_a_margin_that_is_not_positive_is_refused():
    with pytest.raises(ValueError, match="margin"):
        NearRows(np.zeros((1, 2)), RADIUS, 0.0)


class _AllRows:
    """A near set that never stands: the stepper reads all rows."""

    builds = 0

    def get(self, *args):
        return None


def _particles(st):
    P = st.sph.particles
    n = P.n
    return np.column_stack([P.gid[:n], P.kind[:n], P.fluid[:n], P.x[:n], P.u[:n], P.rho[:n],
                            P.m[:n], P.p[:n]])


def test_the_channel_with_the_near_set_equals_all_rows_bit_for_bit():
    """Creation, removal, merging and the periodic wrap: the same particles at every step."""
    near, every = oblique_channel(None, 20, (0.3, 0.5)), oblique_channel(None, 20, (0.3, 0.5))
    every.layout.near = _AllRows()
    for step in range(300):
        dt = every.stable_dt()
        near.advance(dt)
        every.advance(dt)
        assert np.array_equal(_particles(near), _particles(every)), step
    assert near.stats == pytest.approx(every.stats)
    assert np.array_equal(near.exchange.pending, every.exchange.pending)
    assert near.stats["created"] > 40 and near.stats["removed"] > 40
    # built afresh after the steps that changed rows, kept over the others
    assert 1 < near.layout.near.builds < 300


def test_multirate_kh_with_the_near_set_equals_all_rows_bit_for_bit():
    from hybrid.run import build_solver
    from hybrid.scenes import make

    scene = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 24})
    near, every = build_solver(scene), build_solver(scene)
    every.layout.near = _AllRows()
    for _ in range(4):
        dt = every.stable_dt()
        assert near.stable_dt() == dt
        near.advance(dt)
        every.advance(dt)
        assert np.array_equal(_particles(near), _particles(every))
        assert np.array_equal(near.outer.vof.alpha, every.outer.vof.alpha)
    assert near.layout.near.builds < near.sph_steps

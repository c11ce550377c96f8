"""Cell-linked / Verlet lists against brute force, periodic and walled."""

import numpy as np
import pytest

from hybrid.sph.neighbours import NeighbourList
from hybrid.sph.particles import DEACTIVATED, FLUID
import reference as ref


@pytest.mark.parametrize("periodic", [(True, True), (True, False), (False, False)])
def test_verlet_list_equals_brute_force(periodic):
    rng = np.random.default_rng(0)
    n = 700
    lo, hi = np.array([0.0, -1.0]), np.array([1.0, 1.0])
    x = lo + rng.uniform(0, 1, (n, 2)) * (hi - lo)
    kind = np.full(n, FLUID, np.int32)
    kind[::17] = DEACTIVATED
    H = 0.09
    nl = NeighbourList(lo, hi, periodic, H)
    nl.build(x, kind, n)
    box = tuple(nl.box)
    _, r = ref.pair_geometry(x, box)
    for i in range(n):
        got = set(nl.neighbours(i).tolist())
        assert len(got) == len(nl.neighbours(i))
        if kind[i] == DEACTIVATED:
            assert not got
            continue
        want = set(np.flatnonzero((r[i] < nl.radius) & (kind != DEACTIVATED)).tolist()) - {i}
        assert got == want


def test_rebuild_only_after_half_skin():
    rng = np.random.default_rng(1)
    n = 300
    x = rng.uniform(0, 1, (n, 2))
    kind = np.zeros(n, np.int32)
    nl = NeighbourList((0, 0), (1, 1), (True, True), 0.1)
    assert nl.update(x, kind, n)
    x[5, 0] += 0.4 * nl.skin
    assert not nl.update(x, kind, n)
    x[5, 0] += 0.2 * nl.skin
    assert nl.update(x, kind, n)


def test_short_periodic_axis_rejected():
    from hybrid.errors import ConfigError

    with pytest.raises(ConfigError, match="periodic axis"):
        NeighbourList((0, 0), (0.2, 1.0), (True, True), 0.1)


def test_visit_order_gives_the_rows_of_the_unpermuted_particles():
    """Particles stored in a shuffled order and binned in their original order (as the
    distributed solver bins in global-id order) get the original rows, entry by entry;
    ``rows`` limits the rows built, not the candidates."""
    rng = np.random.default_rng(11)
    n = 600
    x = rng.uniform(0, 1, (n, 2))
    kind = np.full(n, FLUID, dtype=np.int32)
    a = NeighbourList((0, 0), (1, 1), (True, True), 0.12)
    a.build(x, kind, n)
    perm = rng.permutation(n)  # stored row k holds original particle perm[k]
    b = NeighbourList((0, 0), (1, 1), (True, True), 0.12)
    b.build(x[perm], kind[perm], n, rows=n - 50, visit=np.argsort(perm))
    for k in range(n - 50):
        assert np.array_equal(perm[b.neighbours(k)], a.neighbours(perm[k]))
    c = NeighbourList((0, 0), (1, 1), (True, True), 0.12)
    c.build(x, kind, n, visit=np.arange(n))
    for i in range(n):
        assert np.array_equal(c.neighbours(i), a.neighbours(i))

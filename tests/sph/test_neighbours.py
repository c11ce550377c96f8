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

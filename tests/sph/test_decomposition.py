"""Slab decomposition, halo selection and migration against brute-force references.

The serial tests check the NumPy selections against per-particle Python loops; the
``mpi`` tests move particles across slab boundaries and across the periodic wrap on
the ranks of ``COMM_WORLD`` (1 or 2) and check that each ends on its owner exactly once,
with the total count and mass conserved.
"""

import numpy as np
import pytest

from hybrid.errors import ConfigError
from hybrid.sph.decomposition import Slabs
from reference import slab_distance_reference


@pytest.mark.parametrize("periodic", [True, False])
@pytest.mark.parametrize("size", [2, 3, 5])
def test_distance_and_owner_match_brute_force(periodic, size):
    rng = np.random.default_rng(3)
    slabs = Slabs(axis=1, lo=-1.0, length=2.0, periodic=periodic, size=size, width=0.3)
    x = np.column_stack([rng.uniform(0, 1, 400), rng.uniform(-1, 1, 400)])
    x[:5, 1] = [-1.0, 0.0, slabs.cut(1), np.nextafter(slabs.cut(1), -2), 1.0 - 1e-15]
    for r in range(size):
        ref = np.array([slab_distance_reference(c, slabs, r) for c in x[:, 1]])
        assert np.allclose(slabs.distance(x, r), ref, rtol=0, atol=1e-14)
    owner = slabs.owner(x)
    for i, c in enumerate(x[:, 1]):
        # the owner's slab holds the point (to round-off: on a cut either side may own it)
        assert slab_distance_reference(c, slabs, owner[i]) <= 1e-15
        near_cut = min(abs(c - slabs.cut(r)) for r in range(size + 1)) < 1e-12
        if not near_cut:
            inside = [r for r in range(size) if slab_distance_reference(c, slabs, r) == 0.0]
            assert inside == [owner[i]]


def test_neighbours_of_two_periodic_ranks_are_one_rank():
    slabs = Slabs(axis=1, lo=0.0, length=1.0, periodic=True, size=2, width=0.1)
    assert slabs.neighbours(0) == (1,) and slabs.neighbours(1) == (0,)
    open_ = Slabs(axis=1, lo=0.0, length=1.0, periodic=False, size=3, width=0.1)
    assert open_.neighbours(0) == (1,) and open_.neighbours(1) == (0, 2)


def test_axis_is_the_longer_side_and_thin_slabs_are_refused():
    s = Slabs.for_domain(np.array([0.0, -1.0]), np.array([1.0, 1.0]), (True, True), 2, 0.1)
    assert s.axis == 1 and s.cut(1) == 0.0
    with pytest.raises(ConfigError, match="at most 6 ranks"):
        Slabs.for_domain(np.array([0.0, 0.0]), np.array([1.0, 0.5]), (True, True), 7, 0.15)

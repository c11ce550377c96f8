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
from hybrid.sph.halo import select


def slab_distance_reference(c: float, slabs: Slabs, r: int) -> float:
    """Distance from coordinate ``c`` to slab ``r``: the smallest ``|c' - s|`` over the
    slab's points ``s`` and the periodic images ``c'`` of ``c``, sampled densely."""
    a, b = slabs.cut(r), slabs.cut(r + 1)
    if not slabs.periodic:
        if r == 0:
            a = -np.inf
        if r == slabs.size - 1:
            b = np.inf
        if a <= c < b:
            return 0.0
        return min(abs(c - a), abs(c - b))
    best = np.inf
    for image in (c - slabs.length, c, c + slabs.length):
        if a <= image < b:
            return 0.0
        best = min(best, abs(image - a), abs(image - b))
    return best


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


def test_halo_selection_matches_brute_force():
    rng = np.random.default_rng(5)
    slabs = Slabs(axis=0, lo=0.0, length=1.0, periodic=True, size=4, width=0.12)
    x = np.column_stack([rng.uniform(0, 1, 1000), rng.uniform(0, 1, 1000)])
    nbrs = np.array(slabs.neighbours(0))
    assert list(nbrs) == [1, 3]
    idx, off = select(slabs, x, 1000, nbrs)
    for k, s in enumerate(nbrs):
        a, b = slabs.cut(s), slabs.cut(s + 1)
        ref = [i for i in range(1000)
               if min(abs(((x[i, 0] - a + 0.5) % 1.0) - 0.5), abs(((x[i, 0] - b + 0.5) % 1.0)
                                                                   - 0.5)) < 0.12
               or a <= x[i, 0] < b]
        assert list(idx[off[k]:off[k + 1]]) == ref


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


# ------------------------------------------------------------------- on the ranks
def _solver(comm, n=24, periodic=(True, True)):
    from helpers import box_scene

    from hybrid.sph import build

    return build(box_scene(n=n, fluids=2, periodic=periodic), comm)


def _owned(solver, comm):
    from hybrid.sph.gather import gather_rows

    P = solver.particles
    n = P.n_own
    rows = np.column_stack([P.gid[:n], P.x[:n], P.m[:n], np.full(n, comm.rank)])
    rows = gather_rows(comm, rows, root=None)
    return rows[np.argsort(rows[:, 0], kind="stable")]


@pytest.mark.mpi
def test_particles_crossing_a_cut_and_the_wrap_end_on_their_owner_once():
    """Move every particle by a shift along the slab axis (across the cut between the
    ranks and, for those near the top, across the periodic wrap), rebuild: each particle
    is owned once, by the rank whose slab holds it, and its halo copies are exactly the
    brute-force selection."""
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    s = _solver(comm)
    P = s.particles
    before = _owned(s, comm)
    slabs = s.halo.slabs if s.halo is not None else None
    axis = slabs.axis if slabs is not None else 0
    shift = 0.09  # more than the skin: a forced rebuild migrates whatever moved
    n = P.n_own
    P.x[:n, axis] = np.mod(P.x[:n, axis] + shift, 1.0)
    s.invalidate_neighbours()
    s.refresh()
    after = _owned(s, comm)
    assert len(after) == len(before)
    assert np.array_equal(after[:, 0], before[:, 0])  # each id once
    assert np.sum(after[:, 3]) == pytest.approx(np.sum(before[:, 3]), rel=1e-15)
    if slabs is None:
        return
    # every id on the rank whose slab holds it
    assert np.array_equal(slabs.owner(after[:, 1:3]), after[:, 4].astype(int))
    crossed = slabs.owner(before[:, 1:3]) != slabs.owner(after[:, 1:3])
    assert np.count_nonzero(crossed) > 0
    wrapped = before[:, 1 + axis] + shift >= 1.0
    assert np.count_nonzero(wrapped & crossed) > 0  # from the last slab to the first
    # halo: brute force over all particles of the other ranks
    n = P.n_own
    mine = after[after[:, 4] == comm.rank]
    others = after[after[:, 4] != comm.rank]
    want = sorted(int(r[0]) for r in others
                  if slab_distance_reference(r[1 + axis], slabs, comm.rank) < slabs.width)
    assert sorted(P.gid[n:P.n].tolist()) == want
    assert len(mine) == n
    # halo copies carry the owners' values
    by_id = {int(r[0]): r for r in after}
    for k in range(n, P.n):
        r = by_id[int(P.gid[k])]
        assert P.x[k, 0] == r[1] and P.x[k, 1] == r[2] and P.m[k] == r[3]

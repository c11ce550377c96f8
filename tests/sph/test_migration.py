"""Migration on the ranks: particles moved across a cut and across the periodic wrap end
on their new owner, once, with the halo the brute-force selection."""

import numpy as np
import pytest

from reference import slab_distance_reference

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

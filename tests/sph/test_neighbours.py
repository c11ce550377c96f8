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


def _listed_equals_brute_force(nl, n, kind, stale_rows=()):
    """Every row lists exactly the live rows within H + skin of it at the reference
    positions (minimum image), each once; besides, rows may list ``stale_rows`` that are
    farther than that."""
    _, r = ref.pair_geometry(np.array(nl.xref[:n]), tuple(nl.box))
    for i in range(n):
        got = nl.neighbours(i).tolist()
        assert len(set(got)) == len(got)
        want = set(np.flatnonzero((r[i] < nl.radius) & (kind[:n] != DEACTIVATED)).tolist())
        extra = set(got) - (want - {i})
        assert want - {i} <= set(got) and extra <= set(stale_rows)
        assert all(r[i, j] >= nl.radius for j in extra)


@pytest.mark.parametrize("periodic", [(True, True), (True, False)])
def test_edit_after_removing_appending_and_moving_rows_equals_brute_force(periodic):
    """Rows removed (order kept), appended and moved by more than half the skin: the
    edited list is the brute-force list of the reference positions (the kept rows' at
    the build, the new and the moved rows' now), and the returned largest displacement
    is that of the other rows."""
    rng = np.random.default_rng(5)
    n = 800
    lo, hi = np.array([0.0, -1.0]), np.array([1.0, 1.0])
    x = lo + rng.uniform(0, 1, (n + 40, 2)) * (hi - lo)
    kind = np.full(n + 40, FLUID, np.int32)
    gid = np.arange(n, dtype=np.int64) * 3
    nl = NeighbourList(lo, hi, periodic, 0.09)
    nl.build(x, kind, n)
    x0 = x[:n].copy()
    # everyone drifts a little; rows 7 and 300 jump by the skin (a merge)
    x[:n] += rng.uniform(-0.2, 0.2, (n, 2)) * nl.skin
    x[7] += [nl.skin, 0.0]
    x[300] += [0.0, -0.8 * nl.skin]
    keep = np.ones(n, bool)
    keep[rng.choice(n, 25, replace=False)] = False
    keep[[7, 300]] = True
    k = int(keep.sum())
    gid_before = gid.copy()
    x[:k], kind[:k], gid_new = x[:n][keep], kind[:n][keep], gid[keep]
    moved_rows = np.flatnonzero(np.isin(gid_new, [21, 900]))
    x[k:k + 12] = lo + rng.uniform(0, 1, (12, 2)) * (hi - lo)  # births
    gid_new = np.concatenate([gid_new, 3 * n + np.arange(12)])
    m = k + 12
    moved2 = nl.edit(x, kind, m, gid_before, gid_new)
    assert moved2 is not None and nl.valid and nl.n == m and nl.edits == 1
    want_ref = np.concatenate([x0[keep], x[k:m]])
    want_ref[moved_rows] = x[moved_rows]
    np.testing.assert_array_equal(nl.xref[:m], want_ref)
    others = np.setdiff1d(np.arange(k), moved_rows)
    d = x[others] - want_ref[others]
    for a, L in enumerate(nl.box):
        if np.isfinite(L):
            d[:, a] -= L * np.rint(d[:, a] / L)
    assert moved2 == pytest.approx(float(np.max(np.sum(d * d, axis=1))), rel=1e-12)
    _listed_equals_brute_force(nl, m, kind)
    # ... and again: relist only the rows that passed half the skin (in place: their
    # stale entries elsewhere stay, beyond H + skin)
    x[:m] += rng.uniform(-0.1, 0.1, (m, 2)) * nl.skin
    x[3] += [0.0, 0.7 * nl.skin]
    assert nl.relist(x, kind, m) is not None and nl.edits == 2
    assert np.array_equal(nl.xref[3], x[3])
    _listed_equals_brute_force(nl, m, kind, stale_rows=[3])


def test_edit_refuses_what_it_cannot_keep():
    """Ids out of order, too many rows to list afresh, or a list that is not valid:
    None, and the list is left invalid (the caller builds)."""
    rng = np.random.default_rng(6)
    n = 300
    x = rng.uniform(0, 1, (n + 100, 2))
    kind = np.zeros(n + 100, np.int32)
    gid = np.arange(n, dtype=np.int64)
    nl = NeighbourList((0, 0), (1, 1), (True, True), 0.1)
    assert nl.edit(x, kind, n, gid, gid) is None and not nl.valid  # never built
    nl.build(x, kind, n)
    swapped = gid.copy()
    swapped[[4, 5]] = swapped[[5, 4]]
    assert nl.edit(x, kind, n, gid, swapped) is None and not nl.valid
    nl.build(x, kind, n)
    grown = np.arange(n + NeighbourList.EDIT_ROWS + 1, dtype=np.int64)
    assert nl.edit(x, kind, len(grown), gid, grown) is None and not nl.valid
    nl.build(x, kind, n)
    assert nl.edit(x, kind, n, gid, gid) == 0.0 and nl.valid  # nothing changed

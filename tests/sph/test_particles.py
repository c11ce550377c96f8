"""Particle storage: growing keeps the live rows, spare rows are deactivated, appended
particles get consecutive global ids, no append while a halo is held."""

import numpy as np
import pytest

from hybrid.sph.particles import DEACTIVATED, FLUID, GHOST, KIND_NAMES, Particles


def _append(P, k, kind=FLUID, gid=None):
    x = np.arange(2 * k, dtype=float).reshape(k, 2)
    return P.append(x, -x, np.full(k, 2.0), np.full(k, 0.5), np.ones(k, np.int32), kind,
                    gid=gid)


def test_append_grows_and_keeps_rows():
    P = Particles(3)
    assert P.capacity == 3 and np.all(P.kind == DEACTIVATED) and P.n == 0
    s = _append(P, 2)
    assert s == slice(0, 2) and P.n == P.n_own == 2
    x_before = P.x[:2].copy()
    s = _append(P, 5, kind=GHOST)
    assert s == slice(2, 7) and P.capacity >= 7 and P.n == 7
    assert np.array_equal(P.x[:2], x_before) and np.all(P.kind[2:7] == GHOST)
    assert np.all(P.kind[7:] == DEACTIVATED)  # spare rows take part in nothing
    assert np.array_equal(P.gid[:7], np.arange(7)) and P.next_gid == 7
    np.testing.assert_array_equal(P.V[:7], 0.25)  # m / rho
    assert np.array_equal(P.live("m"), np.full(7, 0.5))


def test_given_ids_move_next_gid_past_them_and_reserve_reports_reallocation():
    P = Particles(4)
    _append(P, 2, gid=np.array([10, 40]))
    assert P.next_gid == 41
    _append(P, 1)
    assert P.gid[2] == 41
    x = P.x
    assert not P.reserve(2) and P.x is x  # no smaller: nothing happens
    assert P.reserve(100) and P.x is not x and P.capacity == 100
    assert np.array_equal(P.gid[:3], [10, 40, 41])


def test_no_append_with_a_halo():
    P = Particles(4)
    _append(P, 3)
    P.n_halo = 1
    assert P.n_own == 2
    with pytest.raises(RuntimeError, match="halo"):
        _append(P, 1)


def test_every_kind_has_a_name():
    assert sorted(KIND_NAMES.values()) == ["deactivated", "fluid", "ghost", "wall"]

"""The structures of the placement kernels: compiled code reads them by name and its
writes through them reach the caller's arrays."""

import numpy as np

from hybrid.coupling.candidates import Births, Candidates, Rules, births_buffer
from hybrid.coupling.cells import candidate_grid
from hybrid.coupling.particle_count import drain


def _candidates(m):
    x = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    cand = np.array([2, 0], dtype=np.int64)
    grid = (1.0, *candidate_grid(cand, x, 1.0))
    return Candidates(cand, x, np.zeros(3, np.int64), m, np.zeros(2, np.int64), np.ones(2),
                      np.zeros(2, np.bool_), grid)


def test_births_buffer_types():
    b = births_buffer(5)
    assert isinstance(b, Births) and [len(a) for a in b] == [5, 5, 5]
    assert b.seg.dtype == b.fluid.dtype == np.int64 and b.mass.dtype == np.float64


def test_a_drain_through_candidates_changes_the_callers_arrays():
    """Candidate 0 (row 2, mass 1.0) gives 0.4 of 0.5 asked and keeps 0.6; candidate 1
    (row 0, mass 0.3) asked for 0.295 falls below m_min = 0.01: it is flagged in the
    caller's ``skip``, zeroed, and its 0.005 waits on the segment."""
    m = np.array([0.3, 7.0, 1.0])
    C = _candidates(m)
    R = Rules(np.array([0.01]), np.array([1.0]), np.array([0.1]), 1.0, 0.6, 0.5, 2.0)
    pending = np.zeros((1, 1))
    left = drain(-0.4, 0, C, R.m_min[0], pending, 0, 0)
    assert left == 0.0 and m[2] == 0.6 and not C.skip[0]
    left = drain(-0.295, 1, C, R.m_min[0], pending, 0, 0)
    assert left == 0.0 and C.skip[1] and m[0] == 0.0
    assert pending[0, 0] == np.float64(0.3) - np.float64(0.295)
    assert m[1] == 7.0  # not a candidate: untouched
    # asking more than a candidate has takes all of it; the rest is still to take
    left = drain(-1.0, 0, C, R.m_min[0], pending, 0, 0)
    assert left == np.float64(-1.0) + np.float64(0.6) and m[2] == 0.0 and C.skip[0]

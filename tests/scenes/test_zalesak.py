"""Zalesak's slotted disc: a rigid rotation about the box centre given as the curl of its
stream function, one turn by the end time, the slot cut out of the disc."""

import numpy as np
import pytest

from hybrid.scenes import zalesak as z
from flows import curl_error


def test_velocity_is_the_curl_and_a_rigid_rotation():
    assert curl_error(z.FLOW, np.random.default_rng(1)) < 1e-8
    rng = np.random.default_rng(2)
    a, b = rng.uniform(0.1, 0.9, (2, 40, 2))
    ua, ub = z.FLOW.velocity(a), z.FLOW.velocity(b)
    # rigid motion: the distance between any two points does not change
    np.testing.assert_allclose(np.einsum("id,id->i", b - a, ub - ua), 0.0, atol=1e-12)
    assert np.array_equal(z.FLOW.velocity(np.array([[0.5, 0.5]])), [[0.0, 0.0]])


def test_one_turn_by_the_end_time():
    sc = z.zalesak(n=32)
    assert sc.prescribed_flow is z.FLOW
    assert z.OMEGA * z.FLOW.G(sc.time.t_end) == pytest.approx(2 * np.pi, rel=1e-12)


def test_the_slot_is_cut_out_of_the_disc():
    x = np.array([[0.5, 0.7],                        # in the slot
                  [0.5, 0.88],                       # above the slot, in the disc
                  [0.5 + 0.03, 0.7],                 # beside the slot
                  [0.5 + 0.16, 0.75]])               # outside the disc
    assert list(z.slotted_disc(x)) == ["ambient", "disc", "disc", "ambient"]

"""The single vortex's prescribed flow: the velocity is the curl of the stream function,
``G`` integrates ``g``, and the flow reverses so that the disc comes back at ``T``."""

import numpy as np
import pytest

from flows import curl_error
from hybrid.scenes.single_vortex import DISC, FLOW, PERIOD, disc_fluid, single_vortex


def test_velocity_is_the_curl_of_the_stream_function():
    assert curl_error(FLOW, np.random.default_rng(0)) < 1e-8


def test_the_flow_reverses_and_returns():
    t = np.linspace(0.0, PERIOD, 17)
    h = 1e-6
    for s in t[1:-1]:
        assert (FLOW.G(s + h) - FLOW.G(s - h)) / (2 * h) == pytest.approx(FLOW.g(s), abs=1e-8)
    assert FLOW.G(0.0) == 0.0 and FLOW.G(PERIOD) == pytest.approx(0.0, abs=1e-14)
    assert FLOW.g(PERIOD / 2) == pytest.approx(0.0, abs=1e-15) and FLOW.g(PERIOD) == -1.0
    assert max(abs(FLOW.g(s)) for s in t) <= FLOW.g_max


def test_the_scene_declares_the_flow_and_the_disc():
    sc = single_vortex(n=32)
    assert sc.prescribed_flow is FLOW and sc.time.t_end == PERIOD
    x = np.array([DISC.center, (0.1, 0.1)])
    assert list(disc_fluid(x)) == ["disc", "ambient"]

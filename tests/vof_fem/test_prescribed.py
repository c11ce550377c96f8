"""Departure points of a prescribed flow: exact for a translation, fourth order for a
rotation."""

import numpy as np

from hybrid.scene import PrescribedFlow
from hybrid.scenes.zalesak import FLOW as ROTATION
from hybrid.vof_fem.prescribed import trace_back

TRANSLATION = PrescribedFlow(stream=lambda x: -x[..., 1] + 0.5 * x[..., 0],
                             velocity=lambda x: np.broadcast_to([1.0, 0.5], x.shape).copy(),
                             g=lambda t: 2.0 * t, G=lambda t: t * t)


def test_translation_is_traced_exactly():
    x = np.random.default_rng(0).uniform(size=(50, 2))
    back = trace_back(x, TRANSLATION, 0.5, 0.25)  # G(0.75) - G(0.5) = 0.3125
    np.testing.assert_allclose(back, x - 0.3125 * np.array([1.0, 0.5]), rtol=0, atol=1e-15)


def test_rotation_is_fourth_order():
    """Solid-body rotation about (0.5, 0.5) by -dt: RK4's error falls as dt^5 per step."""
    x = np.array([[0.5, 0.75], [0.8, 0.4]])
    errs = []
    for dt in (0.1, 0.05):
        back = trace_back(x, ROTATION, 0.0, dt)
        c, s = np.cos(-dt), np.sin(-dt)
        r = x - 0.5
        exact = 0.5 + np.column_stack([c * r[:, 0] - s * r[:, 1], s * r[:, 0] + c * r[:, 1]])
        errs.append(np.abs(back - exact).max())
    assert errs[0] < 1e-7 and errs[0] / errs[1] > 24.0

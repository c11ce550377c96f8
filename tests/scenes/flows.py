"""Checks shared by the prescribed-flow scenes."""

import numpy as np


def curl_error(flow, rng):
    """Largest difference between a flow's velocity and the curl ``(-psi_y, psi_x)`` of
    its stream function (central differences) at random points of the unit square."""
    x = rng.uniform(0.05, 0.95, (50, 2))
    h = 1e-6
    ex, ey = np.array([h, 0.0]), np.array([0.0, h])
    dpsi_dx = (flow.stream(x + ex) - flow.stream(x - ex)) / (2 * h)
    dpsi_dy = (flow.stream(x + ey) - flow.stream(x - ey)) / (2 * h)
    return np.max(np.abs(flow.velocity(x) - np.column_stack([-dpsi_dy, dpsi_dx])))

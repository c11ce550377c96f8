"""Zalesak's slotted disc in solid-body rotation, one revolution (pure VoF advection).

Disc of radius 0.15 at (0.5, 0.75) with a slot of width 0.05 and depth 0.25 from its
bottom, rotating about (0.5, 0.5) with period ``T = 2 pi`` (``omega = 1``):
``psi = omega/2 ((x - 0.5)^2 + (y - 0.5)^2)``.
"""

from __future__ import annotations

import numpy as np

from hybrid.scene import PrescribedFlow, Scene
from hybrid.scenes.registry import scene
from hybrid.scenes.single_vortex import advection_scene

OMEGA = 1.0
PERIOD = 2.0 * np.pi / OMEGA
CENTER = (0.5, 0.75)
RADIUS = 0.15
SLOT_W = 0.05
SLOT_TOP = 0.85  # the slot runs from the disc's bottom (y = 0.6) to y = 0.85


def _stream(x: np.ndarray) -> np.ndarray:
    return 0.5 * OMEGA * ((x[..., 0] - 0.5) ** 2 + (x[..., 1] - 0.5) ** 2)


def _velocity(x: np.ndarray) -> np.ndarray:
    return np.stack([-OMEGA * (x[..., 1] - 0.5), OMEGA * (x[..., 0] - 0.5)], axis=-1)


FLOW = PrescribedFlow(stream=_stream, velocity=_velocity, g=lambda t: 1.0, G=lambda t: float(t),
                      g_max=1.0)


def slotted_disc(x: np.ndarray) -> np.ndarray:
    """``disc`` in the slotted disc, ``ambient`` elsewhere."""
    x = np.asarray(x, dtype=float)
    r = np.hypot(x[:, 0] - CENTER[0], x[:, 1] - CENTER[1])
    slot = (np.abs(x[:, 0] - CENTER[0]) < 0.5 * SLOT_W) & (x[:, 1] < SLOT_TOP)
    return np.where((r < RADIUS) & ~slot, "disc", "ambient")


def _initial_velocity(x: np.ndarray) -> np.ndarray:
    return _velocity(np.asarray(x, dtype=float))


@scene("zalesak")
def zalesak(n: int = 64, cell: str = "quad", courant: float = 0.5,
            structured: bool = True) -> Scene:
    """Zalesak slotted disc, one revolution of solid-body rotation, shape error E1."""
    return advection_scene("zalesak", FLOW, slotted_disc, _initial_velocity, n, cell, courant,
                           PERIOD, {"structured": structured} if cell == "tri" else None)

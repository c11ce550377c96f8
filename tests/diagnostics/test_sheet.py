"""The sheet diagnostic: breakup length and fragments of a known liquid layout, from
particles, from cells and from both (a coupled run's sample)."""

from __future__ import annotations

import numpy as np
import pytest

from hybrid.diagnostics.sheet import breakup, liquid_raster

LO, HI = (0.0, 0.0), (2.0, 1.0)
DX = 1.0 / 60
#: the layout: a sheet attached to the inlet up to x = 0.6, a disc, and a disc that
#: crosses the periodic side y = 0 / 1
SHEET_END, HALF = 0.6, 0.05
DISCS = (((1.02, 0.47), 0.08), ((1.5, 0.02), 0.06))


def _liquid(p: np.ndarray) -> np.ndarray:
    inside = (p[:, 0] < SHEET_END) & (np.abs(p[:, 1] - 0.5) < HALF)
    for (cx, cy), r in DISCS:
        dy = (p[:, 1] - cy + 0.5) % 1.0 - 0.5  # periodic in y
        inside |= (p[:, 0] - cx) ** 2 + dy**2 < r * r
    return inside


def _particles(x0: float, x1: float) -> tuple[np.ndarray, np.ndarray]:
    gx = np.arange(x0 + 0.5 * DX, x1, DX)
    gy = np.arange(0.5 * DX, 1.0, DX)
    p = np.column_stack([a.ravel() for a in np.meshgrid(gx, gy)])
    return p, _liquid(p).astype(float)


def _cells(x0: float, x1: float, size: float) -> tuple[np.ndarray, np.ndarray]:
    """Cell centres and the fractions of liquid (8 x 8 sub-samples per cell)."""
    gx = np.arange(x0 + 0.5 * size, x1 - 1e-12, size)
    gy = np.arange(0.5 * size, 1.0, size)
    c = np.column_stack([a.ravel() for a in np.meshgrid(gx, gy)])
    s = (np.arange(8) + 0.5) / 8 - 0.5
    off = np.column_stack([a.ravel() for a in np.meshgrid(s, s)]) * size
    frac = np.mean([_liquid(c + o) for o in off], axis=0)
    return c, frac


def _sample(mode: str):
    size = 3 * DX
    if mode == "sph":
        x, chi = _particles(0.0, 2.0)
        return x, chi, np.full(len(x), DX * DX)
    if mode == "vof":
        x, chi = _cells(0.0, 2.0, size)
        return x, chi, np.full(len(x), size * size)
    xp, cp = _particles(0.25, 1.25)
    xa, ca = _cells(0.0, 0.25, size)
    xb, cb = _cells(1.25, 2.0, size)
    x = np.vstack([xp, xa, xb])
    vol = np.concatenate([np.full(len(xp), DX * DX), np.full(len(xa) + len(xb), size * size)])
    return x, np.concatenate([cp, ca, cb]), vol


@pytest.mark.parametrize("mode", ["sph", "vof", "coupled"])
def test_breakup_of_a_known_layout(mode):
    x, chi, vol = _sample(mode)
    b = breakup(liquid_raster(x, chi, vol, DX, LO, HI))
    # the sheet's end within a grid spacing (a cell where the cells are coarser)
    tol = DX if mode == "sph" else 3 * DX
    assert abs(b.length - SHEET_END) <= tol
    assert len(b.diameters) == 2, "the disc across y = 0 / 1 is one fragment"
    want = np.sort([2 * r for _, r in DISCS])
    # particles: 5 %; a disc of 2.4 cells' diameter on the cells: a quarter of a cell
    # (the raster takes each cell's fraction as a constant over the cell)
    if mode == "sph":
        np.testing.assert_allclose(np.sort(b.diameters), want, rtol=0.05)
    else:
        np.testing.assert_allclose(np.sort(b.diameters), want, rtol=0, atol=0.75 * DX)


def test_an_unbroken_sheet_reaches_the_outlet_and_nothing_is_a_fragment():
    x, _ = _particles(0.0, 2.0)
    chi = (np.abs(x[:, 1] - 0.5) < HALF).astype(float)
    b = breakup(liquid_raster(x, chi, np.full(len(x), DX * DX), DX, LO, HI))
    assert b.length == pytest.approx(2.0)
    assert b.diameters.size == 0


def test_without_periodic_y_the_crossing_disc_is_two_fragments():
    x, chi, vol = _sample("sph")
    b = breakup(liquid_raster(x, chi, vol, DX, LO, HI, periodic_y=False), periodic_y=False)
    assert len(b.diameters) == 3

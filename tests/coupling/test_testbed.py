"""The test bed of the permeable boundary: the polygonal disc's segments and a stepper
against an analytic outer flow with given segments."""

import numpy as np
import pytest

from hybrid.coupling.testbed import disc_segments, field_stepper

DX = 1.0 / 40


@pytest.mark.parametrize("nf", [8, 16, 33])
def test_disc_segments_tile_a_regular_polygon(nf):
    """Three segments per facet, dx apart along the facet; the middle one at the apothem
    ``R cos(pi / nf)``; unit normals into the disc, tangents orthogonal to them; the
    facets ``3 dx`` long, so the circumradius is ``3 dx / (2 sin(pi / nf))``."""
    c, radius, r, n_in, t, facet = disc_segments(nf, DX, centre=(0.3, 0.6))
    assert len(r) == 3 * nf and np.array_equal(facet, np.repeat(np.arange(nf), 3))
    assert radius == pytest.approx(3 * DX / (2 * np.sin(np.pi / nf)), rel=1e-15)
    np.testing.assert_allclose(np.linalg.norm(n_in, axis=1), 1.0, rtol=1e-14)
    np.testing.assert_allclose(np.einsum("sd,sd->s", n_in, t), 0.0, atol=1e-15)
    # normals into the disc: along c - r
    assert np.all(np.einsum("sd,sd->s", n_in, c - r) > 0.0)
    mids = r[1::3]
    np.testing.assert_allclose(np.linalg.norm(mids - c, axis=1), radius * np.cos(np.pi / nf),
                               rtol=1e-13)
    steps = np.linalg.norm(np.diff(r.reshape(nf, 3, 2), axis=1), axis=2)
    np.testing.assert_allclose(steps, DX, rtol=1e-12)
    # the facet's ends (a midpoint's half-dx beyond the outer segments) lie on the circle
    ends = r[0::3] - 0.5 * (r[1::3] - r[0::3])
    np.testing.assert_allclose(np.linalg.norm(ends - c, axis=1), radius, rtol=1e-13)


def test_field_stepper_puts_ghosts_in_the_band_outside_the_region():
    """A box region: the stepper's ghosts lie outside it, within ``H`` of it, on the
    lattice of the SPH particles; the fluid particles are inside."""
    from hybrid.coupling.outer import uniform_outer
    from hybrid.scene import (Box, Domain, Fluid, Initial, Regions, Resolution, Scene,
                              Time)
    from hybrid.sph.particles import FLUID, GHOST

    box = Box((0.25, 0.25), (0.75, 0.75))
    scene = Scene(name="testbed", domain=Domain((0.0, 0.0), (1.0, 1.0), (True, True)),
                  fluids=(Fluid("water", 1.0, 10.0, 7.0, 0.01),),
                  initial=Initial("water", lambda x: np.zeros((len(x), 2))),
                  regions=Regions(sph=box), resolution=Resolution(dx=DX), time=Time(t_end=1.0))
    # segments on the lower edge only, normal into the box
    xs = np.arange(0.25 + 0.5 * DX, 0.75, DX)
    r = np.column_stack([xs, np.full(len(xs), 0.25)])
    n_in = np.tile([0.0, 1.0], (len(xs), 1))
    st = field_stepper(scene, uniform_outer(0.0, (0.0, 0.0), (1.0,), m0=np.array([1.0])),
                       r, n_in, np.tile([1.0, 0.0], (len(xs), 1)))
    P = st.sph.particles
    x, kind = P.x[: P.n], P.kind[: P.n]
    H = scene.resolution.H
    g = x[kind == GHOST]
    f = x[kind == FLUID]
    assert len(g) > 0 and len(f) == (0.5 / DX) ** 2
    dist = box.signed_distance(g)
    assert np.all(dist > 0.0) and np.all(dist <= H + 1e-12)
    assert np.all(box.signed_distance(f) < 0.0)
    lattice = (g - 0.5 * DX) / DX
    np.testing.assert_allclose(lattice, np.round(lattice), atol=1e-9)

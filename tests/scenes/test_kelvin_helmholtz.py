"""The Kelvin–Helmholtz scene's initial fields."""

import numpy as np
import pytest

from hybrid.errors import ConfigError
from hybrid.scenes import make
from hybrid.scenes.kelvin_helmholtz import kh_velocity, kh_velocity_solenoidal


def test_solenoidal_initial_field_keeps_the_vorticity():
    n = 256
    h = 1.0 / n
    x = (np.arange(n) + 0.5) * h
    y = -1.0 + (np.arange(2 * n) + 0.5) * h
    X, Y = np.meshgrid(x, y, indexing="ij")
    P = np.column_stack([X.ravel(), Y.ravel()])

    def div_curl(f):
        u = f(P).reshape(n, 2 * n, 2)
        d = lambda a, ax: (np.roll(a, -1, ax) - np.roll(a, 1, ax)) / (2 * h)  # noqa: E731
        return d(u[..., 0], 0) + d(u[..., 1], 1), d(u[..., 1], 0) - d(u[..., 0], 1)

    div0, curl0 = div_curl(kh_velocity)
    div1, curl1 = div_curl(kh_velocity_solenoidal)
    assert np.abs(div0).max() > 0.04            # the seed's field is not solenoidal
    assert np.abs(div1).max() < 1e-5            # its projection is, to the FD error
    assert np.abs(curl1 - curl0).max() < 1e-5 * np.abs(curl0).max()


def test_initial_field_is_a_scene_key():
    seed = make("kelvin_helmholtz", {"mode": "sph", "resolution": 36, "initial": "seed"})
    sol = make("kelvin_helmholtz", {"mode": "sph", "resolution": 36, "initial": "solenoidal"})
    assert sol.initial.velocity is kh_velocity_solenoidal
    assert seed.hash() != sol.hash()
    with pytest.raises(ConfigError, match="initial"):
        make("kelvin_helmholtz", {"initial": "potential"})


@pytest.mark.parametrize("mode", ["vof", "coupled"])
def test_vof_cells_are_cell_over_dx_particle_spacings(mode):
    """The VoF cell is ``cell_over_dx dx`` in the mesh and in ``Resolution.cell``."""
    for k in (1, 2, 3):
        sc = make("kelvin_helmholtz", {"mode": mode, "resolution": 48, "cell_over_dx": k})
        assert sc.resolution.cell == pytest.approx(k * sc.resolution.dx, rel=1e-15)
        p = sc.regions.mesh.params
        if mode == "vof":
            assert (p["nx"], p["ny"]) == (48 // k, 96 // k)
        else:
            assert p["cell_over_dx"] == k
    # the seed's cell (3 dx) is the default, with the seed's Resolution
    seed = make("kelvin_helmholtz", {"mode": mode, "resolution": 48})
    assert seed.resolution.cell_over_h == 1.0 and seed.params["cell_over_dx"] == 3


@pytest.mark.parametrize("over", [{"cell_over_dx": 0}, {"cell_over_dx": 2.5},
                                  {"mode": "vof", "resolution": 40, "cell_over_dx": 3},
                                  {"mode": "coupled", "resolution": 36, "cell_over_dx": 2}])
def test_vof_cells_that_do_not_tile_the_box_are_refused(over):
    with pytest.raises(ConfigError, match="cell_over_dx|multiple"):
        make("kelvin_helmholtz", {"resolution": 48, **over})


def test_band_half_width_places_the_sph_band_and_the_mesh_hole():
    """The coupled band is ``y in L/2 ± w`` in the SPH region and in the mesh alike."""
    seed = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 60})
    assert (seed.regions.sph.lo[1], seed.regions.sph.hi[1]) == (0.25, 0.75)
    wide = make("kelvin_helmholtz", {"mode": "coupled", "resolution": 60,
                                     "band_half_width": 0.3})
    lo, hi = wide.regions.sph.lo[1], wide.regions.sph.hi[1]
    assert (lo, hi) == pytest.approx((0.2, 0.8), abs=1e-15)
    assert wide.regions.mesh.params["band"] == pytest.approx((0.2, 0.8), abs=1e-15)
    assert wide.hash() != seed.hash()


@pytest.mark.parametrize("over", [{"band_half_width": 0.0}, {"band_half_width": 0.5},
                                  {"band_half_width": -0.1},
                                  {"resolution": 48, "band_half_width": 0.3}])
def test_bands_that_the_cells_do_not_tile_are_refused(over):
    # 0.2 * 48 / 3 = 3.2 cells below the band: refused; 0, 0.5 and < 0 are not bands
    with pytest.raises(ConfigError, match="band_half_width"):
        make("kelvin_helmholtz", {"mode": "coupled", "resolution": 60, **over})

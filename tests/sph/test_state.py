"""The per-particle state passes: the EOS pass fills ``p`` and ``V`` of every active
particle, the check names the first bad fluid particle and why."""

import numpy as np
import pytest

from hybrid.eos import pressure
from hybrid.sph.particles import DEACTIVATED, FLUID, GHOST
from hybrid.eos import EosTable
from hybrid.sph.state import check, eos_pass, eos_pass_kind

RHO0, C, GAMMA = np.array([1.0, 2.0]), np.array([10.0, 20.0]), np.array([7.0, 7.0])


def _rows(n=6):
    rng = np.random.default_rng(0)
    rho = rng.uniform(0.9, 1.1, n) * RHO0[np.arange(n) % 2]
    return (rho, rng.uniform(0.5, 1.0, n), np.zeros(n), np.zeros(n),
            (np.arange(n) % 2).astype(np.int32))


def test_eos_pass_skips_deactivated_and_eos_pass_kind_only_its_kind():
    rho, m, p, V, fluid = _rows()
    kind = np.array([FLUID, GHOST, DEACTIVATED, FLUID, GHOST, FLUID], dtype=np.int32)
    eos_pass(6, rho, m, p, V, fluid, kind, EosTable(RHO0, C, GAMMA, 0.5))
    want = pressure(rho, RHO0[fluid], C[fluid], GAMMA[fluid], 0.5)
    act = kind != DEACTIVATED
    np.testing.assert_allclose(p[act], want[act], rtol=1e-14)
    np.testing.assert_allclose(V[act], m[act] / rho[act], rtol=1e-15)
    assert p[2] == 0.0 and V[2] == 0.0
    p2, V2 = np.zeros(6), np.zeros(6)
    eos_pass_kind(6, GHOST, rho, m, p2, V2, fluid, kind, EosTable(RHO0, C, GAMMA, 0.5))
    assert np.all((p2 != 0.0) == (kind == GHOST))


@pytest.mark.parametrize("row, field, value, code", [
    (3, "x", np.nan, 1), (1, "u", np.inf, 2), (5, "rho", np.nan, 3), (4, "rho", 0.3, 4)])
def test_check_names_the_first_bad_fluid_particle(row, field, value, code):
    n = 6
    x, u = np.zeros((n, 2)), np.zeros((n, 2))
    rho = RHO0[np.arange(n) % 2].copy()
    fluid = (np.arange(n) % 2).astype(np.int32)
    kind = np.full(n, FLUID, dtype=np.int32)
    assert check(n, kind, fluid, x, u, rho, RHO0, 0.5, 2.0) == (-1, 0)
    arrays = {"x": x, "u": u, "rho": rho}
    target = arrays[field]
    if target.ndim == 2:
        target[row, 0] = value
    else:
        target[row] = value * (RHO0[fluid[row]] if code == 4 else 1.0)
    assert check(n, kind, fluid, x, u, rho, RHO0, 0.5, 2.0) == (row, code)
    kind[row] = GHOST  # only fluid particles are checked
    assert check(n, kind, fluid, x, u, rho, RHO0, 0.5, 2.0) == (-1, 0)

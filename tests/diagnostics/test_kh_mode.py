import numpy as np
import pytest

from hybrid.diagnostics.kh_mode import growth_rate, mode_amplitude, mode_sums
from hybrid.scenes.kelvin_helmholtz import kh_velocity
from hybrid.solver import Sample


def lattice_sample(n):
    dx = 1.0 / n
    x, y = np.meshgrid((np.arange(n) + 0.5) * dx, -1 + (np.arange(2 * n) + 0.5) * dx,
                       indexing="ij")
    pts = np.column_stack([x.ravel(), y.ravel()])
    N = len(pts)
    return Sample(pts, kh_velocity(pts), np.full(N, dx * dx), np.ones((N, 1)), np.ones(N),
                  np.zeros(N))


@pytest.mark.parametrize("n", [100, 200])
def test_initial_amplitude_matches_continuous_value(n):
    # continuous value of the seed's initial condition: A * int g e dy / int e dy = 0.006464
    smp = lattice_sample(n)
    M = mode_amplitude(mode_sums(smp, 0.5, 0.0, 1.0, 1.0))
    assert M == pytest.approx(0.0064644, rel=2e-3)
    M_lo = mode_amplitude(mode_sums(smp, -0.5, -1.0, 0.0, 1.0))
    assert M_lo == pytest.approx(M, rel=1e-10)


def test_growth_rate_recovers_exponential():
    t = np.linspace(0, 2, 41)
    assert growth_rate(t, 1e-3 * np.exp(3.5 * t)) == pytest.approx(3.5, rel=1e-10)
    assert np.isnan(growth_rate(t[:2], t[:2]))


@pytest.mark.mpi
def test_kh_mode_reduction_is_rank_agnostic():
    from mpi4py import MPI

    from hybrid.diagnostics.kh_mode import KHMode
    from hybrid.scenes import make

    comm = MPI.COMM_WORLD
    full = lattice_sample(60)
    mine = np.arange(len(full.x)) % comm.size == comm.rank  # interleaved partition

    class Part:
        def sample(self):
            return Sample(*(getattr(full, k)[mine] for k in ("x", "u", "volume", "alpha",
                                                                 "rho", "p")))

    class Whole:
        def sample(self):
            return full

    scene = make("kelvin_helmholtz", {"mode": "sph"})
    par = KHMode(scene, comm).record(Part())
    ser = KHMode(scene, None).record(Whole())
    for k in ser:
        assert par[k] == pytest.approx(ser[k], rel=1e-12)


def test_inner_volume_above_the_band_edge():
    """``V_inner_above`` sums the inner fluid's volume at y >= 3L/4 and nothing else."""
    from hybrid.diagnostics.kh_mode import KHMode
    from hybrid.scenes import make

    n = 80
    full = lattice_sample(n)
    inner = np.abs(full.x[:, 1]) < 0.8           # inner fluid reaching 0.05 L above 3L/4
    alpha = np.column_stack([~inner, inner]).astype(float)
    smp = Sample(full.x, full.u, full.volume, alpha, full.rho, full.p)

    class Whole:
        def sample(self):
            return smp

    rec = KHMode(make("kelvin_helmholtz", {"mode": "sph"}), None).record(Whole())
    assert rec["V_inner_above"] == pytest.approx(0.05, rel=1e-12)

"""The solver interface: the diagnostics' sample keeps every field aligned; every solver offers
the whole protocol the run loop calls."""

import numpy as np

from hybrid.solver import Sample

FIELDS = ("x", "u", "volume", "alpha", "rho", "p")


def _sample(n, offset=0.0):
    r = np.arange(n, dtype=float) + offset
    return Sample(x=np.column_stack([r, -r]), u=np.column_stack([2 * r, r]), volume=r + 1,
                  alpha=np.column_stack([r % 2, 1 - r % 2]), rho=3 * r, p=r ** 2)


def test_take_and_concatenate_keep_rows_aligned():
    a, b = _sample(4), _sample(3, offset=10.0)
    rows = np.array([3, 0])
    t = a.take(rows)
    for k in FIELDS:
        assert np.array_equal(getattr(t, k), getattr(a, k)[rows])
    c = Sample.concatenate([a, b])
    assert len(c.x) == 7
    for k in FIELDS:
        assert np.array_equal(getattr(c, k)[:4], getattr(a, k))
        assert np.array_equal(getattr(c, k)[4:], getattr(b, k))
    assert np.array_equal(c.take(np.arange(4, 7)).p, b.p)


def test_every_solver_offers_the_whole_protocol():
    """The run loop calls every member of ``Solver`` with no probing: each solver class
    defines them all (a missing one would fail only in the run that needs it)."""
    import inspect

    from hybrid.coupling.stepper import CoupledStepper
    from hybrid.solver import Solver
    from hybrid.sph.solver import SPHSolver
    from hybrid.vof_fem.solver import VoFSolver

    members = [n for n, v in vars(Solver).items() if inspect.isfunction(v)
               and not n.startswith("_")]
    assert {"advance", "net_inflow", "on_checkpoint", "write_fields"} <= set(members)
    for cls in (SPHSolver, VoFSolver, CoupledStepper):
        missing = [n for n in members if not callable(getattr(cls, n, None))]
        assert not missing, f"{cls.__name__} lacks {missing}"


def test_sph_only_run_reports_no_inflow():
    from hybrid.run import run
    from hybrid.scenes import make

    r = run(make("taylor_green", {"nx": 20, "t_end": 0.005}), out=None, quiet=True)
    assert r.summary["mass"]["inflow"] == {name: 0.0 for name in r.summary["mass"]["final"]}

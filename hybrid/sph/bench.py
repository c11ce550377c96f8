"""``hybrid bench sph``: particle-steps per second of the SPH solver.

``bench(n_particles, steps, case)`` builds a periodic box (``case="tg"``: single-fluid
inviscid Taylor–Green; ``case="kh"``: the two-fluid viscous Kelvin–Helmholtz box of
``hybrid.scenes.kelvin_helmholtz`` in ``mode=sph``), runs two warm-up steps (JIT), then
times ``steps`` steps. The split of time is given per part of a step (neighbour
search, walls, fused rate loop, updates) and, with ``term_split``, per physics term:
the rate loop is re-timed with kernels compiled without each optional term, and the
difference is that term's cost.

``skip_bench`` shows the saving from building only what a scene needs: the same
particles run as single-fluid inviscid and as two-fluid viscous.

With a communicator of several ranks (``hybrid bench sph`` under ``mpirun``) the same
box is decomposed into slabs; the figures are global (slowest rank's wall time, all
particles) and the time split is given per rank (``comm``: halo exchanges, migration
and the per-stage reductions), with the bytes of particle data sent per step.
:mod:`hybrid.sph.scaling` runs this at 1 and 2 ranks for the strong and weak scaling.
"""

from __future__ import annotations

import dataclasses
import math
import os
import platform
import time
from typing import Any, Callable

import numpy as np


def _tg_scene(n_particles: int, two_fluid_viscous: bool = False):
    from hybrid.scene import Fluid, Initial
    from hybrid.scenes import make

    nx = max(10, int(round(math.sqrt(n_particles))))
    sc = make("taylor_green", {"nx": nx, "t_end": 1.0})
    if not two_fluid_viscous:
        f = sc.fluids[0]
        return sc.replace(fluids=(dataclasses.replace(f, mu=0.0),),
                          physics=dataclasses.replace(sc.physics, viscosity=False))
    f = sc.fluids[0]
    fl = (f, Fluid("heavy", 2.0 * f.rho0, f.c, f.gamma, 2.0 * f.mu))

    def fluid(x: np.ndarray) -> np.ndarray:
        return np.where(np.abs(x[:, 1] - 0.5) < 0.25, "heavy", f.name)

    ini = Initial(fluid=fluid, velocity=sc.initial.velocity, pressure=None)
    return sc.replace(fluids=fl, initial=ini)


def _variant_scene(n_particles: int, two_fluid: bool, viscous: bool, gravity: bool):
    """The Taylor–Green particles with each optional term switched on or off."""
    from hybrid.scene import Fluid, Initial

    sc = _tg_scene(n_particles, two_fluid_viscous=False)
    f = dataclasses.replace(sc.fluids[0], mu=0.01 if viscous else 0.0)
    changes: dict[str, Any] = {
        "physics": dataclasses.replace(sc.physics, viscosity=viscous,
                                       gravity=(0.0, -1.0) if gravity else (0.0, 0.0)),
        "fluids": (f,)}
    if two_fluid:
        changes["fluids"] = (f, Fluid("heavy", 2.0 * f.rho0, f.c, f.gamma, 2.0 * f.mu))

        def fluid(x: np.ndarray) -> np.ndarray:
            return np.where(np.abs(x[:, 1] - 0.5) < 0.25, "heavy", f.name)

        changes["initial"] = Initial(fluid=fluid, velocity=sc.initial.velocity)
    return sc.replace(**changes)


#: (label, two fluids, viscous, gravity) of ``skip_bench``'s per-term variants
VARIANTS = (("minimal", False, False, False), ("+viscous", False, True, False),
            ("+second_fluid", True, False, False), ("+gravity", False, False, True),
            ("all", True, True, True))


def _kh_scene(n_particles: int):
    from hybrid.scenes import make

    r = max(30, 3 * int(round(math.sqrt(n_particles / 2.0) / 3.0)))
    return make("kelvin_helmholtz", {"mode": "sph", "resolution": r, "t_end": 1.0})


def _kh_wide_scene(n_particles: int):
    """The KH box made two periods of the seeded mode wide: ``[0, 2L] x [-L, L]``, a
    square of ``(2L/dx)^2`` particles (``L/dx`` a multiple of 3 as in the KH scene).

    It is the weak-scaling reference of :mod:`hybrid.sph.scaling`: a square of ``M^2``
    particles on one rank has the shape and count of each rank's slab of the KH box
    ``L x 2L`` with ``2 M^2`` particles on two ranks (cut across its long axis), and the
    same flow (shear layers at ``y = +-L/2``, the same terms and lattice).
    """
    from hybrid.scene import Box, Domain, Regions
    from hybrid.scenes import make
    from hybrid.scenes.kelvin_helmholtz import L

    r = max(30, 3 * int(round(math.sqrt(n_particles) / 2.0 / 3.0)))
    sc = make("kelvin_helmholtz", {"mode": "sph", "resolution": r, "t_end": 1.0})
    return sc.replace(domain=Domain((0.0, -L), (2.0 * L, L), (True, True)),
                      regions=Regions(sph=Box((0.0, -L), (2.0 * L, L))))


def _time_steps(s: Any, steps: int, cpu: list | None = None) -> float:
    """Wall seconds of ``steps`` steps; appends the process CPU seconds to ``cpu``."""
    for k in s.timers:
        s.timers[k] = 0.0
    for k in getattr(s, "comm_split", {}):
        s.comm_split[k] = 0.0
    c0 = time.process_time()
    t0 = time.perf_counter()
    for _ in range(steps):
        s.advance(s.stable_dt())
    wall = time.perf_counter() - t0
    if cpu is not None:
        cpu.append(time.process_time() - c0)
    return wall


def _pairs_within_H(s: Any) -> float:
    P, nl = s.particles, s.nl
    n = P.n_own
    cnt = nl.end[:n] - nl.start[:n]
    i = np.repeat(np.arange(n), cnt)
    j = np.concatenate([nl.neighbours(k) for k in range(n)]).astype(np.int64)
    d = P.x[i] - P.x[j]
    for a in range(2):
        if np.isfinite(nl.box[a]):
            d[:, a] -= nl.box[a] * np.round(d[:, a] / nl.box[a])
    inside = np.einsum("ij,ij->i", d, d) < s.kernel.H**2
    fl = P.kind[:n] == 0
    return float(np.count_nonzero(inside & fl[i])) / max(int(np.count_nonzero(fl)), 1)


def _rates_args(s: Any) -> tuple:
    from hybrid.sph.state import Rates

    P, nl, it = s.particles, s.nl, s.integrator
    return (P.n, P.arrays(), nl.pairs(), s.H2, s.inv_H, s.kernel.f_scale, s.mu_f, s.diff_f,
            s.epsilon * s.kernel.h_sigma**2 / 1e-4, s.eps_rif, 1.0, s.gx, s.gy,
            Rates(it.drho, it.du, it.ds))


def _rates_time(s: Any, rates: Any, repeat: int) -> float:
    """Best of ``repeat`` calls of one rate kernel on the solver's current state."""
    args = _rates_args(s)
    rates(*args)
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        rates(*args)
        best = min(best, time.perf_counter() - t0)
    return best


def term_split(s: Any, repeat: int = 7) -> dict[str, float]:
    """Seconds per rate-loop call attributable to each optional term (ablation).

    The full kernel and each kernel compiled without one term are timed interleaved,
    best of ``repeat`` each, on the same state; a term's cost is the difference. On a
    loaded machine differences below the timing noise can come out negative.
    """
    from hybrid.sph.rates import make_rates

    terms = s.terms
    variants = {"full": s.rates}
    for name in ("viscous", "shifting", "diffusion", "tic", "multi", "gravity"):
        if getattr(terms, name):
            variants[name] = make_rates(dataclasses.replace(terms, **{name: False}),
                                        s.kernel.f)
    args = _rates_args(s)
    best = {k: math.inf for k in variants}
    for k, fn in variants.items():
        fn(*args)  # compile / warm
    for _ in range(repeat):
        for k, fn in variants.items():
            t0 = time.perf_counter()
            fn(*args)
            best[k] = min(best[k], time.perf_counter() - t0)
    out = {"rates_loop_s": best["full"]}
    for k in variants:
        if k != "full":
            out[f"{k}_s"] = best["full"] - best[k]
    return out


def bench(n_particles: int = 40000, steps: int = 50, case: str = "tg",
          term_split_on: bool = True, comm: Any = None,
          barrier: Callable[[], None] | None = None) -> dict[str, Any]:
    """Time ``steps`` steps of the ``case`` box with about ``n_particles`` particles.

    Returns ``particle_steps_per_s``, ``n_particles``, ``steps``, ``wall_s``, ``cpu_s``
    and ``particle_steps_per_cpu_s`` (process CPU time, all threads: on a machine shared
    with other jobs the wall-clock rate understates what the cores deliver),
    ``neighbour_pairs_per_particle`` (within ``H``) and ``verlet_entries_per_particle``
    (within ``H + skin``), ``threads``, ``time_split_s`` (per part of the step) and,
    with ``term_split_on``, ``term_split_s`` (per physics term of the rate loop).

    On ``comm`` of several ranks also ``ranks``, ``time_split_s`` as the maximum over
    ranks and ``time_split_per_rank_s``, ``comm_fraction`` (largest ``comm`` share of
    a rank's wall time), ``comm_split_per_rank_s`` (``comm`` as halo updates,
    reductions and rebuilds), ``halo_particles`` (summed over ranks), ``bytes_per_step``
    (particle data sent, all ranks) and ``migrated_per_step``; no term split.

    ``case``: ``"tg"``, ``"kh"`` or ``"kh_wide"`` (the KH box two periods wide, square;
    see :func:`_kh_wide_scene`). ``barrier``, if given, is called after the warm-up,
    just before the timed steps (:mod:`hybrid.sph.scaling` lines up independent
    processes with it).
    """
    import numba

    from hybrid.sph import build

    if case == "tg":
        sc = _tg_scene(n_particles)
    elif case == "kh":
        sc = _kh_scene(n_particles)
    elif case == "kh_wide":
        sc = _kh_wide_scene(n_particles)
    else:
        from hybrid.errors import ConfigError

        raise ConfigError(f"case = {case!r} is not allowed: 'tg', 'kh' or 'kh_wide'")
    distributed = comm is not None and comm.size > 1
    s = build(sc, comm if distributed else None)
    n = s.counts()["n_particles"]
    _time_steps(s, 2)  # JIT and first neighbour build
    cpu: list[float] = []
    if barrier is not None:
        barrier()
    if distributed:
        bytes0, mig0 = s.halo.bytes_sent, s.migrated
        comm.Barrier()
    wall = _time_steps(s, steps, cpu)
    if distributed:
        from mpi4py import MPI

        local_wall = wall
        wall = comm.allreduce(wall, op=MPI.MAX)
    out: dict[str, Any] = {
        "case": case,
        "scene": sc.name,
        "terms": list(s.terms.names()),
        "n_particles": n,
        "steps": steps,
        "wall_s": wall,
        "particle_steps_per_s": n * steps / wall,
        "cpu_s": cpu[0],
        "particle_steps_per_cpu_s": n * steps / cpu[0],
        "neighbour_pairs_per_particle": _pairs_within_H(s),
        "verlet_entries_per_particle": s.nl.pairs_per_particle(s.particles.n_own),
        "neighbour_builds": s.nl.builds,
        "threads": numba.get_num_threads(),
        "threading_layer": numba.threading_layer(),
        "time_split_s": {k: v for k, v in s.timers.items()},
        "load_average": list(os.getloadavg()),
        "cpus": os.cpu_count(),
        "machine": platform.processor() or platform.machine(),
    }
    if distributed:
        split = comm.allgather(dict(s.timers))
        out["ranks"] = comm.size
        out["cpu_s"] = comm.allreduce(cpu[0])
        out["particle_steps_per_cpu_s"] = n * steps / out["cpu_s"]
        out["time_split_s"] = {k: max(d[k] for d in split) for k in split[0]}
        out["time_split_per_rank_s"] = split
        out["comm_split_per_rank_s"] = comm.allgather(dict(s.comm_split))
        out["comm_fraction"] = comm.allreduce(s.timers["comm"] / local_wall, op=MPI.MAX)
        out["halo_particles"] = comm.allreduce(s.particles.n_halo)
        out["bytes_per_step"] = comm.allreduce(s.halo.bytes_sent - bytes0) / steps
        out["migrated_per_step"] = comm.allreduce(s.migrated - mig0) / steps
        out["neighbour_pairs_per_particle"] = comm.allreduce(
            _pairs_within_H(s) * s.particles.n_own) / n
        out["verlet_entries_per_particle"] = comm.allreduce(
            s.nl.pairs_per_particle(s.particles.n_own) * s.particles.n_own) / n
        return out
    out["ranks"] = 1
    if term_split_on:
        out["term_split_s"] = term_split(s)
    return out


def skip_bench(n_particles: int = 40000, steps: int = 20) -> dict[str, Any]:
    """Single-fluid inviscid vs two-fluid viscous on the same periodic particles."""
    from hybrid.sph import build

    res: dict[str, Any] = {"n_particles": None, "steps": steps,
                           "load_average": list(os.getloadavg())}
    for label, two in (("single_fluid_inviscid", False), ("two_fluid_viscous", True)):
        s = build(_tg_scene(n_particles, two_fluid_viscous=two))
        n = s.counts()["n_particles"]
        _time_steps(s, 2)
        cpu: list[float] = []
        wall = _time_steps(s, steps, cpu)
        res["n_particles"] = n
        res[label] = {"terms": list(s.terms.names()), "wall_s": wall, "cpu_s": cpu[0],
                      "us_per_particle_step": 1e6 * wall / (n * steps),
                      "cpu_us_per_particle_step": 1e6 * cpu[0] / (n * steps),
                      "particle_steps_per_s": n * steps / wall}
    a = res["single_fluid_inviscid"]["us_per_particle_step"]
    b = res["two_fluid_viscous"]["us_per_particle_step"]
    res["cost_ratio_two_fluid_viscous_over_single_inviscid"] = b / a
    ca = res["single_fluid_inviscid"]["cpu_us_per_particle_step"]
    cb = res["two_fluid_viscous"]["cpu_us_per_particle_step"]
    res["cpu_cost_ratio_two_fluid_viscous_over_single_inviscid"] = cb / ca
    res["particle_steps_per_s"] = res["single_fluid_inviscid"]["particle_steps_per_s"]
    # each optional term on its own, against the minimal set, on the same particles
    variants: dict[str, Any] = {}
    for label, two, visc, grav in VARIANTS:
        s = build(_variant_scene(n_particles, two, visc, grav))
        n = s.counts()["n_particles"]
        _time_steps(s, 2)
        cpu = []
        wall = _time_steps(s, steps, cpu)
        variants[label] = {"terms": list(s.terms.names()),
                           "us_per_particle_step": 1e6 * wall / (n * steps),
                           "cpu_us_per_particle_step": 1e6 * cpu[0] / (n * steps)}
    base = variants["minimal"]["cpu_us_per_particle_step"]
    for v in variants.values():
        v["cpu_cost_over_minimal"] = v["cpu_us_per_particle_step"] / base
    res["variants"] = variants
    return res

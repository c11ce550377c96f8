"""``hybrid bench``: dispatch to the solvers' benchmarks (each returns a flat dict)."""

from __future__ import annotations

from typing import Any


def run_bench(what: str, n: int | None = None, steps: int | None = None,
              case: str | None = None, comm: Any = None,
              band_half_width: float | None = None) -> dict[str, Any]:
    """Run benchmark ``what`` (``sph``, ``vof``, ``coupled``, ``skip`` or ``scaling``).

    ``n`` is the particle count (sph, skip, scaling), cells per side (vof) or ``L/dx``
    (coupled); None takes the benchmark's default. ``case`` picks the SPH box (``tg`` or
    ``kh``); ``comm`` distributes the SPH and coupled benchmarks over its ranks;
    ``band_half_width`` is the coupled KH run's SPH band (None: the seed's).
    """
    kwargs: dict[str, Any] = {}
    if steps is not None:
        kwargs["steps"] = steps
    if what == "sph":
        from hybrid.sph.bench import bench

        if n is not None:
            kwargs["n_particles"] = n
        if case is not None:
            kwargs["case"] = case
        if comm is not None and comm.size > 1:
            kwargs["comm"] = comm
        return bench(**kwargs)
    if what == "scaling":
        from hybrid.sph.scaling import scaling

        if n is not None:
            kwargs["n_particles"] = n
        return scaling(**kwargs)
    if what == "vof":
        from hybrid.vof_fem.bench import bench

        if n is not None:
            kwargs["n"] = n
        return bench(**kwargs)
    if what == "coupled":
        from hybrid.coupling.bench import bench as coupled_bench

        if n is not None:
            kwargs["resolution"] = n
        if band_half_width is not None:
            kwargs["band_half_width"] = band_half_width
        if comm is not None and comm.size > 1:
            kwargs["comm"] = comm
        return coupled_bench(**kwargs)
    if what == "skip":
        from hybrid.sph.bench import skip_bench

        if n is not None:
            kwargs["n_particles"] = n
        return skip_bench(**kwargs)
    raise ValueError(what)

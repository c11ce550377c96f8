"""``hybrid bench``: dispatch to the solvers' benchmarks (each returns a flat dict)."""

from __future__ import annotations

from typing import Any


def run_bench(what: str, n: int | None = None, steps: int | None = None) -> dict[str, Any]:
    """Run benchmark ``what`` (``sph``, ``vof`` or ``skip``) and return its figures.

    ``n`` is the particle count (sph) or cells per side (vof); None takes the
    benchmark's default.
    """
    kwargs: dict[str, Any] = {}
    if steps is not None:
        kwargs["steps"] = steps
    if what == "sph":
        from hybrid.sph.bench import bench

        if n is not None:
            kwargs["n_particles"] = n
        return bench(**kwargs)
    if what == "vof":
        from hybrid.vof_fem.bench import bench

        if n is not None:
            kwargs["n"] = n
        return bench(**kwargs)
    if what == "skip":
        from hybrid.sph.bench import skip_bench

        if n is not None:
            kwargs["n_particles"] = n
        return skip_bench(**kwargs)
    raise ValueError(what)

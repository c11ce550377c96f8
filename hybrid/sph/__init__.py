"""Numba SPH: the seed's ALE weakly-compressible multiphase scheme (section II.A).

``build(scene, comm=None) -> SPHSolver`` is the entry point; modules:
``particles`` (storage and kinds), ``kernels``, ``neighbours`` (cell + Verlet lists),
``continuity``, ``momentum``, ``shifting`` (the terms), ``rates`` (the fused,
specialised neighbour loop), ``walls`` (Adami dummy particles), ``state`` (EOS and
per-particle passes), ``integrator`` (two-stage scheme, step limits), ``solver``,
``builder``, ``bench``; over MPI ranks: ``decomposition`` (slabs), ``halo``,
``migration``, ``exchange`` (packing and point-to-point messages), ``gather``,
``scaling`` (1 against 2 ranks).
"""

from __future__ import annotations

from hybrid.sph.builder import build
from hybrid.sph.solver import SPHSolver

__all__ = ["build", "SPHSolver"]

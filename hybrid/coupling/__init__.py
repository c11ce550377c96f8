"""Coupling of an SPH region and a VoF mesh through a patched interface (seed III).

``build(scene, comm) -> CoupledStepper``. The modules, by what they are responsible for
(``docs/method/coupling.md``): the interface (``segments``, ``region``), the ghosts
(``ghosts``), interpolation (``shepard``, ``cell_gradient``), the mass flux of eqs.
(5)–(8) (``mass_flux``), the columns of the segments (``columns``), the corrective
increments of III.B (``correction``), every birth, removal and merge of particles
(``particle_count``), one exchange step in order (``exchange``), the coupled step of
III.C (``stepper``), the domain outside (``outer``, ``vof_outer``, and the prescribed
state of an SPH-only scene's open sides, ``open_boundary``), the parallel layout
(``decomposition``) and the cell grid of all searches (``cells``).
"""

from __future__ import annotations

from typing import Any


def build(scene: Any, comm: Any = None) -> Any:
    """The coupled solver of ``scene``: SPH in ``regions.sph``, VoF on ``regions.mesh``,
    exchanging data through the ``regions.coupled`` curve."""
    import numpy as np
    from mpi4py import MPI

    from hybrid.coupling.ghosts import ghosts_for_scene
    from hybrid.coupling.region import inside_test
    from hybrid.coupling.segments import build_segments, check_lattice_fit
    from hybrid.coupling.stepper import CoupledStepper, Interface
    from hybrid.coupling.vof_outer import VoFOuter
    from hybrid.sph import build as build_sph
    from hybrid.vof_fem.mesh import load_mesh
    from hybrid.vof_fem.solver import VoFSolver

    comm = MPI.COMM_WORLD if comm is None else comm
    group = scene.regions.coupled
    md = load_mesh(scene.regions.mesh, comm)
    # On several ranks the VoF is distributed (dolfinx, PETSc) and the SPH band is cut
    # into slabs (hybrid.coupling.decomposition); segments and ghost positions come
    # from the whole mesh (built on each rank) and are the serial ones.
    whole = md if comm.size == 1 else load_mesh(scene.regions.mesh, MPI.COMM_SELF)
    seg = build_segments(whole, scene.resolution.dx, scene.regions.sph, group)
    check_lattice_fit(seg, scene.domain.lo, scene.resolution.dx)
    ghosts = ghosts_for_scene(whole, scene)
    vof = VoFSolver(scene, comm, md.mesh, md.facet_tags, md.groups)
    if comm.size > 1:
        from hybrid.coupling.decomposition import coupled_slabs

        sph = build_sph(scene, comm, slabs=lambda size, width: coupled_slabs(scene, size, width))
    else:
        sph = build_sph(scene, None)
    # coupling facets numbered 0..F-1 in the segments' facet order
    facets, seg_facet = np.unique(seg.facet, return_inverse=True)
    per = np.bincount(seg_facet)
    mid = np.column_stack([np.bincount(seg_facet, weights=seg.midpoint[:, a]) / per
                           for a in range(2)])
    outer = VoFOuter(vof, group, mid)
    shape = scene.regions.sph
    d = scene.domain
    period = tuple(d.size[a] if d.periodic[a] else 0.0 for a in range(2))
    interface = Interface(seg.midpoint, seg.normal, seg.tangent, seg.area, seg_facet,
                          len(facets), ghosts.x, inside_test(shape), (d.lo, d.hi), period)
    stepper = CoupledStepper(sph, outer, interface, tuple(f.name for f in scene.fluids),
                             comm=comm, substeps=scene.time.substeps,
                             ghost_time=scene.time.ghost_time)
    check_substeps(scene, stepper.sph.stable_dt())
    return stepper


def check_substeps(scene: Any, sph_dt: float) -> None:
    """A fixed step ``time.dt`` split into a fixed ``K = time.substeps`` SPH steps must
    respect the SPH's stable step ``sph_dt`` at the start: otherwise a
    :class:`~hybrid.errors.ConfigError` naming both (without a fixed ``dt`` the VoF
    step is at most ``K`` SPH steps, so no ``K`` can break it)."""
    from hybrid.errors import ConfigError

    t = scene.time
    if t.dt is None or t.substeps == "auto":
        return
    if t.dt / t.substeps > sph_dt * (1.0 + 1e-12):
        raise ConfigError(f"time.substeps = {t.substeps}: dt / substeps = "
                          f"{t.dt / t.substeps:.3g} exceeds the SPH's stable step "
                          f"{sph_dt:.3g} (time.dt = {t.dt:.3g}); use substeps >= "
                          f"{int(-(-t.dt // sph_dt))} or 'auto'")


__all__ = ["build", "check_substeps"]

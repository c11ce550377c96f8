"""The process-wide settings of a run (:func:`hybrid.runtime.configure`), made before
any test imports dolfinx, PETSc or starts Numba's threads: tests build solvers and
meshes directly, as the command line and ``run()`` would after configuring."""

from hybrid.runtime import configure

configure()

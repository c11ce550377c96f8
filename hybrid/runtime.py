"""Process-wide settings of a run, in one place: :func:`configure`.

Three settings reach beyond one solver: they belong to the process (the MPI rank), and
each must be in place before the library it configures first reads it, so they are made
once, at the start, by :func:`configure`. The command line (:func:`hybrid.cli.main`),
:func:`hybrid.run.run` and :func:`hybrid.run.build_solver` call it; so does the tests'
``conftest.py``. A program that builds solvers in another way calls it first.

``SCOTCH_PTHREAD_NUMBER=1``
    dolfinx partitions a distributed mesh with PT-SCOTCH, whose threaded runs differ
    from run to run (measured: the coupled KH mesh on 2 ranks got one of two
    partitions at random), so a 2-rank VoF was not reproducible to the last bit and a
    checkpoint could be resumed onto another partition. One SCOTCH thread gives one
    partition every run. Read when SCOTCH first partitions (a distributed dolfinx mesh
    is created).
``OMP_WAIT_POLICY=PASSIVE``
    Numba's OpenMP workers spin while idle by default; on a loaded or oversubscribed
    machine (other processes, MPI ranks) that makes every parallel launch wait for a
    descheduled spinner (measured: 2 ms -> 100 ms per SPH step). Passive waiting costs
    a few microseconds per launch. Read when the OpenMP runtime (``libgomp``) loads:
    at the first parallel Numba launch, or with PETSc's hypre.
one OpenMP thread per rank for hypre
    Debian's hypre is built with OpenMP: with one MPI rank per core its default of one
    thread per core oversubscribes the machine (measured: the KSP solve several times
    slower on 2 ranks). Unless ``OMP_NUM_THREADS`` is set, ``omp_set_num_threads(1)``
    (the process's default for regions without their own thread count; Numba's
    parallel loops give theirs, ``NUMBA_NUM_THREADS``, and keep it).

The environment variables are set only where the user has not set them (so an
explicit ``SCOTCH_PTHREAD_NUMBER=2`` or ``OMP_WAIT_POLICY=ACTIVE`` wins). Calling
:func:`configure` again changes nothing.
"""

from __future__ import annotations

import os

#: environment variables set unless already set, in the order they are needed
ENVIRONMENT: dict[str, str] = {
    "SCOTCH_PTHREAD_NUMBER": "1",
    "OMP_WAIT_POLICY": "PASSIVE",
}

_configured: dict[str, object] | None = None


def limit_openmp_threads() -> int | None:
    """One OpenMP thread for regions without a thread count of their own (hypre's),
    unless ``OMP_NUM_THREADS`` is set. Returns the thread count set (None when left to
    the environment or when there is no ``libgomp``)."""
    import ctypes

    if "OMP_NUM_THREADS" in os.environ:
        return None
    try:
        ctypes.CDLL("libgomp.so.1").omp_set_num_threads(1)
    except OSError:
        return None
    return 1


def configure() -> dict[str, object]:
    """Make the process-wide settings of the module docstring (once per process).

    Returns
    -------
    dict
        The values in effect: each variable of :data:`ENVIRONMENT` as the process now
        has it, and ``"openmp_threads"`` (1, or None when left to ``OMP_NUM_THREADS``).
    """
    global _configured
    if _configured is None:
        for name, value in ENVIRONMENT.items():
            os.environ.setdefault(name, value)
        # after OMP_WAIT_POLICY: loading libgomp here reads it
        threads = limit_openmp_threads()
        _configured = {**{k: os.environ[k] for k in ENVIRONMENT}, "openmp_threads": threads}
    return dict(_configured)


__all__ = ["ENVIRONMENT", "configure", "limit_openmp_threads"]

"""A gmsh model that leaves any other gmsh session as it found it.

gmsh is process-global: one ``gmsh.initialize`` per process, one *current* model. A
builder run from :func:`gmsh_model` works on a fresh, uniquely named model. If gmsh was
not initialised, it is initialised quietly and finalised afterwards; if someone else
has a session open, their current model and the terminal option are restored and gmsh
stays initialised.
"""

from __future__ import annotations

import itertools
import os
from contextlib import contextmanager
from typing import Iterator

import gmsh

_COUNTER = itertools.count()


def is_initialized() -> bool:
    """Whether the gmsh API is initialised in this process.

    Uses ``gmsh.isInitialized`` (gmsh >= 4.10). gmsh 4.8 (Debian 12) lacks it: there an
    option read returns an empty version string before the first ``initialize`` and
    raises after ``finalize``; the C library's complaint on stderr is silenced.
    """
    probe = getattr(gmsh, "isInitialized", None)
    if probe is not None:
        return bool(probe())
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 2)
            try:
                return gmsh.option.getString("General.Version") != ""
            except Exception:
                return False
    finally:
        os.dup2(saved, 2)
        os.close(saved)


@contextmanager
def gmsh_model(prefix: str = "hybrid", verbose: bool = False) -> Iterator[type]:
    """Yield ``gmsh.model`` with a new current model named ``prefix-<n>``.

    Parameters
    ----------
    prefix
        Start of the model name (it is made unique per process).
    verbose
        Keep gmsh's terminal output on.

    Yields
    ------
    gmsh.model
        The gmsh model API, its current model being the new one.
    """
    own = not is_initialized()
    if own:
        gmsh.initialize(readConfigFiles=False)
        previous = None
        terminal = 0.0
    else:
        previous = gmsh.model.getCurrent()
        terminal = gmsh.option.getNumber("General.Terminal")
    gmsh.option.setNumber("General.Terminal", 1 if verbose else 0)
    gmsh.model.add(f"{prefix}-{os.getpid()}-{next(_COUNTER)}")
    try:
        yield gmsh.model
    finally:
        if own:
            gmsh.finalize()
        else:
            gmsh.model.remove()
            if previous is not None and previous in gmsh.model.list():
                gmsh.model.setCurrent(previous)
            gmsh.option.setNumber("General.Terminal", terminal)

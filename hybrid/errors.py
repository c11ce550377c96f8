"""Exceptions users see: bad input (exit code 2) and clean numerical failures."""

from __future__ import annotations


class ConfigError(ValueError):
    """Bad input: a scene field, a ``--set`` value or a mesh that cannot be used.

    The message names the field, the offending value and what is allowed. Nothing has
    been run when it is raised.
    """


class SolverFailure(RuntimeError):
    """A numerical failure during a run (NaN, density out of band, KSP divergence, ...).

    Parameters
    ----------
    message
        One line naming step, time, location, quantity and value.
    step, t
        Where in the run it happened.
    """

    def __init__(self, message: str, step: int = -1, t: float = float("nan")) -> None:
        super().__init__(message)
        self.step = step
        self.t = t

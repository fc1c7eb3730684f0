"""The solver's exception class."""

from __future__ import annotations

__all__ = ["SolverError"]


class SolverError(ValueError):
    """Bad input to the solver: the message names the argument, the value and the fix."""

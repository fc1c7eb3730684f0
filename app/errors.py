"""Errors the application reports to the user as one line (no traceback)."""

from __future__ import annotations

__all__ = ["AppError", "DisplayError", "ScenarioError"]


class AppError(ValueError):
    """Bad input detected by the application; the message names the value and the fix."""


class ScenarioError(AppError):
    """A scenario file or command-line option that cannot be used."""


class DisplayError(AppError):
    """The interactive viewer was asked for where there is no display."""

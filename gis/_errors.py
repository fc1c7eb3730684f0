"""The one error class of the gis package."""

from __future__ import annotations

__all__ = ["GISError"]


class GISError(ValueError):
    """Bad geographic input: a file, a value or a geometry that gis cannot use.

    The message names the file or the value and says what to do about it. It is a
    ``ValueError``, so callers that catch ``ValueError`` catch it too.
    """

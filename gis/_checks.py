"""Argument checks shared by the public functions: file paths, values shown in messages."""

from __future__ import annotations

from os import PathLike
from pathlib import Path

from ._errors import GISError

__all__ = ["check_path", "shown"]


def check_path(path: object, what: str, where: str) -> Path:
    """Return ``path`` as a :class:`pathlib.Path`, or raise naming the argument.

    Parameters
    ----------
    path : object
        What the caller was given.
    what : str
        The kind of file expected, for the message (``"an outline (.geojson, .shp)"``).
    where : str
        The caller and argument, for the message (``"read_outline: path"``).

    Returns
    -------
    pathlib.Path
        The path (not checked for existence).

    Raises
    ------
    GISError
        When ``path`` is not a ``str`` or ``os.PathLike``, or is empty.
    """
    if isinstance(path, bytes):
        path = path.decode(errors="replace")
    if not isinstance(path, (str, PathLike)):
        raise GISError(
            f"{where}={path!r} (type {type(path).__name__}) is not a file path; give the "
            f"path of {what} as a str or pathlib.Path"
        )
    if not str(path).strip():
        raise GISError(f"{where} is empty; give the path of {what}")
    return Path(path)


def shown(value: object, limit: int = 60) -> str:
    """Return ``repr(value)`` cut to ``limit`` characters, for a message.

    Parameters
    ----------
    value : object
        What to show.
    limit : int
        The most characters.

    Returns
    -------
    str
        The text, ending in ``...`` when it was cut.
    """
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."

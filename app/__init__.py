"""app: the command line, scenario files, result exports, the viewer and frame export.

``bloomfront run`` and ``bloomfront view`` (:func:`app.cli.main`) read a scenario
(:mod:`app.scenario`), build a :class:`~app.case.Case` from it (:mod:`app.setup`) and run it
(:mod:`app.run`), writing frames, a movie, area.csv, fronts.geojson and VTK files.
"""

from __future__ import annotations

from importlib import metadata

try:
    __version__ = metadata.version("bloomfront")
except metadata.PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.1.0+source"

__all__ = ["__version__"]

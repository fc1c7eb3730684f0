"""What a run measures beyond its fronts: arrival times, watch points, shore impact.

It also writes ``run.json``, what a later ``bloomfront score`` needs to read the run.

:class:`Results` is fed by the run loop: :meth:`Results.update` after every solver step,
:meth:`Results.record` at every output time, :meth:`Results.write` at the end.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

from app._atomic import write_text
from app.case import Case
from app.export import write_geojson
from app.outputs.arrival import (
    arrival_hours,
    default_isochrone_every,
    isochrone_features,
    write_arrival_tif,
)
from app.outputs.points import WatchPoints, points_csv
from app.outputs.shore import SHORE_HEADER, Shore, shore_csv_rows, shore_features

__all__ = ["RUN_JSON", "Results"]

#: The run's description, read by ``bloomfront score``.
RUN_JSON = "run.json"


class Results:
    """Arrival times, watch points and shore impact of one run of a case.

    Parameters
    ----------
    case : Case
        The case at time 0; its watch points are placed on its grid (a point on land or
        outside the grid is refused).

    Raises
    ------
    ScenarioError
        For a watch point on land or outside the grid.
    """

    def __init__(self, case: Case) -> None:
        self.case = case
        sim = case.simulation
        self.points = (WatchPoints.place(case.points, sim, case.projection)
                       if case.points else None)
        self.shore = Shore.follow(sim, case.shore_segment)
        self._rows: list[str] = []
        self._max_covered = np.zeros(len(self.shore.lines))

    def names(self) -> list[str]:
        """Return the files :meth:`write` writes, relative to the output folder."""
        names = ["arrival.tif", "isochrones.geojson", "shore.csv", "shore.geojson", RUN_JSON]
        return names + (["points.csv"] if self.points is not None else [])

    def update(self, simulation) -> None:
        """Take in a solver step (an ``on_step`` callback)."""
        if self.points is not None:
            self.points.update(simulation)
        self.shore.update(simulation)

    def record(self, time_s: float) -> None:
        """Record the shore at an output time."""
        inverse = self.case.projection.inverse
        self._rows.extend(shore_csv_rows(self.shore, time_s, inverse))
        np.maximum(self._max_covered, self.shore.covered_length(), out=self._max_covered)

    def write(self, path: Callable[[str], Path], times: np.ndarray,
              phi_files: list[str]) -> None:
        """Write the results at the end of the run.

        Parameters
        ----------
        path : callable
            Maps a name relative to the output folder to where to write it (the staging
            folder's :meth:`Staging.path`).
        times : ndarray
            The output times in seconds.
        phi_files : list of str
            The phi series' files, relative to the output folder, one per output time.
        """
        case = self.case
        sim, domain, projection = case.simulation, case.domain, case.projection
        spacing, origin = domain.spacing, tuple(domain.grid.origin[:2])
        hours = arrival_hours(np.asarray(sim.arrival), domain.solid)
        write_arrival_tif(path("arrival.tif"), hours, spacing, origin, projection.crs)
        duration = float(times[-1])
        every = case.isochrone_every or default_isochrone_every(duration)
        write_geojson(path("isochrones.geojson"),
                      isochrone_features(np.asarray(sim.arrival), domain.solid, spacing, origin,
                                         projection.inverse, every, duration, case.start),
                      name=case.name, isochrone_every_h=every / 3600.0)
        write_text(path("shore.csv"), "\n".join([",".join(SHORE_HEADER), *self._rows]) + "\n")
        write_geojson(path("shore.geojson"),
                      shore_features(self.shore, projection.inverse, case.start,
                                     self._max_covered),
                      name=case.name, shore_segment_m=case.shore_segment)
        if self.points is not None:
            write_text(path("points.csv"), points_csv(self.points, sim, case.start))
        ny, nx = domain.shape
        description = {
            "format": "bloomfront-run",
            "version": 1,
            "name": case.name,
            "start": case.start.isoformat(),
            "projection": {"lon0": projection.lon0, "lat0": projection.lat0},
            "grid": {"shape": [ny, nx], "spacing": [float(s) for s in spacing],
                     "origin": [float(o) for o in origin]},
            "times_s": [float(t) for t in times],
            "phi": list(phi_files),
        }
        write_text(path(RUN_JSON), json.dumps(description, indent=1) + "\n")

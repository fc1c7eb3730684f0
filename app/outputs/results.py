"""What a run measures beyond its fronts: arrival times, watch points, shore impact.

It also writes ``run.json``, what a later ``bloomfront score`` needs to read the run, and
``fields.nc``: phi, covered and the arrival time at the output times as CF-NetCDF (xarray,
Panoply, QGIS and ParaView read it).

:class:`Results` is fed by the run loop: :meth:`Results.update` after every solver step,
:meth:`Results.record` at every output time, :meth:`Results.write` at the end.
"""

from __future__ import annotations

import json
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from app._atomic import write_text
from app.case import Case
from app.export import write_geojson
from app.outputs.arrival import (
    ARRIVAL_DESCRIPTION,
    arrival_hours,
    default_isochrone_every,
    isochrone_features,
    write_grid_tif,
)
from app.outputs.netcdf import write_grid_series
from app.outputs.points import WatchPoints, points_csv
from app.outputs.shore import SHORE_HEADER, Shore, shore_csv_rows, shore_features

__all__ = ["FIELDS_NC", "RUN_JSON", "Results"]

#: The run's description, read by ``bloomfront score``.
RUN_JSON = "run.json"
#: The fields at the output times (phi, covered, arrival time) as CF-NetCDF.
FIELDS_NC = "fields.nc"
#: Most bytes of phi snapshots held in memory; a longer series goes to a temporary file.
FIELDS_IN_MEMORY = 256 * 2**20


def _series(shape: tuple[int, ...]) -> np.ndarray:
    """Return an empty float32 array, on a temporary file beyond :data:`FIELDS_IN_MEMORY`."""
    if np.prod(shape) * 4 > FIELDS_IN_MEMORY:
        with tempfile.TemporaryFile() as handle:  # the map keeps the (unlinked) file
            return np.memmap(handle, np.float32, "w+", shape=shape)
    return np.empty(shape, np.float32)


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
        self._phi = _series((len(case.output_times), *sim.domain.shape))
        self._recorded = 0

    def names(self) -> list[str]:
        """Return the files :meth:`write` writes, relative to the output folder."""
        names = ["arrival.tif", "isochrones.geojson", "shore.csv", "shore.geojson", RUN_JSON,
                 FIELDS_NC]
        return names + (["points.csv"] if self.points is not None else [])

    def update(self, simulation) -> None:
        """Take in a solver step (an ``on_step`` callback)."""
        if self.points is not None:
            self.points.update(simulation)
        self.shore.update(simulation)

    def record(self, time_s: float) -> None:
        """Record the shore and phi (float32) at an output time."""
        if self._recorded < len(self._phi):
            self._phi[self._recorded] = self.case.simulation.phi
            self._recorded += 1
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
        write_grid_tif(path("arrival.tif"), hours, spacing, origin, projection.crs,
                       description=ARRIVAL_DESCRIPTION, units="h")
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
        self._write_fields(path(FIELDS_NC), np.asarray(times, dtype=float), hours)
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

    def _write_fields(self, path: Path, times: np.ndarray, hours: np.ndarray) -> None:
        """Write phi, covered and the arrival time known at each output time (CF-NetCDF)."""
        case = self.case
        domain = case.domain
        phi = self._phi[: self._recorded]
        times = times[: self._recorded]
        covered, known = _series(phi.shape), _series(phi.shape)
        for k, t in enumerate(times):  # a slice at a time: memory stays bounded
            covered[k] = np.where(domain.solid, np.nan, phi[k] <= 0)
            known[k] = np.where(hours <= t / 3600.0, hours, np.nan)
        variables = {
            "phi": (phi, {"long_name": "signed distance to the bloom edge (negative inside)",
                          "units": "m"}),
            "covered": (covered, {"long_name": "covered by the bloom (1) or not (0), on water",
                                  "units": "1",
                                  "flag_values": np.array([0, 1], np.float32),
                                  "flag_meanings": "not_covered covered"}),
            "arrival_time": (known,
                             {"long_name": "time since the start at which the bloom first "
                                           "covered the point (NaN: not yet)", "units": "h"}),
        }
        write_grid_series(path, variables, projection=case.projection,
                          spacing=tuple(float(s) for s in domain.spacing),
                          origin=tuple(float(o) for o in domain.grid.origin[:2]),
                          times_s=times, start=case.start, title=case.name)

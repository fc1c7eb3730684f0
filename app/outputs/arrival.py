"""The arrival-time map of a run: ``arrival.tif`` and its isochrones.

``arrival.tif`` is a GeoTIFF (rasterio) of float32 hours since the start at which each
water point was first covered, NaN where never reached and on land, north up, in the
lake's azimuthal equidistant projection (its CRS written into the file, so that QGIS and
GDAL place it). ``isochrones.geojson`` holds one LineString/MultiLineString feature in
lon/lat per arrival time at a regular interval (property ``hours``): where the front was
at that time.
"""

from __future__ import annotations

from collections.abc import Callable
from datetime import datetime, timedelta
from pathlib import Path

import contourpy
import numpy as np
import pyproj
import rasterio

from app._atomic import atomic_path

__all__ = [
    "ARRIVAL_DESCRIPTION",
    "ISOCHRONE_STEPS_H",
    "arrival_hours",
    "default_isochrone_every",
    "isochrone_features",
    "write_grid_tif",
]

#: Intervals (hours) from which the default isochrone interval is chosen.
ISOCHRONE_STEPS_H = (0.25, 0.5, 1, 2, 3, 6, 12, 24, 48, 72, 168, 336, 720)
#: Most isochrones the default interval gives.
ISOCHRONES_MAX = 12
#: The band description of arrival-time maps (arrival.tif, the ensemble's quantiles).
ARRIVAL_DESCRIPTION = "arrival time (hours since the start)"


def arrival_hours(arrival_s: np.ndarray, solid: np.ndarray) -> np.ndarray:
    """Return arrival times in hours as float32, NaN where never reached and on land."""
    hours = np.where(np.isfinite(arrival_s) & ~solid, arrival_s / 3600.0, np.nan)
    return hours.astype(np.float32)


def write_grid_tif(
    path: str | Path,
    values: np.ndarray,
    spacing,
    origin,
    crs: pyproj.CRS,
    *,
    description: str,
    units: str,
) -> None:
    """Write a field on the lake grid as a float32 north-up GeoTIFF through a temporary name.

    Parameters
    ----------
    path : str or pathlib.Path
        The ``.tif`` file.
    values : ndarray (ny, nx)
        Values at the grid points, row 0 the southernmost (the grid's order); NaN is nodata.
    spacing : pair of float
        (dx, dy) in metres.
    origin : pair of float
        (x, y) of point [0, 0] in metres.
    crs : pyproj.CRS
        The grid's projection.
    description : str
        The band's description ("arrival time (hours since the start)").
    units : str
        The band's unit ("h"; "1" for a probability).
    """
    dx, dy = spacing
    ny, nx = values.shape
    # each grid point is the centre of a pixel; GeoTIFF rows run from the north
    transform = rasterio.Affine(dx, 0.0, origin[0] - 0.5 * dx, 0.0, -dy,
                                origin[1] + (ny - 0.5) * dy)
    with atomic_path(path) as tmp, rasterio.open(
        tmp, "w", driver="GTiff", height=ny, width=nx, count=1, dtype="float32",
        crs=crs.to_wkt(), transform=transform, nodata=np.nan, compress="deflate",
    ) as dst:
        dst.write(np.flipud(values).astype(np.float32), 1)
        dst.set_band_description(1, description)
        dst.update_tags(1, units=units)


def default_isochrone_every(duration: float) -> float:
    """Return an isochrone interval in seconds, chosen from the run's duration.

    It is the shortest of :data:`ISOCHRONE_STEPS_H` that gives at most
    :data:`ISOCHRONES_MAX` isochrones over ``duration`` seconds.
    """
    for step in ISOCHRONE_STEPS_H:
        if duration / (step * 3600.0) <= ISOCHRONES_MAX:
            return step * 3600.0
    return float(np.ceil(duration / ISOCHRONES_MAX / 86400.0)) * 86400.0


def isochrone_features(
    arrival_s: np.ndarray,
    solid: np.ndarray,
    spacing,
    origin,
    inverse: Callable,
    every: float,
    duration: float,
    start: datetime | None = None,
    digits: int = 7,
) -> list[dict]:
    """Return the isochrones of an arrival map as GeoJSON Features in lon/lat.

    Parameters
    ----------
    arrival_s : ndarray (ny, nx)
        Seconds of first cover (``inf`` where never).
    solid : ndarray (ny, nx)
        Land; isochrones stop at the shore.
    spacing, origin : pair of float
        The grid's cell size and point [0, 0], in metres.
    inverse : callable
        ``inverse(x, y) -> (lon, lat)`` (``gis.Projection.inverse``).
    every : float
        Seconds between isochrones; they are drawn at ``every``, ``2 every``, ... up to
        ``duration``.
    duration : float
        The run's length in seconds.
    start : datetime, optional
        Clock at time 0, for the ISO 8601 ``time`` property.
    digits : int, optional
        Decimal places of the coordinates.

    Returns
    -------
    list of dict
        One Feature per level with a line (LineString, or MultiLineString for several
        pieces), properties ``hours`` and ``time_s`` (and ``time``).
    """
    dx, dy = spacing
    ny, nx = arrival_s.shape
    x = origin[0] + dx * np.arange(nx)
    y = origin[1] + dy * np.arange(ny)
    # never reached: later than any level, so the last isochrone is the final front
    z = np.where(np.isfinite(arrival_s), arrival_s, 2.0 * duration + every)
    mask = np.array(solid, dtype=bool)  # contourpy may write to it
    gen = contourpy.contour_generator(x, y, np.ma.masked_array(z, mask=mask),
                                      line_type="Separate")
    features = []
    for k in range(1, int(np.floor(duration / every * (1 + 1e-9))) + 1):
        level = k * every
        parts = []
        for line in gen.lines(level):
            if len(line) < 2:
                continue
            lon, lat = inverse(line[:, 0], line[:, 1])
            parts.append(np.round(np.column_stack([lon, lat]), digits).tolist())
        if not parts:
            continue
        geometry = ({"type": "LineString", "coordinates": parts[0]} if len(parts) == 1
                    else {"type": "MultiLineString", "coordinates": parts})
        props = {"hours": round(level / 3600.0, 6), "time_s": float(level)}
        if start is not None:
            props["time"] = (start + timedelta(seconds=level)).isoformat()
        features.append({"type": "Feature", "properties": props, "geometry": geometry})
    return features

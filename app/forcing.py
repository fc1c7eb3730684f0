"""Readers of outside forcing data: wind station series and gridded fields.

Gridded fields are CF-NetCDF files read lazily through xarray (currents from a lake model,
winds from ERA5 or a weather model, on 1-D lon/lat or curvilinear 2-D coordinates), or
the older NumPy ``.npz`` / ESRI ASCII grids on lon/lat.

Each reader produces what :class:`solver.Simulation` takes: a constant drift pair, an array
of normal speeds on the grid, or a callable ``drift(t) -> (ux, uy)`` in m/s.

Directions are degrees clockwise from north. A current or drift goes TOWARDS its direction;
a wind blows FROM its direction, as wind sensors report it (a 225 degree wind comes from the
south-west and pushes the surface water towards the north-east).
"""

from __future__ import annotations

import csv
import re
import zipfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
from scipy.interpolate import RegularGridInterpolator

import gis
from app import units
from app.errors import ScenarioError

__all__ = [
    "CF_NAMES",
    "COMPASS",
    "CFField",
    "CombinedDrift",
    "DriftArg",
    "GriddedDrift",
    "LonLatGrid",
    "StationDrift",
    "StationSeries",
    "cf_speed_unit",
    "check_speeds",
    "check_times",
    "read_cf_field",
    "read_lonlat_grid",
    "read_station_csv",
    "rotate_clockwise",
    "sample_cf_on_lake",
    "sample_lonlat_grid",
    "sample_on_lake",
    "sample_raster_on_lake",
    "towards_vector",
    "wind_drift",
]

#: The 16 compass points, as some sensors log the direction, in degrees.
COMPASS = {
    name: 22.5 * k
    for k, name in enumerate("N NNE NE ENE E ESE SE SSE S SSW SW WSW W WNW NW NNW".split())
}

_TIME = ("time", "datetime", "date_time", "timestamp", "date", "t", "time_s")
_SPEED = ("speed", "wind_speed", "windspeed", "ws", "wspd", "ff", "spd")
#: Station rows closer in time than this (or than 1 % of the median interval) to the row
#: before are merged into it: a sensor's double logging, not weather.
MERGE_S = 1.0

_DIRECTION = ("direction", "wind_direction", "winddirection", "wd", "wdir", "dir", "dd")


def towards_vector(speed: float | np.ndarray, towards_deg: float | np.ndarray):
    """Return the (east, north) components of a velocity going towards a direction.

    Parameters
    ----------
    speed : float or numpy.ndarray
        Speed in m/s.
    towards_deg : float or numpy.ndarray
        Direction the motion goes towards, degrees clockwise from north.

    Returns
    -------
    tuple
        (ux, uy) in m/s, x east and y north.
    """
    angle = np.radians(towards_deg)
    return speed * np.sin(angle), speed * np.cos(angle)


def wind_drift(wind_speed, wind_from_deg, factor: float = 0.03, deflection: float = 0.0):
    """Return the surface drift (east, north) that a wind causes.

    Parameters
    ----------
    wind_speed : float or numpy.ndarray
        Wind speed in m/s.
    wind_from_deg : float or numpy.ndarray
        Direction the wind blows from, degrees clockwise from north.
    factor : float, optional
        Drift speed as a fraction of the wind speed (about 3 % for floating material).
    deflection : float, optional
        Angle of the drift to the right of the wind's direction, degrees.

    Returns
    -------
    tuple
        (ux, uy) in m/s.
    """
    return towards_vector(
        factor * np.asarray(wind_speed, dtype=float),
        np.asarray(wind_from_deg, dtype=float) + 180.0 + deflection,
    )


def _column(header: list[str], names: Sequence[str], what: str, path: Path) -> int:
    keys = [re.sub(r"\s*[\[(].*$", "", h).strip().lower().replace(" ", "_") for h in header]
    for i, key in enumerate(keys):
        if key in names:
            return i
    raise ScenarioError(
        f"{path}: no {what} column; the header {header} needs one of {', '.join(names)}"
    )


def _unit_in_header(label: str) -> str | None:
    match = re.search(r"[\[(]\s*([^\])]+?)\s*[\])]", label)
    return match.group(1) if match else None


def _direction(text: str) -> float:
    """Degrees from a number or a compass point ("NE", "ssw")."""
    key = text.strip().upper()
    return COMPASS[key] if key in COMPASS else float(key)


@dataclass(frozen=True)
class StationSeries:
    """A wind station time series as read from its CSV.

    Attributes
    ----------
    times : tuple of datetime
        Sample times (strictly increasing).
    speed : numpy.ndarray
        Wind speed in m/s.
    direction : numpy.ndarray
        Direction the wind blows from, degrees clockwise from north.
    notes : tuple of str
        One-line notes on what reading did (rows merged).
    """

    times: tuple[datetime, ...]
    speed: np.ndarray
    direction: np.ndarray
    notes: tuple[str, ...] = ()


def read_station_csv(path: str | Path, *, speed_unit: str = "m/s") -> StationSeries:
    """Read a wind station CSV: one row per sample with time, speed and direction.

    The header names the columns (``time``/``datetime``/``timestamp``, ``speed``/``ws``,
    ``direction``/``wd``/``dir``; case does not matter, and a unit in brackets such as
    ``speed (km/h)`` overrides ``speed_unit``). Times are ISO 8601 date-times; directions are
    degrees or compass points ("NE", "SSW"), the way the wind blows from. Rows with an
    empty, NaN or non-numeric speed or direction (sensor gaps, "calm", "variable") are
    skipped. A speed outside 0 to :data:`app.units.MAX_WIND_SPEED` or a direction outside
    -360 to 360 degrees (fill values such as -9999) is refused with its line. Rows less than
    :data:`MERGE_S` (or 1 % of the median interval) after the row before are merged into it
    (the first kept), with a note.

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV file.
    speed_unit : str, optional
        Unit of the speed column when the header does not say.

    Returns
    -------
    StationSeries
        Times, speeds in m/s, directions (from) in degrees.

    Raises
    ------
    ScenarioError
        When the file is missing, a column is missing, a time does not parse, a value is
        out of range, times go back, or fewer than one usable row remains.
    """
    path = Path(path)
    try:
        with path.open(newline="", encoding="utf-8-sig") as handle:
            rows = [r for r in csv.reader(handle) if r and not r[0].lstrip().startswith("#")]
    except FileNotFoundError:
        raise ScenarioError(f"wind station file {str(path)!r} not found") from None
    except (OSError, UnicodeDecodeError) as error:
        raise ScenarioError(f"cannot read wind station file {str(path)!r}: {error}") from None
    if len(rows) < 2:
        raise ScenarioError(f"{path}: no data rows under the header")
    header = rows[0]
    it = _column(header, _TIME, "time", path)
    isp = _column(header, _SPEED, "speed", path)
    idr = _column(header, _DIRECTION, "direction", path)
    factor = units.parse(
        f"1 {_unit_in_header(header[isp]) or speed_unit}", "speed", name=f"{path} speed unit"
    )
    times, speed, direction, lines = [], [], [], []
    for line, row in enumerate(rows[1:], start=2):
        try:
            when = datetime.fromisoformat(row[it].strip())
        except (ValueError, IndexError):
            raise ScenarioError(
                f"{path}, line {line}: time {row[it] if it < len(row) else ''!r} is not an "
                "ISO date-time such as 2021-05-30T08:00:00"
            ) from None
        try:
            s, d = float(row[isp]), _direction(row[idr])
        except (ValueError, IndexError):
            continue
        if np.isnan(s) or np.isnan(d):
            continue
        gap = "; if it marks a gap (a fill value), leave the cell empty"
        if not 0.0 <= s * factor <= units.MAX_WIND_SPEED:
            raise ScenarioError(
                f"{path}, line {line}: speed {row[isp].strip()} is not a wind speed (0 to "
                f"{units.MAX_WIND_SPEED:g} m/s){gap}"
            )
        if not -360.0 <= d <= 360.0:
            raise ScenarioError(
                f"{path}, line {line}: direction {row[idr].strip()} is not a direction in "
                f"degrees (0 to 360){gap}"
            )
        times.append(when)
        speed.append(s * factor)
        direction.append(d % 360.0)
        lines.append(line)
    if not times:
        raise ScenarioError(f"{path}: no row has a usable speed and direction")
    try:
        steps = np.array([(b - a).total_seconds() for a, b in zip(times, times[1:], strict=False)])
    except TypeError:
        raise ScenarioError(f"{path}: times mix zones given and not given") from None
    if (steps < 0).any():
        k = int(np.argmax(steps < 0))
        raise ScenarioError(
            f"{path}, line {lines[k + 1]}: time {times[k + 1].isoformat()} comes before "
            f"line {lines[k]}'s {times[k].isoformat()}; sort the rows by time"
        )
    keep = _merge_close(steps)
    notes = ()
    if not keep.all():
        merged = [lines[k] for k in np.flatnonzero(~keep)]
        shown = ", ".join(map(str, merged[:5])) + (", ..." if len(merged) > 5 else "")
        notes = (
            f"{path}: merged {len(merged)} row(s) logged within "
            f"{units.format_duration(_merge_gap(steps))} of the row before into it (line "
            f"{shown}; the first of each kept)",
        )
    pick = np.flatnonzero(keep)
    return StationSeries(
        tuple(times[k] for k in pick),
        np.array(speed)[pick],
        np.array(direction)[pick],
        notes,
    )


def _merge_gap(steps: np.ndarray) -> float:
    """Seconds under which a sample is merged into the one before (see :data:`MERGE_S`)."""
    positive = steps[steps > 0]
    return max(MERGE_S, 0.01 * float(np.median(positive))) if positive.size else MERGE_S


def _merge_close(steps: np.ndarray) -> np.ndarray:
    """Return which samples to keep: each one at least the merge gap after the last kept."""
    gap = _merge_gap(steps)
    keep = np.ones(steps.size + 1, dtype=bool)
    since = 0.0
    for k, step in enumerate(steps, start=1):
        since += step
        if since < gap:
            keep[k] = False
        else:
            since = 0.0
    return keep


def check_times(t: np.ndarray, duration: float, what: str, shown: Sequence[str]) -> str | None:
    """Refuse forcing times that miss the run; return a note when they cover part of it.

    Parameters
    ----------
    t : numpy.ndarray
        Increasing sample times in seconds since the start.
    duration : float
        The run's length in seconds.
    what : str
        What the samples are, for messages ("wind.csv: the station").
    shown : sequence of str
        The first and last sample times as the user wrote them.

    Returns
    -------
    str or None
        A note saying what is held outside the samples, or None when they cover the run.

    Raises
    ------
    ScenarioError
        When no sample falls within the run and the samples do not span it.
    """
    first, last = float(t[0]), float(t[-1])
    run = f"the run (0 to {units.format_duration(duration)} after the start)"
    if last < 0 or first > duration:
        raise ScenarioError(
            f"{what} runs from {shown[0]} to {shown[-1]}, outside {run}; give the start "
            "(the scenario's start) within it, or data for the run's period"
        )
    held = []
    if first > 0:
        held.append(f"the first sample is held for the {units.format_duration(first)} before it")
    if last < duration:
        after = units.format_duration(duration - last)
        held.append(f"the last sample is held for the {after} after it")
    if not held:
        return None
    return f"{what} covers only part of {run}: {' and '.join(held)}"


def _seconds_since(times: Sequence[datetime], start: datetime) -> np.ndarray:
    """Seconds from ``start``; a time without a zone is taken to be in the other's zone."""
    out = []
    for when in times:
        a, b = when, start
        if (a.tzinfo is None) != (b.tzinfo is None):
            if a.tzinfo is None:
                a = a.replace(tzinfo=b.tzinfo)
            else:
                b = b.replace(tzinfo=a.tzinfo)
        out.append((a - b).total_seconds())
    return np.array(out)


class StationDrift:
    """Surface drift from a wind station series, as a callable ``drift(t) -> (ux, uy)``.

    The wind's east and north components are interpolated linearly in time (so a wind that
    veers through north does not spin the other way round), held constant before the first
    and after the last sample, and scaled by the wind factor.

    Parameters
    ----------
    series : StationSeries
        The station data.
    start : datetime
        Simulated clock at t = 0.
    factor : float, optional
        Drift speed as a fraction of the wind speed.
    deflection : float, optional
        Angle of the drift to the right of the wind's direction, degrees.
    """

    def __init__(
        self, series: StationSeries, start: datetime, factor: float = 0.03, deflection: float = 0.0
    ) -> None:
        self.series = series
        self.t = _seconds_since(series.times, start)
        self.ux, self.uy = wind_drift(series.speed, series.direction, factor, deflection)

    def __call__(self, t: float) -> tuple[float, float]:
        """Return the drift (ux, uy) in m/s at ``t`` seconds."""
        return float(np.interp(t, self.t, self.ux)), float(np.interp(t, self.t, self.uy))


@dataclass(frozen=True)
class LonLatGrid:
    """Values on a regular lon/lat grid.

    Attributes
    ----------
    lon : numpy.ndarray
        Increasing longitudes of the columns, shape (nx,).
    lat : numpy.ndarray
        Increasing latitudes of the rows, shape (ny,).
    values : dict of str to numpy.ndarray
        Arrays shaped (ny, nx), or (nt, ny, nx) with ``time_s``.
    time_s : numpy.ndarray or None
        Increasing times in seconds since the start, for time-varying fields.
    path : pathlib.Path or None
        The file it was read from, for messages.
    """

    lon: np.ndarray
    lat: np.ndarray
    values: dict[str, np.ndarray]
    time_s: np.ndarray | None = None
    path: Path | None = None


def _read_asc(path: Path) -> LonLatGrid:
    # gis reads ESRI ASCII grids with GDAL (header checked, NODATA, .prj); it must be lon/lat
    raster = gis.read_dem(path)
    if not raster.crs.is_geographic:
        raise ScenarioError(
            f"{path}: the grid is in {raster.crs.name}; give it in lon/lat degrees (WGS84)"
        )
    ny, nx = raster.values.shape
    lon = raster.x0 + raster.dx * np.arange(nx)
    lat = raster.y0 + raster.dy * np.arange(ny)
    return LonLatGrid(lon, lat, {"value": raster.values}, path=path)


def _read_npz(path: Path) -> LonLatGrid:
    if not zipfile.is_zipfile(path):
        raise ScenarioError(f"{path}: not a NumPy .npz file (write it with numpy.savez)")
    with np.load(path) as npz:
        arrays = {k: np.asarray(npz[k], dtype=float) for k in npz.files}
    for key in ("lon", "lat"):
        if key not in arrays or arrays[key].ndim != 1:
            raise ScenarioError(f"{path}: needs 1-D arrays lon and lat")
    lon, lat = arrays.pop("lon"), arrays.pop("lat")
    time_s = arrays.pop("time_s", None)
    for key, axis in (("lon", lon), ("lat", lat), ("time_s", time_s)):
        if axis is not None and not np.isfinite(axis).all():
            k = int(np.argmax(~np.isfinite(axis.ravel())))
            raise ScenarioError(
                f"{path}: {key} holds {axis.ravel()[k]} at index {k}; every {key} must be a "
                "finite number"
            )
    if time_s is not None:
        if time_s.ndim != 1:
            raise ScenarioError(
                f"{path}: time_s must be 1-D (one time in seconds per layer), got shape "
                f"{time_s.shape}"
            )
        if (np.diff(time_s) <= 0).any():
            k = int(np.argmax(np.diff(time_s) <= 0)) + 1
            raise ScenarioError(
                f"{path}: time_s must increase; time_s[{k}] = {time_s[k]:g} follows "
                f"{time_s[k - 1]:g}"
            )
    want = (lat.size, lon.size) if time_s is None else (time_s.size, lat.size, lon.size)
    for key, value in arrays.items():
        if value.shape != want:
            raise ScenarioError(f"{path}: {key} has shape {value.shape}, expected {want}")
    return LonLatGrid(lon, lat, arrays, time_s, path)


def read_lonlat_grid(path: str | Path) -> LonLatGrid:
    """Read a regular lon/lat grid: ESRI ASCII (.asc) or NumPy (.npz).

    An ``.asc`` file holds one array, ``"value"``. An ``.npz`` file holds 1-D ``lon`` (nx)
    and ``lat`` (ny), named arrays (ny, nx), and optionally ``time_s`` (nt) with arrays
    (nt, ny, nx) for a field that changes in time.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.

    Returns
    -------
    LonLatGrid
        Axes increasing; values with NaN where there is no data.

    Raises
    ------
    ScenarioError
        When the file is missing, of another format, or inconsistent.
    """
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"grid file {str(path)!r} not found")
    try:
        if path.suffix.lower() == ".asc":
            grid = _read_asc(path)
        elif path.suffix.lower() == ".npz":
            grid = _read_npz(path)
        else:
            raise ScenarioError(f"{path}: unknown grid format; use .asc or .npz")
    except ScenarioError:
        raise
    except gis.GISError as error:  # already names the file and the fix
        raise ScenarioError(str(error)) from None
    except (OSError, ValueError) as error:
        raise ScenarioError(f"cannot read grid file {str(path)!r}: {error}") from None
    for axis in (grid.lon, grid.lat):
        if axis.size < 2 or np.any(np.diff(axis) <= 0):
            raise ScenarioError(f"{path}: lon and lat must increase, with 2 or more of each")
    return grid


def sample_lonlat_grid(
    grid: LonLatGrid, key: str, lon: np.ndarray, lat: np.ndarray, *, fill: float = 0.0
) -> np.ndarray:
    """Interpolate one array of a lon/lat grid (bilinearly) at given points.

    Points outside the grid take the nearest edge value. Only the corners with data count
    (their bilinear weights renormalised); where none of a point's corners has data (NaN),
    the value is ``fill``.

    Parameters
    ----------
    grid : LonLatGrid
        The grid.
    key : str
        Which array.
    lon, lat : numpy.ndarray
        Points, any matching shape.
    fill : float, optional
        Value where the grid has no data.

    Returns
    -------
    numpy.ndarray
        Values at the points; with a time axis, shape (nt, *lon.shape).
    """
    values = grid.values[key]
    lon = _wrap(grid, lon)
    pts = np.stack(
        [
            np.clip(lat, grid.lat[0], grid.lat[-1]).ravel(),
            np.clip(lon, grid.lon[0], grid.lon[-1]).ravel(),
        ],
        axis=-1,
    )
    layers = values if values.ndim == 3 else values[None]

    def interpolate(layer: np.ndarray) -> np.ndarray:
        return RegularGridInterpolator((grid.lat, grid.lon), layer, bounds_error=False)(pts)

    # Bilinear over the corners that have data (their weights renormalised), so that one
    # missing cell takes nothing from the points around it that have data nearby.
    out = []
    for layer in layers:
        valid = np.isfinite(layer)
        weight = interpolate(valid.astype(float))
        with np.errstate(invalid="ignore", divide="ignore"):
            out.append(
                np.where(weight > 1e-9, interpolate(np.where(valid, layer, 0.0)) / weight, fill)
            )
    out = np.stack(out).reshape(len(layers), *np.shape(lon))
    return out if values.ndim == 3 else out[0]


def _wrap(grid: LonLatGrid, lon: np.ndarray) -> np.ndarray:
    """Longitudes in the grid's convention: 0 to 360 for a grid past 180 E."""
    return np.mod(lon, 360.0) if grid.lon[-1] > 180.0 else lon


def check_speeds(grid: LonLatGrid, key: str, scale: float, limit: float, what: str) -> None:
    """Refuse a value that, times ``scale``, is faster than ``limit`` m/s, naming its cell.

    Parameters
    ----------
    grid : LonLatGrid
        The grid (NaN is no data and is not checked).
    key : str
        Which array.
    scale : float
        m/s per unit of the file's values (unit and factor).
    limit : float
        The fastest physical speed, m/s.
    what : str
        What the speed is, for messages ("growth").

    Raises
    ------
    ScenarioError
        For the first value out of range: the file, the array, the cell, its lon/lat.
    """
    values = np.abs(grid.values[key] * scale)
    bad = np.argwhere(values > limit)  # NaN compares False: no data is not checked
    if not bad.size:
        return
    cell = tuple(int(i) for i in bad[0])
    j, i = cell[-2:]
    when = f", time_s {grid.time_s[cell[0]]:g}" if len(cell) == 3 else ""
    fill = (
        "declare a fill value in the header's NODATA_value line"
        if grid.path is not None and grid.path.suffix.lower() == ".asc"
        else "mark missing data as NaN"
    )
    raise ScenarioError(
        f"{grid.path}: {key}{list(cell)} = {grid.values[key][cell]:g} (lon {grid.lon[i]:g}, "
        f"lat {grid.lat[j]:g}{when}) is a {what} of {values[cell]:g} m/s, beyond any "
        f"({limit:g} m/s); check the unit, or {fill}"
    )


def sample_on_lake(
    grid: LonLatGrid,
    key: str,
    lon: np.ndarray,
    lat: np.ndarray,
    water: np.ndarray,
    *,
    assumed: str,
) -> tuple[np.ndarray, tuple[str, ...]]:
    """Sample a grid on the lake, refusing one that misses it; note what is assumed.

    Parameters
    ----------
    grid : LonLatGrid
        The grid.
    key : str
        Which array.
    lon, lat : numpy.ndarray
        The lake grid's points, (ny, nx).
    water : numpy.ndarray of bool
        Which of them are water.
    assumed : str
        What stands where the grid has no data ("growth 0").

    Returns
    -------
    values : numpy.ndarray
        As :func:`sample_lonlat_grid`, with ``assumed``'s value (0) where there is no data.
    notes : tuple of str
        One line each where the grid covers only part of the lake, or has no data over
        part of it.

    Raises
    ------
    ScenarioError
        When the grid does not overlap the lake's water, or has no data on it at all.
    """
    inside, span, wlon, wlat = _reach(grid, lon, lat, water)
    _refuse_outside(grid.path, inside, span, wlon, wlat)
    values = sample_lonlat_grid(grid, key, lon, lat, fill=np.nan)
    return _on_lake(grid.path, key, values, water, inside, span, assumed)


def _reach(grid: LonLatGrid, lon: np.ndarray, lat: np.ndarray, water: np.ndarray):
    """Return which water points the grid spans, its span in words, and their lon, lat."""
    wlon, wlat = _wrap(grid, lon)[water], lat[water]
    inside = (wlon >= grid.lon[0]) & (wlon <= grid.lon[-1])
    inside &= (wlat >= grid.lat[0]) & (wlat <= grid.lat[-1])
    span = f"lon {grid.lon[0]:g} to {grid.lon[-1]:g}, lat {grid.lat[0]:g} to {grid.lat[-1]:g}"
    return inside, span, wlon, wlat


def sample_raster_on_lake(
    path: Path,
    lon: np.ndarray,
    lat: np.ndarray,
    water: np.ndarray,
    *,
    scale: float,
    limit: float,
    what: str,
    assumed: str,
) -> tuple[np.ndarray, tuple[str, ...]]:
    """Sample a one-band georeferenced raster (GeoTIFF, any CRS) on the lake.

    The raster is read with rasterio (:func:`gis.read_dem`: rotation, nodata and masks
    honoured) and interpolated bilinearly over its nodes with data.

    Parameters
    ----------
    path : pathlib.Path
        The raster.
    lon, lat : numpy.ndarray
        The lake grid's points, (ny, nx).
    water : numpy.ndarray of bool
        Which of them are water.
    scale : float
        m/s per unit of the raster's values.
    limit : float
        The fastest physical speed, m/s.
    what : str
        What the values are ("growth"), for messages.
    assumed : str
        What stands where the raster has no data or does not reach ("growth 0").

    Returns
    -------
    values : numpy.ndarray
        (ny, nx) in the raster's unit, 0 where there is no data.
    notes : tuple of str
        Where the raster covers only part of the lake, or has no data over part of it.

    Raises
    ------
    ScenarioError
        When the raster cannot be read, misses the lake, has no data on it, or holds a
        value beyond ``limit``.
    """
    import dataclasses

    import pyproj

    try:
        raster = gis.read_dem(path)
    except gis.GISError as error:
        raise ScenarioError(str(error)) from None
    bad = np.argwhere(np.abs(raster.values * scale) > limit)  # NaN (no data) compares False
    if bad.size:
        j, i = (int(n) for n in bad[0])
        raise ScenarioError(
            f"{path}: the value {raster.values[j, i]:g} (row {raster.values.shape[0] - 1 - j}, "
            f"column {i}) is a {what} of {abs(raster.values[j, i]) * scale:g} m/s, beyond any "
            f"({limit:g} m/s); check the unit, or mark missing data with the nodata value"
        )
    x, y = pyproj.Transformer.from_crs(4326, raster.crs, always_xy=True).transform(lon, lat)
    reach = dataclasses.replace(raster, values=np.ones_like(raster.values))
    inside = np.isfinite(reach.sample(x, y))[water]
    span = f"{raster.values.shape[1]} x {raster.values.shape[0]} nodes in {raster.crs.name}"
    _refuse_outside(path, inside, span, lon[water], lat[water])
    beyond = f"{assumed} is assumed beyond it"
    return _on_lake(path, "the raster", raster.sample(x, y), water, inside, span, assumed, beyond)


def _refuse_outside(path, inside: np.ndarray, span: str, wlon, wlat) -> None:
    """Refuse forcing none of whose points lies over the lake's water."""
    if not inside.any():
        raise ScenarioError(
            f"{path}: the grid ({span}) does not overlap the lake (lon "
            f"{wlon.min():.4g} to {wlon.max():.4g}, lat {wlat.min():.4g} to {wlat.max():.4g}); "
            "check its lon and lat"
        )


def _on_lake(
    path,
    key: str,
    values: np.ndarray,
    water: np.ndarray,
    inside: np.ndarray,
    span: str,
    assumed: str,
    beyond: str = "beyond it the nearest edge value is held",
) -> tuple[np.ndarray, tuple[str, ...]]:
    """Return the values with 0 where there is no data, and notes on what is missed."""
    layers = values.reshape(-1, *water.shape)[:, water]
    missing = ~np.isfinite(layers).any(axis=0)
    if missing.all():
        raise ScenarioError(
            f"{path}: {key} has no data (NaN or NODATA) anywhere on the lake's water; "
            "check the file"
        )
    notes = []
    if not inside.all():
        notes.append(
            f"{path} ({span}) covers {100 * inside.mean():.0f}% of the lake's water; {beyond}"
        )
    if missing.any():
        notes.append(
            f"{path}: {key} has no data over {100 * missing.mean():.0f}% of the lake's "
            f"water; {assumed} is assumed there"
        )
    return np.where(np.isfinite(values), values, 0.0), tuple(notes)


class GriddedDrift:
    """A drift field sampled on the simulation grid, steady or changing in time.

    Call it as ``drift(t) -> (ux, uy)``, arrays (ny, nx) in m/s, linearly interpolated
    between the field's times and held outside them. A steady field is also available as
    the pair :attr:`steady`.

    Parameters
    ----------
    ux, uy : numpy.ndarray
        Shapes (ny, nx), or (nt, ny, nx) with ``time_s``.
    time_s : numpy.ndarray, optional
        Increasing times of the layers, seconds since the start.
    """

    def __init__(self, ux: np.ndarray, uy: np.ndarray, time_s: np.ndarray | None = None):
        if time_s is not None and len(time_s) == 1:  # one layer: a steady field
            ux, uy, time_s = ux[0], uy[0], None
        self.ux, self.uy, self.time_s = ux, uy, time_s

    @property
    def steady(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The pair (ux, uy) when the field does not change in time, else None."""
        if self.time_s is None:
            return self.ux, self.uy
        return None

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Return the drift (ux, uy) in m/s at ``t`` seconds."""
        if self.time_s is None:
            return self.ux, self.uy
        k = int(np.clip(np.searchsorted(self.time_s, t) - 1, 0, len(self.time_s) - 2))
        t0, t1 = self.time_s[k], self.time_s[k + 1]
        w = float(np.clip((t - t0) / (t1 - t0), 0.0, 1.0))
        return (
            (1 - w) * self.ux[k] + w * self.ux[k + 1],
            (1 - w) * self.uy[k] + w * self.uy[k + 1],
        )


#: What a drift argument of :class:`solver.Simulation` can be.
DriftArg = tuple[float, float] | tuple[np.ndarray, np.ndarray] | Callable[[float], tuple]


# -- CF-NetCDF fields (xarray) -------------------------------------------------------------

#: CF standard names and common variable names of the east and north components.
CF_NAMES = {
    "current": (
        ("eastward_sea_water_velocity", "surface_eastward_sea_water_velocity"),
        ("northward_sea_water_velocity", "surface_northward_sea_water_velocity"),
        ("uo", "u", "water_u", "ucur", "u_surface"),
        ("vo", "v", "water_v", "vcur", "v_surface"),
    ),
    "wind": (
        ("eastward_wind",),
        ("northward_wind",),
        ("u10", "uwnd", "u10m", "u"),
        ("v10", "vwnd", "v10m", "v"),
    ),
}
_LON = ("longitude", "lon", "nav_lon", "lon_rho", "xlong", "x_lon")
_LAT = ("latitude", "lat", "nav_lat", "lat_rho", "xlat", "y_lat")
_LEVEL = ("depth", "level", "lev", "z", "deptht", "height", "sigma", "siglay", "layer")


@dataclass(frozen=True)
class CFField:
    """East and north components read from a CF-NetCDF file, cut to the lake and the run.

    Attributes
    ----------
    lon, lat : numpy.ndarray
        Source coordinates in degrees: 1-D (nx,) and (ny,) increasing, or both 2-D (ny, nx)
        for a curvilinear grid (one row, (1, n), for the nodes of an unstructured mesh).
    u, v : numpy.ndarray
        Components in m/s, (nt, ny, nx); NaN where the file masks them.
    time_s : numpy.ndarray or None
        Seconds since the run's start of each layer (None for a field without time).
    names : tuple of str
        The file's variable names of u and v.
    path : pathlib.Path
        The file.
    notes : tuple of str
        What reading assumed (a unit not given).
    """

    lon: np.ndarray
    lat: np.ndarray
    u: np.ndarray
    v: np.ndarray
    time_s: np.ndarray | None
    names: tuple[str, str]
    path: Path
    notes: tuple[str, ...] = ()


def _find_variable(
    dataset,
    path: Path,
    what: str,
    given: str | None,
    standard: Sequence[str],
    common: Sequence[str],
    key: str,
):
    """Return the name of the variable named ``given``, or found by standard_name or name."""
    if given is not None:
        if given not in dataset.data_vars:
            raise ScenarioError(
                f"{path}: no variable {given!r} (drift.{key}); the file holds "
                f"{', '.join(map(str, dataset.data_vars)) or 'no variables'}"
            )
        return given
    for name, var in dataset.data_vars.items():
        if var.attrs.get("standard_name") in standard:
            return name
    lower = {str(name).lower(): name for name in dataset.data_vars}
    for name in common:
        if name in lower:
            return lower[name]
    raise ScenarioError(
        f"{path}: no {what} variable (standard_name {' or '.join(standard)}, or named "
        f"{', '.join(common)}); name it with drift.{key} (the file holds "
        f"{', '.join(map(str, dataset.data_vars)) or 'no variables'})"
    )


def cf_speed_unit(text: str) -> str:
    """Return a CF unit string ("m s-1", "cm s**-1", "knots") in :mod:`app.units`' form.

    Parameters
    ----------
    text : str
        The ``units`` attribute.

    Returns
    -------
    str
        Such as "m/s" or "cm/s", for :func:`app.units.unit_factor`.
    """
    unit = re.sub(r"\s+", " ", text.strip().lower().replace("**", "").replace("^", ""))
    match = re.fullmatch(r"([a-z]+) ?([a-z]+)-1", unit)
    return f"{match.group(1)}/{match.group(2)}" if match else unit


def _coordinate(dataset, var, names: Sequence[str], standard: str, path: Path):
    """Return the lon or lat coordinate of ``var``: by standard_name, units or name."""
    candidates = [dataset[c] for c in (*var.coords, *var.dims) if c in dataset.variables]
    candidates += [dataset[c] for c in dataset.coords if c not in var.coords]
    unit = "degrees_east" if standard == "longitude" else "degrees_north"
    for test in (
        lambda c: c.attrs.get("standard_name") == standard,
        lambda c: c.attrs.get("units", "").lower() in (unit, unit.replace("_", "")),
        lambda c: str(c.name).lower() in names,
    ):
        for c in candidates:
            if test(c) and set(c.dims) <= set(var.dims) and c.ndim in (1, 2):
                return c
    raise ScenarioError(
        f"{path}: {var.name} has no {standard} coordinate (standard_name {standard!r} or "
        f"units {unit!r}); the file must give lon and lat in degrees"
    )


def _seconds_from(values: np.ndarray, start: datetime) -> np.ndarray:
    """Seconds since ``start`` of decoded CF times (numpy datetime64 or cftime objects).

    CF times without a zone are UTC; a ``start`` without a zone is taken to be UTC too.
    """
    if start.tzinfo is not None:
        start = start.astimezone(UTC).replace(tzinfo=None)
    if np.issubdtype(values.dtype, np.datetime64):
        return (values - np.datetime64(start, "ns")) / np.timedelta64(1, "s")
    return np.array(
        [
            (when - type(when)(*start.timetuple()[:6], calendar=when.calendar)).total_seconds()
            for when in values.ravel()
        ],
        dtype=float,
    )


def _is_time_axis(coordinate) -> bool:
    """Return whether a coordinate says it is time (CF standard_name, axis or name)."""
    attrs = coordinate.attrs
    return (
        attrs.get("standard_name") == "time"
        or attrs.get("axis") == "T"
        or str(coordinate.name).lower() in ("time", "valid_time", "ocean_time", "t")
    )


def _shown_time(value) -> str:
    """Return a decoded CF time as ISO text."""
    if isinstance(value, np.datetime64):
        return str(np.datetime_as_string(value, unit="s"))
    return value.isoformat()


def _axis_keep(axis: np.ndarray, lo: float, hi: float) -> slice:
    """Return the index range of a monotonic axis over [lo, hi], and one point beyond."""
    below, above = axis < lo, axis > hi
    keep = ~below & ~above
    if below.any():
        keep[int(np.argmax(np.where(below, axis, -np.inf)))] = True
    if above.any():
        keep[int(np.argmin(np.where(above, axis, np.inf)))] = True
    index = np.flatnonzero(keep)
    return slice(int(index.min()), int(index.max()) + 1)


def _outside(lon: np.ndarray, lat: np.ndarray, box: tuple[float, ...], path: Path):
    """Return the error for a grid that does not overlap the lake's box."""
    return ScenarioError(
        f"{path}: the grid (lon {np.nanmin(lon):g} to {np.nanmax(lon):g}, lat "
        f"{np.nanmin(lat):g} to {np.nanmax(lat):g}) does not overlap the lake (lon "
        f"{box[0]:.4g} to {box[1]:.4g}, lat {box[2]:.4g} to {box[3]:.4g}); check its lon "
        "and lat"
    )


def _near_box(lon: np.ndarray, lat: np.ndarray, box: tuple[float, ...], path: Path):
    """Return the indices of a mesh's nodes near the box (half its size around it)."""
    pad = max(box[1] - box[0], box[3] - box[2], 0.05)
    near = (lon >= box[0] - pad) & (lon <= box[1] + pad)
    near &= (lat >= box[2] - pad) & (lat <= box[3] + pad)
    if near.sum() < 3:
        raise _outside(lon, lat, box, path)
    return np.flatnonzero(near)


def _box_2d(lon: np.ndarray, lat: np.ndarray, box: tuple[float, ...], path: Path):
    """Row and column ranges of a curvilinear grid's points near the box (a cell's margin)."""
    cell = max(
        float(np.nanmax(np.hypot(*(np.diff(c, axis=a) for c in (lon, lat))))) for a in (0, 1)
    )
    lo_lon, hi_lon, lo_lat, hi_lat = box
    near = (lon >= lo_lon - cell) & (lon <= hi_lon + cell)
    near &= (lat >= lo_lat - cell) & (lat <= hi_lat + cell)
    if not near.any():
        raise _outside(lon, lat, box, path)
    rows, cols = np.flatnonzero(near.any(axis=1)), np.flatnonzero(near.any(axis=0))
    return (
        slice(max(int(rows.min()) - 1, 0), int(rows.max()) + 2),
        slice(max(int(cols.min()) - 1, 0), int(cols.max()) + 2),
    )


def read_cf_field(
    path: str | Path,
    kind: str,
    *,
    start: datetime,
    duration: float,
    box: tuple[float, float, float, float],
    names: tuple[str | None, str | None] = (None, None),
    level: int | None = None,
    speed_unit: str | None = None,
    keys: tuple[str, str] = ("u", "v"),
) -> CFField:
    """Read the east and north components of a CF-NetCDF field over the lake and the run.

    The file is opened lazily (xarray, netCDF4 engine): only the lake's box (with one
    source cell around it) and the run's period (with the samples either side) are loaded.
    Variables are found by CF ``standard_name``, else by common names (:data:`CF_NAMES`),
    unless ``names`` gives them; the unit comes from their ``units`` attribute (m s-1,
    cm s-1, knots, ...); times are decoded by xarray (CF calendars), CF times being UTC.
    Coordinates may be 1-D lon and lat axes, 2-D curvilinear lon/lat, or 1-D lon/lat on one
    dimension (an unstructured mesh's nodes, as FVCOM writes them).

    Parameters
    ----------
    path : str or pathlib.Path
        The ``.nc`` file.
    kind : {"current", "wind"}
        Which variables to look for, and the speed limit (:data:`app.units.MAX_DRIFT_SPEED`
        or :data:`app.units.MAX_WIND_SPEED`).
    start : datetime
        The run's time 0.
    duration : float
        The run's length in seconds.
    box : tuple of float
        (lon_min, lon_max, lat_min, lat_max) of the lake grid.
    names : pair of str or None, optional
        The variables' names, when given in the scenario.
    level : int, optional
        Index along a depth or level axis; needed when there are several levels.
    speed_unit : str, optional
        The unit of variables without a ``units`` attribute (default m/s, noted).
    keys : pair of str, optional
        The scenario keys that name the variables, for messages.

    Returns
    -------
    CFField
        Components in m/s, cut to the box and the period.

    Raises
    ------
    ScenarioError
        When the file is missing or unreadable, a variable, coordinate or level is missing
        or ambiguous, its unit is not a speed, its times miss the run, its grid misses the
        lake, or a value is beyond any current or wind.
    """
    import xarray as xr

    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"NetCDF file {str(path)!r} not found")
    try:
        dataset = xr.open_dataset(path, engine="netcdf4")
    except (OSError, ValueError, TypeError, KeyError) as error:
        raise ScenarioError(
            f"cannot read NetCDF file {str(path)!r}: {error}; give a CF-NetCDF file"
        ) from None
    with dataset:
        east_std, north_std, east, north = CF_NAMES[kind]
        uname = _find_variable(
            dataset, path, f"eastward {kind}", names[0], east_std, east, keys[0]
        )
        vname = _find_variable(
            dataset, path, f"northward {kind}", names[1], north_std, north, keys[1]
        )
        uvar, vvar = dataset[uname], dataset[vname]
        if uvar.dims != vvar.dims:
            raise ScenarioError(
                f"{path}: {uname} has dimensions {uvar.dims}, {vname} {vvar.dims}; they "
                "must be on the same grid"
            )
        lon = _coordinate(dataset, uvar, _LON, "longitude", path)
        lat = _coordinate(dataset, uvar, _LAT, "latitude", path)
        index, time_s, time_notes = {}, None, ()
        for dim in uvar.dims:
            if dim in lon.dims or dim in lat.dims:
                continue
            values = dataset[dim].values if dim in dataset.variables else None
            if values is not None and (
                np.issubdtype(values.dtype, np.datetime64) or values.dtype == object
            ):
                time_s = _seconds_from(values, start)
                if time_s.size > 1 and (np.diff(time_s) <= 0).any():
                    raise ScenarioError(f"{path}: the times along {dim!r} must increase")
                shown = (_shown_time(values[0]), _shown_time(values[-1]))
                note = check_times(time_s, duration, str(path), shown)
                time_notes = (note,) if note else ()
                k0 = int(np.searchsorted(time_s, 0.0, side="right")) - 1
                k1 = int(np.searchsorted(time_s, duration, side="left"))
                pick = slice(max(k0, 0), min(k1, time_s.size - 1) + 1)
                index[dim], time_s = pick, time_s[pick]
            elif values is not None and _is_time_axis(dataset[dim]):
                raise ScenarioError(
                    f"{path}: the times along {dim!r} are not CF times (units "
                    f"{dataset[dim].attrs.get('units', 'none')!r}); give them units such as "
                    "'hours since 2021-05-30 00:00:00'"
                )
            elif uvar.sizes[dim] == 1:
                index[dim] = 0
            elif level is None:
                raise ScenarioError(
                    f"{path}: {uname} has {uvar.sizes[dim]} levels along {dim!r}; choose "
                    "one with drift.level (0 is the first)"
                )
            elif level >= uvar.sizes[dim]:
                raise ScenarioError(
                    f"{path}: drift.level = {level}, but {dim!r} has {uvar.sizes[dim]} "
                    f"levels (0 to {uvar.sizes[dim] - 1})"
                )
            else:
                index[dim] = level
        lon_v, lat_v = np.asarray(lon.values, float), np.asarray(lat.values, float)
        wrap = np.nanmax(lon_v) > 180.0
        lo_lon, hi_lon = (np.mod(box[0], 360.0), np.mod(box[1], 360.0)) if wrap else box[:2]
        lo_lon, hi_lon = min(lo_lon, hi_lon), max(lo_lon, hi_lon)
        mesh = lon.ndim == 1 and lon.dims == lat.dims  # an unstructured mesh's nodes
        if mesh:
            near = _near_box(lon_v, lat_v, (lo_lon, hi_lon, *box[2:]), path)
            index[lon.dims[0]] = near
            lon_v, lat_v = lon_v[near][None], lat_v[near][None]
            order = lon.dims
        elif lon.ndim == 1 and lat.ndim == 1:
            index[lon.dims[0]] = _axis_keep(lon_v, lo_lon, hi_lon)
            index[lat.dims[0]] = _axis_keep(lat_v, box[2], box[3])
            lon_v, lat_v = lon_v[index[lon.dims[0]]], lat_v[index[lat.dims[0]]]
            order = (lat.dims[0], lon.dims[0])
        else:
            if lon.dims != lat.dims or lon.ndim != 2:
                raise ScenarioError(
                    f"{path}: lon {lon.dims} and lat {lat.dims} must both be 1-D or both "
                    "2-D on the same dimensions"
                )
            rows, cols = _box_2d(lon_v, lat_v, (lo_lon, hi_lon, *box[2:]), path)
            index.update({lon.dims[0]: rows, lon.dims[1]: cols})
            lon_v, lat_v = lon_v[rows, cols], lat_v[rows, cols]
            order = lon.dims
        dims = [d for d in uvar.dims if d not in order and not np.isscalar(index.get(d, 0))]
        try:
            u, v = (
                np.asarray(var.isel(index).transpose(*dims, *order).values, dtype=float)
                for var in (uvar, vvar)
            )
        except (OSError, RuntimeError, ValueError) as error:
            raise ScenarioError(f"{path}: cannot read {uname} and {vname}: {error}") from None
        units_attr = [var.attrs.get("units") for var in (uvar, vvar)]
    notes = list(time_notes)
    factors = []
    for name, unit in zip((uname, vname), units_attr, strict=True):
        if unit is None:
            notes.append(
                f"{path}: {name} has no units attribute; taken to be in {speed_unit or 'm/s'}"
            )
        factors.append(
            units.unit_factor(
                cf_speed_unit(unit or speed_unit or "m/s"), "speed", name=f"{path}: {name} units"
            )
        )
    if mesh:  # one row of points
        u, v = u[..., None, :], v[..., None, :]
    u, v = (a[None] if a.ndim == 2 else a for a in (u, v))
    if lon_v.ndim == 1:
        if lon_v.size > 1 and lon_v[0] > lon_v[-1]:
            lon_v, u, v = lon_v[::-1], u[..., ::-1], v[..., ::-1]
        if lat_v.size > 1 and lat_v[0] > lat_v[-1]:
            lat_v, u, v = lat_v[::-1], u[..., ::-1, :], v[..., ::-1, :]
    limit = units.MAX_DRIFT_SPEED if kind == "current" else units.MAX_WIND_SPEED
    for name, values, factor, unit in zip(
        (uname, vname), (u, v), factors, units_attr, strict=True
    ):
        bad = np.argwhere(np.abs(values * factor) > limit)  # NaN (masked) is not checked
        if bad.size:
            k, j, i = (int(n) for n in bad[0])
            where = (lon_v[i], lat_v[j]) if lon_v.ndim == 1 else (lon_v[j, i], lat_v[j, i])
            when = "" if time_s is None else f" at {time_s[k]:g} s after the start"
            raise ScenarioError(
                f"{path}: {name} = {values[k, j, i]:g} {unit or speed_unit or 'm/s'} (lon "
                f"{where[0]:g}, lat {where[1]:g}{when}) is a {kind} of "
                f"{abs(values[k, j, i]) * factor:g} m/s, beyond any ({limit:g} m/s); check "
                "its units attribute, or mark missing data with _FillValue"
            )
    return CFField(
        lon_v, lat_v, factors[0] * u, factors[1] * v, time_s, (uname, vname), path, tuple(notes)
    )


def _curvilinear(field: CFField, lon: np.ndarray, lat: np.ndarray, water: np.ndarray):
    """Linear interpolation from a curvilinear grid's points to the lake's water points.

    The grid's points are triangulated (Delaunay, in degrees with longitude scaled by the
    cosine of the latitude); a lake point takes the linear mix of its triangle's corners
    that have data, so masked cells stay missing and no value is carried across them.
    Points outside the grid take the nearest grid point's value.
    """
    from scipy.spatial import Delaunay, QhullError, cKDTree

    lat0 = float(np.mean(lat[water]))
    scale = np.cos(np.radians(lat0))
    ok = np.isfinite(field.lon) & np.isfinite(field.lat)
    source = np.column_stack([field.lon[ok] * scale, field.lat[ok]])
    target = np.column_stack([lon[water] * scale, lat[water]])
    try:
        triangles = Delaunay(source)
    except (QhullError, ValueError):
        raise ScenarioError(
            f"{field.path}: the grid's points near the lake do not span an area (fewer than 3, "
            "or all in a line); check its lon and lat"
        ) from None
    simplex = triangles.find_simplex(target)
    inside = simplex >= 0
    affine = triangles.transform[simplex]
    b = np.einsum("nij,nj->ni", affine[:, :2], target - affine[:, 2])
    weights = np.column_stack([b, 1.0 - b.sum(axis=1)])
    corners = triangles.simplices[simplex]
    nearest = cKDTree(source).query(target)[1]
    out = []
    for values in (field.u, field.v):
        layers = np.full((len(values), *lon.shape), np.nan)
        for k, layer in enumerate(values):
            at = layer[ok]
            mixed = at[corners]
            valid = np.isfinite(mixed)
            total = (weights * valid).sum(axis=1)
            with np.errstate(invalid="ignore", divide="ignore"):
                linear = (weights * np.where(valid, mixed, 0.0)).sum(axis=1) / total
            layers[k][water] = np.where(
                inside, np.where(total > 1e-9, linear, np.nan), at[nearest]
            )
        out.append(layers)
    return out, inside


def sample_cf_on_lake(
    field: CFField, lon: np.ndarray, lat: np.ndarray, water: np.ndarray, *, assumed: str
) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """Put a CF field on the lake grid, refusing one that misses it; note what is assumed.

    A field on 1-D lon/lat is interpolated bilinearly as :func:`sample_on_lake` does; a
    curvilinear one or a mesh linearly on the triangles of its points. Either way only
    source points with data count, so masked cells stay missing: where none of a lake
    point's neighbours has data, ``assumed`` (0) stands, with a note.

    Parameters
    ----------
    field : CFField
        The field.
    lon, lat : numpy.ndarray
        The lake grid's points, (ny, nx).
    water : numpy.ndarray of bool
        Which of them are water.
    assumed : str
        What stands where the field has no data ("no drift").

    Returns
    -------
    u, v : numpy.ndarray
        (nt, ny, nx) in m/s, or (ny, nx) for a field without time; 0 where there is no
        data.
    notes : tuple of str
        Where the field covers only part of the lake, or has no data over part of it.

    Raises
    ------
    ScenarioError
        When the field does not overlap the lake's water, or has no data on it at all.
    """
    wrap = np.nanmax(field.lon) > 180.0
    lon = np.mod(lon, 360.0) if wrap else lon
    if field.lon.ndim == 1:
        grid = LonLatGrid(
            field.lon,
            field.lat,
            dict(zip(field.names, (field.u, field.v), strict=True)),
            field.time_s,
            field.path,
        )
        if field.lon.size < 2 or field.lat.size < 2:
            _refuse_outside(field.path, *_reach(grid, lon, lat, water))
            raise ScenarioError(
                f"{field.path}: the grid has {field.lon.size} x {field.lat.size} points over "
                "the lake; a field needs 2 or more of each around it"
            )
        (u, found), (v, _) = (
            sample_on_lake(grid, key, lon, lat, water, assumed=assumed) for key in field.names
        )
    else:
        span = (
            f"lon {np.nanmin(field.lon):g} to {np.nanmax(field.lon):g}, lat "
            f"{np.nanmin(field.lat):g} to {np.nanmax(field.lat):g}"
        )
        (u, v), inside = _curvilinear(field, lon, lat, water)
        _refuse_outside(field.path, inside, span, lon[water], lat[water])
        u, found = _on_lake(field.path, field.names[0], u, water, inside, span, assumed)
        v, _ = _on_lake(field.path, field.names[1], v, water, inside, span, assumed)
    return (u[0], v[0], found) if field.time_s is None else (u, v, found)


def rotate_clockwise(ux, uy, degrees: float):
    """Return a vector (east, north) turned clockwise (to the right) by ``degrees``.

    Parameters
    ----------
    ux, uy : float or numpy.ndarray
        East and north components.
    degrees : float
        Angle, clockwise positive.

    Returns
    -------
    tuple
        The turned (ux, uy).
    """
    a = np.radians(degrees)
    return ux * np.cos(a) + uy * np.sin(a), -ux * np.sin(a) + uy * np.cos(a)


class CombinedDrift:
    """The sum of drifts (a current and a wind), as a callable ``drift(t) -> (ux, uy)``.

    Parameters
    ----------
    parts : sequence
        Each a pair (ux, uy) or a callable ``drift(t) -> (ux, uy)``.
    """

    def __init__(self, parts: Sequence[DriftArg]) -> None:
        self.parts = tuple(parts)

    def __call__(self, t: float):
        """Return the summed drift (ux, uy) in m/s at ``t`` seconds."""
        pairs = [part(t) if callable(part) else part for part in self.parts]
        return sum(p[0] for p in pairs), sum(p[1] for p in pairs)

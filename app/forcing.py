"""Readers of outside forcing data: wind station series and gridded fields on lon/lat.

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
from datetime import datetime
from pathlib import Path

import numpy as np
from scipy.interpolate import RegularGridInterpolator

import gis
from app import units
from app.errors import ScenarioError

__all__ = [
    "COMPASS",
    "DriftArg",
    "GriddedDrift",
    "LonLatGrid",
    "StationDrift",
    "StationSeries",
    "read_lonlat_grid",
    "check_speeds",
    "check_times",
    "read_station_csv",
    "sample_lonlat_grid",
    "sample_on_lake",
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


def wind_drift(wind_speed, wind_from_deg, factor: float = 0.03):
    """Return the surface drift (east, north) that a wind causes.

    Parameters
    ----------
    wind_speed : float or numpy.ndarray
        Wind speed in m/s.
    wind_from_deg : float or numpy.ndarray
        Direction the wind blows from, degrees clockwise from north.
    factor : float, optional
        Drift speed as a fraction of the wind speed (about 3 % for floating material).

    Returns
    -------
    tuple
        (ux, uy) in m/s.
    """
    return towards_vector(
        factor * np.asarray(wind_speed, dtype=float),
        np.asarray(wind_from_deg, dtype=float) + 180.0,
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
    """

    def __init__(self, series: StationSeries, start: datetime, factor: float = 0.03) -> None:
        self.series = series
        self.t = _seconds_since(series.times, start)
        self.ux, self.uy = wind_drift(series.speed, series.direction, factor)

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
    # gis reads ESRI ASCII grids (header, NODATA, north-first rows); here it must be lon/lat
    raster = gis.read_dem(path)
    if not raster.crs.is_geographic:
        raise ScenarioError(
            f"{path}: the grid is in {raster.crs.name}; give it in lon/lat degrees (WGS84)"
        )
    for key, value in (("xllcorner", raster.x0), ("yllcorner", raster.y0)):
        if not np.isfinite(value):
            raise ScenarioError(f"{path}: the header's {key} is {value}; give it in degrees")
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
            out.append(np.where(weight > 1e-9,
                                interpolate(np.where(valid, layer, 0.0)) / weight, fill))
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
    wlon, wlat = _wrap(grid, lon)[water], lat[water]
    inside = (wlon >= grid.lon[0]) & (wlon <= grid.lon[-1])
    inside &= (wlat >= grid.lat[0]) & (wlat <= grid.lat[-1])
    span = f"lon {grid.lon[0]:g} to {grid.lon[-1]:g}, lat {grid.lat[0]:g} to {grid.lat[-1]:g}"
    if not inside.any():
        raise ScenarioError(
            f"{grid.path}: the grid ({span}) does not overlap the lake (lon "
            f"{wlon.min():.4g} to {wlon.max():.4g}, lat {wlat.min():.4g} to {wlat.max():.4g}); "
            "check its lon and lat"
        )
    values = sample_lonlat_grid(grid, key, lon, lat, fill=np.nan)
    layers = values.reshape(-1, *lon.shape)[:, water]
    missing = ~np.isfinite(layers).any(axis=0)
    if missing.all():
        raise ScenarioError(
            f"{grid.path}: {key} has no data (NaN or NODATA) anywhere on the lake's water; "
            "check the file"
        )
    notes = []
    if not inside.all():
        notes.append(
            f"{grid.path} ({span}) covers {100 * inside.mean():.0f}% of the lake's water; "
            "beyond it the nearest edge value is held"
        )
    if missing.any():
        notes.append(
            f"{grid.path}: {key} has no data over {100 * missing.mean():.0f}% of the lake's "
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

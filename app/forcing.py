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
    "read_station_csv",
    "sample_lonlat_grid",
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
    """

    times: tuple[datetime, ...]
    speed: np.ndarray
    direction: np.ndarray


def read_station_csv(path: str | Path, *, speed_unit: str = "m/s") -> StationSeries:
    """Read a wind station CSV: one row per sample with time, speed and direction.

    The header names the columns (``time``/``datetime``/``timestamp``, ``speed``/``ws``,
    ``direction``/``wd``/``dir``; case does not matter, and a unit in brackets such as
    ``speed (km/h)`` overrides ``speed_unit``). Times are ISO 8601 date-times; directions are
    degrees or compass points ("NE", "SSW"), the way the wind blows from. Rows with an
    empty or non-numeric speed or direction (sensor gaps, "calm", "variable") are skipped.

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
        When the file is missing, a column is missing, a time does not parse, times do not
        increase, or fewer than one usable row remains.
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
    times, speed, direction = [], [], []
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
        if not (np.isfinite(s) and np.isfinite(d)) or s < 0:
            continue
        times.append(when)
        speed.append(s * factor)
        direction.append(d % 360.0)
    if not times:
        raise ScenarioError(f"{path}: no row has a usable speed and direction")
    try:
        steps = [(b - a).total_seconds() for a, b in zip(times, times[1:], strict=False)]
    except TypeError:
        raise ScenarioError(f"{path}: times mix zones given and not given") from None
    if any(step <= 0 for step in steps):
        raise ScenarioError(f"{path}: times must increase from row to row")
    return StationSeries(tuple(times), np.array(speed), np.array(direction))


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
    """

    lon: np.ndarray
    lat: np.ndarray
    values: dict[str, np.ndarray]
    time_s: np.ndarray | None = None


def _read_asc(path: Path) -> LonLatGrid:
    # gis reads ESRI ASCII grids (header, NODATA, north-first rows); here it must be lon/lat
    raster = gis.read_dem(path)
    if not raster.crs.is_geographic:
        raise ScenarioError(
            f"{path}: the grid is in {raster.crs.name}; give it in lon/lat degrees (WGS84)"
        )
    ny, nx = raster.values.shape
    lon = raster.x0 + raster.dx * np.arange(nx)
    lat = raster.y0 + raster.dy * np.arange(ny)
    return LonLatGrid(lon, lat, {"value": raster.values})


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
    want = (lat.size, lon.size) if time_s is None else (time_s.size, lat.size, lon.size)
    for key, value in arrays.items():
        if value.shape != want:
            raise ScenarioError(f"{path}: {key} has shape {value.shape}, expected {want}")
    return LonLatGrid(lon, lat, arrays, time_s)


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

    Points outside the grid take the nearest edge value; NaN (no data) becomes ``fill``.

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
    pts = np.stack(
        [
            np.clip(lat, grid.lat[0], grid.lat[-1]).ravel(),
            np.clip(lon, grid.lon[0], grid.lon[-1]).ravel(),
        ],
        axis=-1,
    )
    layers = values if values.ndim == 3 else values[None]
    out = np.stack(
        [
            RegularGridInterpolator((grid.lat, grid.lon), layer, bounds_error=False)(pts)
            for layer in layers
        ]
    ).reshape(len(layers), *np.shape(lon))
    out = np.where(np.isfinite(out), out, fill)
    return out if values.ndim == 3 else out[0]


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

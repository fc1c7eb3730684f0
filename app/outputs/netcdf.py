"""CF-NetCDF files of fields on the lake grid, through xarray (``fields.nc``, ``probability.nc``).

A file holds variables on ``(time, y, x)`` (or ``(y, x)``) with the CF conventions that
xarray, Panoply, QGIS and GDAL read: projected ``x``/``y`` coordinates in metres, 2-D
``lon``/``lat`` auxiliary coordinates, ``time`` as "seconds since" the run's start, and a
``crs`` grid-mapping variable for the lake's azimuthal equidistant projection (CF attributes
from pyproj, plus ``crs_wkt`` and GDAL's ``spatial_ref``).
"""

from __future__ import annotations

from collections.abc import Mapping
from datetime import datetime
from pathlib import Path

import numpy as np
import xarray as xr

import gis
from app._atomic import atomic_path

__all__ = ["grid_dataset", "write_grid_series"]

Variable = tuple[np.ndarray, Mapping[str, str]]


def grid_dataset(
    variables: Mapping[str, Variable],
    *,
    projection: gis.Projection,
    spacing: tuple[float, float],
    origin: tuple[float, float],
    times_s: np.ndarray | None = None,
    start: datetime | None = None,
    title: str = "",
) -> xr.Dataset:
    """Return a CF dataset of fields on the lake grid.

    Parameters
    ----------
    variables : mapping of str to (ndarray, dict)
        Each name's array, shaped (nt, ny, nx) along ``times_s`` or (ny, nx), row 0 the
        southernmost (the grid's order), and its attributes (``units``, ``long_name``,
        ``standard_name`` where CF has one).
    projection : gis.Projection
        The lake's projection.
    spacing, origin : pair of float
        The grid's (dx, dy) and point [0, 0], in metres.
    times_s : ndarray, optional
        Seconds since ``start`` of the time axis.
    start : datetime, optional
        Time 0; needed with ``times_s``.
    title : str, optional
        The file's title.

    Returns
    -------
    xarray.Dataset
        Float32 variables (NaN as the fill value), coordinates and the grid mapping.
    """
    first = next(iter(variables.values()))[0]
    ny, nx = first.shape[-2:]
    x = origin[0] + spacing[0] * np.arange(nx)
    y = origin[1] + spacing[1] * np.arange(ny)
    lon, lat = projection.inverse(*np.meshgrid(x, y))
    crs = projection.crs
    mapping = {**crs.to_cf(), "crs_wkt": crs.to_wkt(), "spatial_ref": crs.to_wkt()}
    coords = {
        "x": ("x", x, {"standard_name": "projection_x_coordinate", "units": "m",
                       "long_name": "x (east) in the lake's projection"}),
        "y": ("y", y, {"standard_name": "projection_y_coordinate", "units": "m",
                       "long_name": "y (north) in the lake's projection"}),
        "lon": (("y", "x"), np.asarray(lon), {"standard_name": "longitude",
                                              "units": "degrees_east"}),
        "lat": (("y", "x"), np.asarray(lat), {"standard_name": "latitude",
                                              "units": "degrees_north"}),
    }
    if times_s is not None:
        if start is None:
            raise ValueError("a time axis needs its start")
        coords["time"] = ("time", np.asarray(times_s, dtype=float),
                          {"standard_name": "time", "long_name": "time since the start",
                           "units": f"seconds since {start.isoformat(sep=' ')}",
                           "calendar": "proleptic_gregorian"})
    data = {}
    for name, (values, attrs) in variables.items():
        values = np.asarray(values, dtype=np.float32)
        dims = ("time", "y", "x") if values.ndim == 3 else ("y", "x")
        data[name] = (dims, values, {**attrs, "grid_mapping": "crs"})
    dataset = xr.Dataset(data, coords=coords)
    dataset["crs"] = xr.DataArray(np.int32(0), attrs=mapping)
    dataset.attrs.update(Conventions="CF-1.8", title=title, source="bloomfront")
    return dataset


def write_grid_series(path: str | Path, variables: Mapping[str, Variable], **grid) -> None:
    """Write :func:`grid_dataset` as NetCDF-4 through a temporary name.

    Parameters
    ----------
    path : str or pathlib.Path
        The ``.nc`` file.
    variables : mapping of str to (ndarray, dict)
        As for :func:`grid_dataset`.
    **grid
        The other arguments of :func:`grid_dataset`.
    """
    dataset = grid_dataset(variables, **grid)
    encoding = {name: {"zlib": True, "complevel": 4, "_FillValue": np.float32(np.nan)}
                for name in variables}
    # the time axis is already in CF's numbers: written as they are, decoded on reading
    if "time" in dataset.coords:
        encoding["time"] = {"dtype": "float64"}
    with atomic_path(path) as tmp:
        dataset.to_netcdf(tmp, engine="netcdf4", encoding=encoding)

"""Terrain: a surface of the land around the lake, in the grid's projected metres."""

from __future__ import annotations

from os import PathLike
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy import ndimage

from ._crs import from_lonlat
from ._dem import DEM, HEIGHT_RANGE, read_dem
from ._errors import GISError
from .projection import Projection, check_projection
from .rasterize import grid_origin, grid_spacing

if TYPE_CHECKING:
    import pyvista as pv

__all__ = ["MIN_LAND_HEIGHT", "fill_missing", "land_heights", "synthetic_relief", "terrain"]

#: The lowest land height above the lake surface, metres (before exaggeration).
MIN_LAND_HEIGHT = 0.5
_FILL_SWEEPS = 20


def synthetic_relief(
    solid: np.ndarray, spacing: float | tuple[float, float], *, height: float = 40.0
) -> np.ndarray:
    """Compute a deterministic relief rising from the shore (metres above lake level).

    ``h = height * (1 - exp(-d / L)) * (1 + 0.25 w)``, with ``d`` the distance from the
    nearest water cell, ``L`` a twentieth of the grid's larger side and ``w`` a fixed sum
    of sines in x and y (-1..1): low near the shore, rolling hills further inland. The
    same grid always gives the same relief.

    Parameters
    ----------
    solid : numpy.ndarray
        bool (ny, nx), True on land.
    spacing : float or (float, float)
        Cell size in metres.
    height : float
        The hills' typical height in metres (default 40).

    Returns
    -------
    numpy.ndarray
        float64 (ny, nx): 0 on water, > 0 on land.

    Raises
    ------
    GISError
        When ``spacing`` is not one or two positive numbers.
    """
    solid = np.asarray(solid, bool)
    dx, dy = grid_spacing(spacing, "synthetic_relief")
    ny, nx = solid.shape
    if solid.all():
        d = np.full(solid.shape, np.inf)
    else:
        d = ndimage.distance_transform_edt(solid, sampling=(dy, dx))
    scale = max(nx * dx, ny * dy) / 20.0
    y, x = np.mgrid[0:ny, 0:nx]
    u, v = x * dx / scale, y * dy / scale
    w = (np.sin(1.3 * u + 0.4) * np.cos(0.9 * v - 0.3) + 0.5 * np.sin(2.7 * u + 1.9 * v)) / 1.5
    h = height * (1.0 - np.exp(-d / scale)) * (1.0 + 0.25 * w)
    return np.where(solid, h, 0.0)


def fill_missing(z: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Fill ``z`` where it is not ``valid`` smoothly from the valid values, without streaks.

    The push-pull scheme of Gortler et al. (1996, "The Lumigraph"): the values are pulled
    down a pyramid of half resolutions (weighted tent averages, a cell's weight capped at
    1), then pushed back up, each level's missing part taken from the bilinear upsampling
    of the coarser one. Near data the fill follows it; far from it, it is a broad, smooth
    average; a few sweeps of Laplace's equation then smooth the seams. A nearest-value
    fill, by contrast, smears each edge value along straight lines (the streaks of a
    DEM's NODATA corner).

    Parameters
    ----------
    z : numpy.ndarray
        Values (ny, nx); those not ``valid`` are ignored.
    valid : numpy.ndarray
        bool (ny, nx), True where ``z`` holds data; at least one.

    Returns
    -------
    numpy.ndarray
        float64 (ny, nx): ``z`` where valid, the fill elsewhere.
    """
    valid = np.asarray(valid, bool)
    z = np.asarray(z, dtype=float)
    if valid.all():
        return z.copy()
    tent = np.outer([1.0, 2.0, 1.0], [1.0, 2.0, 1.0]) / 4.0  # sums to 4: a 2 x 2 block
    pyramid = [(np.where(valid, z, 0.0), valid.astype(float))]
    while min(pyramid[-1][0].shape) > 1 and not (pyramid[-1][1] > 0).all():
        v, w = pyramid[-1]
        ws = ndimage.convolve(w, tent, mode="constant")[::2, ::2]
        vs = ndimage.convolve(v * w, tent, mode="constant")[::2, ::2]
        pyramid.append((np.divide(vs, ws, out=np.zeros_like(vs), where=ws > 0), np.minimum(ws, 1)))
    v, w = pyramid[-1]
    v = np.where(w > 0, v, np.average(v, weights=w) if w.any() else 0.0)
    for fine, weight in reversed(pyramid[:-1]):
        rows, cols = np.indices(fine.shape) / 2.0  # fine cell i is coarse cell i / 2
        up = ndimage.map_coordinates(v, [rows, cols], order=1, mode="nearest")
        v = weight * fine + (1.0 - weight) * up
    # a few Jacobi sweeps of Laplace's equation on the missing cells smooth the seams
    missing = ~valid
    for _ in range(_FILL_SWEEPS):
        padded = np.pad(v, 1, mode="edge")
        around = padded[:-2, 1:-1] + padded[2:, 1:-1] + padded[1:-1, :-2] + padded[1:-1, 2:]
        v = np.where(missing, 0.25 * around, v)
    return np.where(valid, z, v)


def _as_dems(dem: Any) -> list[DEM]:
    items = dem if isinstance(dem, (list, tuple)) else [dem]
    for d in items:
        if not isinstance(d, (DEM, str, PathLike)):
            raise GISError(
                f"terrain: dem={d!r} is not a DEM; give the path of an ESRI ASCII grid, an "
                "SRTM .hgt tile or a GeoTIFF, a gis.DEM, or a list of them"
            )
    return [d if isinstance(d, DEM) else read_dem(d) for d in items]


def _check_heights(z: np.ndarray, lon: np.ndarray, lat: np.ndarray, dem: DEM) -> np.ndarray:
    """Return the heights ``z`` sampled from ``dem``, or raise where one is off the Earth's."""
    low, high = HEIGHT_RANGE
    with np.errstate(invalid="ignore"):
        bad = ~np.isnan(z) & ~((z >= low) & (z <= high))
    if bad.any():
        k = int(np.argmax(bad))
        raise GISError(
            f"{dem.source or 'DEM'}: height {z[k]:g} m near lon {lon[k]:.5f}, lat {lat[k]:.5f} "
            f"is beyond any on Earth ({low:g} to {high:g} m); mark missing data with the "
            "file's nodata value (NODATA_value in an ESRI grid, the GDAL nodata tag in a "
            "GeoTIFF), and give heights in metres"
        )
    return z


def _number(value: object, name: str, minimum: float, *, strict: bool) -> float:
    """``value`` as a finite float above (``strict``) or at ``minimum``, else a GISError."""
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        number = np.nan
    if not np.isfinite(number) or number < minimum or (strict and number == minimum):
        bound = f" {'above' if strict else 'at least'} {minimum:g}" if minimum > -np.inf else ""
        raise GISError(f"terrain: {name}={value!r} must be a finite number{bound}")
    return number


def land_heights(
    solid: np.ndarray,
    spacing: float | tuple[float, float],
    origin: tuple[float, float],
    projection: Projection,
    dem: Any,
    *,
    lake_level: float | None = None,
) -> np.ndarray:
    """Sample DEM(s) at the grid's points: metres above the lake level, 0 on water.

    Parameters
    ----------
    solid : numpy.ndarray
        bool (ny, nx), True on land.
    spacing : float or (float, float)
        Cell size in metres.
    origin : tuple of float
        Centre of cell ``[0, 0]`` in ``projection``.
    projection : Projection
        The grid's projection.
    dem : path, DEM or list of them
        Elevation data; where several overlap the first with data wins.
    lake_level : float, optional
        The lake's surface elevation in the DEM's datum; default the 5th percentile of
        the DEM heights on the shore (the land cells next to water).

    Returns
    -------
    numpy.ndarray
        float64 (ny, nx): land heights above the lake level (at least
        :data:`MIN_LAND_HEIGHT`, so land never sinks under the water surface; land with no
        data is filled smoothly from the land around it, :func:`fill_missing`), 0 on water.

    Raises
    ------
    GISError
        When a DEM cannot be read, holds heights outside :data:`gis._dem.HEIGHT_RANGE`
        (fill values, or not metres) where the grid samples it, or no DEM has data on the
        grid's land.
    """
    solid = np.asarray(solid, bool)
    dx, dy = grid_spacing(spacing, "land_heights")
    x0, y0 = grid_origin(origin, "land_heights")
    projection = check_projection(projection, "land_heights")
    ny, nx = solid.shape
    gx, gy = np.meshgrid(x0 + dx * np.arange(nx), y0 + dy * np.arange(ny))
    lon, lat = projection.inverse(gx, gy)
    z = np.full(solid.shape, np.nan)
    for d in _as_dems(dem):
        x, y = from_lonlat(lon, lat, d.crs, d.source)
        todo = np.isnan(z)
        z[todo] = _check_heights(d.sample(x[todo], y[todo]), lon[todo], lat[todo], d)
    land_data = solid & np.isfinite(z)
    if not land_data.any():
        raise GISError(
            "terrain: the DEM has no data on the land of this grid; give a DEM that covers "
            "the lake's surroundings, or leave dem out for a synthetic relief"
        )
    if lake_level is None:
        shore = solid & ndimage.binary_dilation(~solid) & np.isfinite(z)
        lake_level = (
            float(np.percentile(z[shore], 5)) if shore.any() else float(np.min(z[land_data]))
        )
    # land without data (a NODATA corner): a smooth fill from the land around it
    filled = fill_missing(z, land_data)
    h = np.maximum(filled - lake_level, MIN_LAND_HEIGHT)
    return np.where(solid, h, 0.0)


def terrain(
    solid: np.ndarray,
    spacing: float | tuple[float, float],
    origin: tuple[float, float] = (0.0, 0.0),
    projection: Projection | None = None,
    dem: str | PathLike[str] | DEM | list[Any] | None = None,
    exaggeration: float = 1.0,
    *,
    lake_level: float | None = None,
    height: float = 40.0,
) -> pv.StructuredGrid:
    """Build a pyvista surface of the land around the lake on the boundary grid.

    The surface has one point per grid point (``x = origin[0] + i dx``, ``y = origin[1] +
    j dy``, as the solver's grid) and ``z = height above lake level * exaggeration``: the
    water surface is ``z = 0``. Heights come from a DEM when one is given (ESRI ASCII grid,
    SRTM ``.hgt`` or GeoTIFF; nodata on land filled smoothly from the land around it), otherwise
    from :func:`synthetic_relief`.

    Parameters
    ----------
    solid : numpy.ndarray
        bool (ny, nx), True on land (from :func:`gis.rasterize`).
    spacing : float or (float, float)
        Cell size in metres.
    origin : tuple of float
        Centre of cell ``[0, 0]`` in metres.
    projection : Projection, optional
        The grid's projection; needed with ``dem``.
    dem : path, DEM or list of them, optional
        Elevation data (see :func:`gis.read_dem`).
    exaggeration : float
        Vertical exaggeration (default 1).
    lake_level : float, optional
        The lake surface in the DEM's datum (default: the 5th percentile of the shore).
    height : float
        Hill height of the synthetic relief, metres (default 40).

    Returns
    -------
    pyvista.StructuredGrid
        Dimensions (nx, ny, 1), x fastest; point data ``"elevation"`` (metres above lake
        level, not exaggerated) and ``"solid"`` (uint8).

    Raises
    ------
    GISError
        On bad arguments, or a DEM without a projection, without data on land, or with
        heights beyond any on Earth (fill values that no nodata marks).
    """
    import pyvista as pv

    solid = np.asarray(solid)
    if solid.ndim != 2 or solid.dtype != bool:
        raise GISError(
            f"terrain: solid must be a bool (ny, nx) array, not {solid.dtype} "
            f"of shape {solid.shape}"
        )
    dx, dy = grid_spacing(spacing, "terrain")
    origin = grid_origin(origin, "terrain")
    exaggeration = _number(exaggeration, "exaggeration", 0.0, strict=True)
    height = _number(height, "height", 0.0, strict=False)
    if lake_level is not None:
        lake_level = _number(lake_level, "lake_level", -np.inf, strict=False)
    if dem is not None:
        if projection is None:
            raise GISError(
                "terrain: a DEM needs the grid's projection to be placed; pass "
                "projection=Projection.for_outline(outline) (the one given to rasterize)"
            )
        projection = check_projection(projection, "terrain")
        h = land_heights(solid, (dx, dy), origin, projection, dem, lake_level=lake_level)
    else:
        h = synthetic_relief(solid, (dx, dy), height=height)
    ny, nx = solid.shape
    x = origin[0] + dx * np.arange(nx)
    y = origin[1] + dy * np.arange(ny)
    gx, gy = np.meshgrid(x, y)
    # StructuredGrid takes (nx, ny, 1) arrays and orders points x fastest, as ImageData
    grid = pv.StructuredGrid(gx.T[..., None], gy.T[..., None], (h * exaggeration).T[..., None])
    grid.point_data["elevation"] = h.ravel()
    grid.point_data["solid"] = solid.ravel().astype(np.uint8)
    return grid

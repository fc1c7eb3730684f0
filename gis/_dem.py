"""Digital elevation models through rasterio: GeoTIFFs, ESRI ASCII grids, SRTM ``.hgt`` tiles."""

from __future__ import annotations

from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np
import pyproj

from ._checks import check_path
from ._crs import WGS84
from ._errors import GISError
from ._raster import ESRI_ASCII_SUFFIXES, RASTER_SUFFIXES, read_raster

__all__ = ["DEM", "HEIGHT_RANGE", "read_dem"]

#: Heights in metres that land on Earth can have, with room to spare: the Dead Sea shore
#: is at -430 m, Everest at 8849 m. Beyond them a DEM value is a fill value or not metres.
HEIGHT_RANGE = (-500.0, 9000.0)

_DEM_SUFFIXES = (".hgt", *ESRI_ASCII_SUFFIXES, *RASTER_SUFFIXES)


@dataclass(frozen=True, eq=False)
class DEM:
    """A node-registered elevation grid.

    Attributes
    ----------
    values : numpy.ndarray
        float64 (nrows, ncols) metres; row 0 is the SOUTH row; NaN where there is no data.
    x0, y0 : float
        Coordinates of node ``[0, 0]`` (south-west) in ``crs``.
    dx, dy : float
        Node spacing (positive) in ``crs`` units.
    crs : pyproj.CRS
        The CRS of the nodes (EPSG:4326 for lon/lat).
    source : str
        The file.
    rotation : tuple of float, optional
        For a rotated grid, the affine ``(a, b, d, e)`` of a step along a row and a column:
        node ``[j, i]`` is at ``(x0 + a i + b j, y0 + d i + e j)``; ``dx``, ``dy`` are then
        the steps' lengths. None for a north-up grid (``a = dx``, ``e = dy``).
    """

    values: np.ndarray
    x0: float
    y0: float
    dx: float
    dy: float
    crs: pyproj.CRS
    source: str = ""
    rotation: tuple[float, float, float, float] | None = None

    def sample(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Bilinear elevation at points in ``crs``, over the valid neighbours only.

        Parameters
        ----------
        x, y : numpy.ndarray
            Coordinates in the DEM's CRS.

        Returns
        -------
        numpy.ndarray
            Metres; NaN off the grid (or at non-finite points) or where all four
            neighbours have no data.
        """
        a, b, d, e = self.rotation or (self.dx, 0.0, 0.0, self.dy)
        ox, oy = np.asarray(x, float) - self.x0, np.asarray(y, float) - self.y0
        det = a * e - b * d
        fx, fy = (e * ox - b * oy) / det, (-d * ox + a * oy) / det
        off = ~(np.isfinite(fx) & np.isfinite(fy))
        fx, fy = np.where(off, -2.0, fx), np.where(off, -2.0, fy)  # off the grid
        ny, nx = self.values.shape
        i0 = np.floor(fx).astype(np.int64)
        j0 = np.floor(fy).astype(np.int64)
        tx, ty = fx - i0, fy - j0
        total = np.zeros(fx.shape)
        weight = np.zeros(fx.shape)
        for di, dj, w in (
            (0, 0, (1 - tx) * (1 - ty)),
            (1, 0, tx * (1 - ty)),
            (0, 1, (1 - tx) * ty),
            (1, 1, tx * ty),
        ):
            i, j = i0 + di, j0 + dj
            ok = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
            v = np.full(fx.shape, np.nan)
            v[ok] = self.values[j[ok], i[ok]]
            good = np.isfinite(v) & (w > 0)
            total[good] += w[good] * v[good]
            weight[good] += w[good]
        with np.errstate(invalid="ignore", divide="ignore"):
            out = total / weight
        inside = (fx >= -1e-9) & (fx <= nx - 1 + 1e-9) & (fy >= -1e-9) & (fy <= ny - 1 + 1e-9)
        out[~inside | (weight == 0)] = np.nan
        return out


def _dem_from_raster(path: Path) -> DEM:
    raster = read_raster(path)
    if raster.pixels.ndim != 2 or raster.transform is None:
        raise GISError(
            f"{path}: not a one-band georeferenced DEM (it has "
            f"{1 if raster.pixels.ndim == 2 else raster.pixels.shape[2]} band(s) and "
            f"{'a' if raster.transform else 'no'} geotransform); export the elevation band "
            "as a GeoTIFF"
        )
    values = raster.pixels.astype(np.float64)
    if raster.valid is not None:
        values[~raster.valid] = np.nan
    # row 0 south: the last file row becomes node row 0
    a, d, b, e, c, f = raster.transform
    h = values.shape[0]
    x0, y0 = c + b * (h - 1), f + e * (h - 1)
    rotation = None if (b, d) == (0, 0) and a > 0 > e else (a, -b, d, -e)
    return DEM(
        values[::-1].copy(),
        float(x0),
        float(y0),
        float(np.hypot(a, d)),
        float(np.hypot(b, e)),
        raster.crs or WGS84,
        str(path),
        rotation,
    )


def read_dem(path: str | PathLike[str]) -> DEM:
    """Read a DEM: a GeoTIFF, an ESRI ASCII grid (``.asc``) or an SRTM tile (``.hgt``).

    Every kind is read with rasterio (:func:`gis.read_raster`): one band, in any CRS,
    rotated or not, with nodata values and masks as NaN. ESRI grids are in the CRS of a
    ``.prj`` beside them, else lon/lat (EPSG:4326), with NODATA_value as NaN and
    ``xllcorner`` or ``xllcenter``; SRTM tiles are 1 or 3 arc-second lon/lat placed by their
    name, -32768 = no data. The values are not range-checked here (the reader serves other
    grids too); :func:`gis.terrain` refuses heights outside :data:`HEIGHT_RANGE`.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    DEM
        The elevation grid, row 0 south.

    Raises
    ------
    GISError
        When ``path`` is not a path, the file is missing or not a DEM of these kinds, or
        its header or georeference is damaged.
    """
    path = check_path(path, "a DEM (.asc, .hgt or .tif)", "read_dem: path")
    if not path.is_file():
        raise GISError(
            f"{path}: DEM file not found; give an ESRI ASCII grid (.asc), an SRTM tile (.hgt) "
            "or a GeoTIFF (.tif)"
        )
    if path.suffix.lower() not in _DEM_SUFFIXES:
        raise GISError(
            f"{path}: unknown DEM format {path.suffix.lower()!r}; give an ESRI ASCII grid "
            "(.asc), an SRTM tile (.hgt) or a GeoTIFF (.tif)"
        )
    return _dem_from_raster(path)

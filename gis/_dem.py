"""Digital elevation models: ESRI ASCII grids, SRTM ``.hgt`` tiles and rasters (rasterio)."""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np
import pyproj

from ._checks import check_path
from ._crs import WGS84, crs_from_prj
from ._errors import GISError
from ._raster import RASTER_SUFFIXES, read_raster

__all__ = ["DEM", "HEIGHT_RANGE", "read_dem"]

#: Heights in metres that land on Earth can have, with room to spare: the Dead Sea shore
#: is at -430 m, Everest at 8849 m. Beyond them a DEM value is a fill value or not metres.
HEIGHT_RANGE = (-500.0, 9000.0)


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


_HEADER_KEYS = (
    "ncols",
    "nrows",
    "xllcorner",
    "xllcenter",
    "yllcorner",
    "yllcenter",
    "cellsize",
    "nodata_value",
)


def _read_header(path: Path) -> tuple[dict[str, float], int]:
    """Read the ESRI ASCII header: its known keys as numbers, and its number of lines."""
    header: dict[str, float] = {}
    try:
        with path.open(encoding="ascii", errors="replace") as f:
            for _ in range(len(_HEADER_KEYS)):
                parts = f.readline().split()
                if len(parts) != 2 or parts[0].lower() not in _HEADER_KEYS:
                    break
                try:
                    header[parts[0].lower()] = float(parts[1])
                except ValueError:
                    raise GISError(
                        f"{path}: the header's {parts[0]} {parts[1]!r} is not a number; fix "
                        "the header"
                    ) from None
    except OSError as exc:
        raise GISError(f"{path}: cannot read the grid ({exc.strerror or exc})") from None
    return header, len(header)


def _read_ascii(path: Path) -> DEM:
    header, skip = _read_header(path)
    need = {"ncols", "nrows", "cellsize"}
    if not need <= header.keys() or not (
        {"xllcorner", "xllcenter"} & header.keys() and {"yllcorner", "yllcenter"} & header.keys()
    ):
        raise GISError(
            f"{path}: not an ESRI ASCII grid (needs ncols, nrows, xllcorner|xllcenter, "
            "yllcorner|yllcenter, cellsize and optionally NODATA_value); export the DEM as "
            "an ESRI ASCII grid (.asc) or an SRTM .hgt tile"
        )
    for key, value in header.items():
        if not np.isfinite(value) and key != "nodata_value":
            raise GISError(f"{path}: the header's {key} {value:g} is not a finite number; fix it")
    ncols, nrows, cell = header["ncols"], header["nrows"], header["cellsize"]
    if ncols != int(ncols) or nrows != int(nrows) or ncols < 2 or nrows < 2 or cell <= 0:
        raise GISError(
            f"{path}: the header's ncols {ncols:g}, nrows {nrows:g}, cellsize {cell:g} do not "
            "make a grid (needs whole numbers of 2 or more columns and rows and a positive "
            "cellsize); fix the header"
        )
    ncols, nrows = int(ncols), int(nrows)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # no numbers: the shape check says so
            values = np.loadtxt(path, skiprows=skip, dtype=np.float64, ndmin=2)
    except ValueError as exc:
        raise GISError(
            f"{path}: the grid's numbers cannot be read ({exc}); after the header, each of "
            "the nrows lines must hold ncols numbers"
        ) from None
    if values.shape != (nrows, ncols):
        raise GISError(
            f"{path}: the header says {nrows} x {ncols} values, the file has "
            f"{values.shape[0]} x {values.shape[1]}; fix the header"
        )
    nodata = header.get("nodata_value")
    if nodata is not None:
        values[values == nodata] = np.nan
    x0 = header.get("xllcenter", header.get("xllcorner", 0.0) + 0.5 * cell)
    y0 = header.get("yllcenter", header.get("yllcorner", 0.0) + 0.5 * cell)
    prj = path.with_suffix(".prj")
    crs = crs_from_prj(prj) if prj.is_file() else WGS84
    return DEM(values[::-1].copy(), float(x0), float(y0), cell, cell, crs, str(path))


def _read_hgt(path: Path) -> DEM:
    m = re.match(r"^([NS])(\d{2})([EW])(\d{3})", path.name.upper())
    if not m:
        raise GISError(
            f"{path}: an SRTM tile must be named like N31E120.hgt (its south-west corner)"
        )
    lat = int(m.group(2)) * (1 if m.group(1) == "N" else -1)
    lon = int(m.group(4)) * (1 if m.group(3) == "E" else -1)
    raw = np.fromfile(path, dtype=">i2")
    n = int(round(np.sqrt(raw.size)))
    if n * n != raw.size or n < 2:
        raise GISError(
            f"{path}: {raw.size * 2} bytes is not a square SRTM tile (1201 x 1201 or "
            "3601 x 3601 big-endian int16)"
        )
    values = raw.reshape(n, n).astype(np.float64)
    values[values == -32768] = np.nan
    step = 1.0 / (n - 1)
    return DEM(
        values[::-1].copy(),
        float(lon),
        float(lat),
        step,
        step,
        WGS84,
        str(path),
    )


def _read_raster_dem(path: Path) -> DEM:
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
    """Read a DEM: an ESRI ASCII grid (``.asc``), an SRTM tile (``.hgt``) or a GeoTIFF.

    ESRI grids are in the CRS of a ``.prj`` beside them, else lon/lat (EPSG:4326); NODATA
    becomes NaN. SRTM tiles are 1 or 3 arc-second lon/lat, -32768 = no data. GeoTIFFs
    (and other rasters GDAL reads) are read with rasterio: one band, in any CRS, rotated or
    not, with nodata values and masks as NaN. The
    values are not range-checked here (the reader serves other grids too);
    :func:`gis.terrain` refuses heights outside :data:`HEIGHT_RANGE`.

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
    suffix = path.suffix.lower()
    if suffix == ".hgt":
        return _read_hgt(path)
    if suffix in (".asc", ".txt", ".grd"):
        return _read_ascii(path)
    if suffix in RASTER_SUFFIXES:
        return _read_raster_dem(path)
    raise GISError(
        f"{path}: unknown DEM format {suffix!r}; give an ESRI ASCII grid (.asc), an SRTM "
        "tile (.hgt) or a GeoTIFF (.tif)"
    )

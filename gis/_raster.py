"""Georeferenced rasters through rasterio (GDAL): GeoTIFFs and the other formats GDAL reads.

Pixels come with their affine (rotated or not), their CRS in any form GDAL knows (EPSG
code, WKT, PROJ string, user-defined, an ESRI grid's ``.prj``), and which pixels hold data
(nodata values, internal masks and alpha bands, all through GDAL's dataset mask). ESRI
ASCII grids (GDAL's AAIGrid driver) and SRTM ``.hgt`` tiles (SRTMHGT) are read the same way.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyproj
import rasterio
import rasterio.errors
from rasterio.enums import ColorInterp

from ._crs import check_crs, crs_from_prj
from ._errors import GISError

__all__ = ["ESRI_ASCII_SUFFIXES", "RASTER_SUFFIXES", "Raster", "read_raster"]

#: File suffixes read as georeferenced rasters (GDAL's GeoTIFF, VRT, Erdas Imagine, JPEG 2000).
RASTER_SUFFIXES = (".tif", ".tiff", ".vrt", ".img", ".jp2")

#: File suffixes of ESRI ASCII grids, whose header and values are checked before GDAL reads them.
ESRI_ASCII_SUFFIXES = (".asc", ".txt", ".grd")

_ESRI_KEYS = (
    "ncols",
    "nrows",
    "xllcorner",
    "xllcenter",
    "yllcorner",
    "yllcenter",
    "cellsize",
    "dx",
    "dy",
    "nodata_value",
)

#: What to do when GDAL cannot open a file, by suffix.
_FIXES = {
    ".hgt": "an SRTM tile must be named like N31E120.hgt (its south-west corner) and hold "
    "1201 x 1201 or 3601 x 3601 big-endian int16 heights",
}
_FIX = "give a GeoTIFF or another raster GDAL reads, or a PNG + world file"


@dataclass(frozen=True, eq=False)
class Raster:
    """A raster as read from its file.

    Attributes
    ----------
    pixels : numpy.ndarray
        (H, W) for one band or (H, W, bands); row 0 at the top. Alpha bands are left out.
    transform : tuple of float or None
        World-file affine ``(A, D, B, E, C, F)`` of pixel centres (x = A col + B row + C,
        y = D col + E row + F), or None without georeference.
    crs : pyproj.CRS or None
        The raster's CRS, or None when the file does not give one.
    valid : numpy.ndarray or None
        Bool (H, W), False where GDAL's dataset mask says there is no data (nodata, an
        internal mask, alpha 0); None when every pixel holds data.
    nodata : float or None
        The nodata value of the first band, when the file gives one.
    """

    pixels: np.ndarray
    transform: tuple[float, float, float, float, float, float] | None
    crs: pyproj.CRS | None
    valid: np.ndarray | None
    nodata: float | None


def _check_esri_ascii(path: Path) -> None:
    """Refuse an ESRI ASCII grid that GDAL's AAIGrid driver would misread without a word.

    GDAL truncates ``nrows 3.5``, reads a missing last value or a word as 0, ignores values
    beyond ``nrows x ncols``, and puts a grid that mixes ``xllcorner`` and ``yllcenter`` at
    (0, 0); it stops at ``ncols nan`` without saying which line is wrong. So the header and
    the number of values are checked here first; GDAL reads the values and the georeference.
    """
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise GISError(f"{path}: cannot read the grid ({exc.strerror or exc})") from None
    header: dict[str, float] = {}
    start = 0  # where the values begin
    while len(header) < len(_ESRI_KEYS):
        end = raw.find(b"\n", start) + 1 or len(raw)
        parts = raw[start:end].decode("ascii", errors="replace").split()
        if len(parts) != 2 or parts[0].lower() not in _ESRI_KEYS:
            break
        try:
            header[parts[0].lower()] = float(parts[1])
        except ValueError:
            raise GISError(
                f"{path}: the header's {parts[0]} {parts[1]!r} is not a number; fix the header"
            ) from None
        start = end
    steps = [k for k in ("cellsize", "dx", "dy") if k in header]
    if not (
        {"ncols", "nrows"} <= header.keys()
        and {"xllcorner", "xllcenter"} & header.keys()
        and {"yllcorner", "yllcenter"} & header.keys()
        and ("cellsize" in steps or steps == ["dx", "dy"])
    ):
        raise GISError(
            f"{path}: not an ESRI ASCII grid (needs ncols, nrows, xllcorner|xllcenter, "
            "yllcorner|yllcenter, cellsize (or dx and dy) and optionally NODATA_value); "
            "export the grid from a GIS as an ESRI ASCII grid (.asc)"
        )
    if ("xllcorner" in header) != ("yllcorner" in header):
        x, y = ("xllcorner", "yllcenter") if "xllcorner" in header else ("xllcenter", "yllcorner")
        raise GISError(
            f"{path}: the header mixes {x} and {y}; give xllcorner and yllcorner (the outer "
            "corner) or xllcenter and yllcenter (the first cell's centre)"
        )
    for key, value in header.items():
        if not np.isfinite(value) and key != "nodata_value":
            raise GISError(f"{path}: the header's {key} {value:g} is not a finite number; fix it")
    ncols, nrows = header["ncols"], header["nrows"]
    if (
        ncols != int(ncols)
        or nrows != int(nrows)
        or min(ncols, nrows) < 2
        or min(header[k] for k in steps) <= 0
    ):
        spacing = ", ".join(f"{k} {header[k]:g}" for k in steps)
        raise GISError(
            f"{path}: the header's ncols {ncols:g}, nrows {nrows:g}, {spacing} do not make a "
            "grid (needs whole numbers of 2 or more columns and rows and a positive cell "
            "size); fix the header"
        )
    values = raw[start:]
    word = np.frombuffer(values, dtype=np.uint8) > 32  # not whitespace
    count = int(np.count_nonzero(word[1:] & ~word[:-1])) + int(word[:1].sum())
    if count != ncols * nrows:
        raise GISError(
            f"{path}: the header says {nrows:.0f} x {ncols:.0f} values, the file has {count}; "
            "fix the header, or give each of the nrows rows its ncols values"
        )
    if values.translate(None, b"0123456789+-.eE \t\r\n"):  # letters: nan, or a word
        for token in values.split():
            try:
                float(token)
            except ValueError:
                raise GISError(
                    f"{path}: the grid's value {token.decode('ascii', errors='replace')!r} is "
                    "not a number; mark missing values with the header's NODATA_value"
                ) from None


def read_raster(path: str | Path) -> Raster:
    """Read a raster's pixels, georeference and data mask with rasterio.

    Ground control points (a raster georeferenced by GCPs) give the affine that fits them.
    An ESRI ASCII grid (:data:`ESRI_ASCII_SUFFIXES`) is checked first (header, number of
    values) and read as float64; its CRS is the ``.prj`` beside it, None without one. An
    SRTM tile's CRS and extent come from its name.

    Parameters
    ----------
    path : str or pathlib.Path
        The file (GeoTIFF, ESRI ASCII grid, SRTM ``.hgt`` tile, or any raster GDAL reads).

    Returns
    -------
    Raster
        Pixels, affine, CRS and valid mask.

    Raises
    ------
    GISError
        When GDAL cannot read the file, an ESRI grid's header or values are damaged, it does
        not fit in memory, its affine gives pixels of no size, or its CRS (or ``.prj``) has
        no conversion to lon/lat.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    esri = suffix in ESRI_ASCII_SUFFIXES
    if esri:
        _check_esri_ascii(path)
    # GDAL guesses an ESRI grid's type from its first values: int32 turns "nan" into 0
    options = {"DATATYPE": "Float64"} if esri else {}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", rasterio.errors.NotGeoreferencedWarning)
            with rasterio.open(path, **options) as src:
                keep = [k + 1 for k, c in enumerate(src.colorinterp) if c != ColorInterp.alpha]
                pixels = src.read(keep or None)
                mask = src.dataset_mask() > 0
                affine, crs = src.transform, src.crs
                gcps, gcp_crs = src.gcps
                if (gcps and affine.is_identity) and len(gcps) >= 3:
                    affine, crs = rasterio.transform.from_gcps(gcps), gcp_crs
                georeferenced = esri or crs is not None or not affine.is_identity
                nodata = src.nodata
                prj = next((Path(f) for f in src.files if f.lower().endswith(".prj")), None)
    except MemoryError:
        raise GISError(f"{path}: the raster does not fit in memory; crop it first") from None
    except (rasterio.errors.RasterioError, OSError, ValueError) as exc:
        raise GISError(
            f"{path}: cannot read the raster ({exc}); {_FIXES.get(suffix, _FIX)}"
        ) from None
    pixels = pixels[0] if pixels.shape[0] == 1 else np.moveaxis(pixels, 0, -1)
    transform = None
    if georeferenced:
        a, b, c, d, e, f = affine[:6]
        if a * e - b * d == 0 or not np.all(np.isfinite(affine[:6])):
            raise GISError(
                f"{path}: the raster's geotransform gives pixels of no size ({tuple(affine)[:6]});"
                " re-export it from a GIS"
            )
        transform = (a, d, b, e, c + 0.5 * (a + b), f + 0.5 * (d + e))
    crs_obj = None
    if crs is not None:
        try:
            crs_obj = pyproj.CRS.from_wkt(crs.to_wkt())
        except pyproj.exceptions.CRSError as exc:
            raise GISError(f"{path}: the raster's CRS is not one pyproj knows ({exc})") from None
        check_crs(crs_obj, str(prj or path))
    elif prj is not None:  # a .prj GDAL could not parse: pyproj may, or says what is wrong
        crs_obj = crs_from_prj(prj)
    return Raster(
        pixels,
        transform,
        crs_obj,
        None if mask.all() else mask,
        None if nodata is None else float(nodata),
    )

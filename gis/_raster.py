"""Georeferenced rasters through rasterio (GDAL): GeoTIFFs and the other formats GDAL reads.

Pixels come with their affine (rotated or not), their CRS in any form GDAL knows (EPSG
code, WKT, PROJ string, user-defined), and which pixels hold data (nodata values, internal
masks and alpha bands, all through GDAL's dataset mask).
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

from ._crs import check_crs
from ._errors import GISError

__all__ = ["RASTER_SUFFIXES", "Raster", "read_raster"]

#: File suffixes read as georeferenced rasters (GDAL's GeoTIFF, VRT, Erdas Imagine, JPEG 2000).
RASTER_SUFFIXES = (".tif", ".tiff", ".vrt", ".img", ".jp2")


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


def read_raster(path: str | Path) -> Raster:
    """Read a raster's pixels, georeference and data mask with rasterio.

    Ground control points (a raster georeferenced by GCPs) give the affine that fits them.

    Parameters
    ----------
    path : str or pathlib.Path
        The file (GeoTIFF, or any raster GDAL reads).

    Returns
    -------
    Raster
        Pixels, affine, CRS and valid mask.

    Raises
    ------
    GISError
        When GDAL cannot read the file, it does not fit in memory, its affine gives pixels
        of no size, or its CRS has no conversion to lon/lat.
    """
    path = Path(path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", rasterio.errors.NotGeoreferencedWarning)
            with rasterio.open(path) as src:
                keep = [k + 1 for k, c in enumerate(src.colorinterp) if c != ColorInterp.alpha]
                pixels = src.read(keep or None)
                mask = src.dataset_mask() > 0
                affine, crs = src.transform, src.crs
                gcps, gcp_crs = src.gcps
                if (gcps and affine.is_identity) and len(gcps) >= 3:
                    affine, crs = rasterio.transform.from_gcps(gcps), gcp_crs
                georeferenced = crs is not None or not affine.is_identity
                nodata = src.nodata
    except MemoryError:
        raise GISError(f"{path}: the raster does not fit in memory; crop it first") from None
    except (rasterio.errors.RasterioError, OSError, ValueError) as exc:
        raise GISError(
            f"{path}: cannot read the raster ({exc}); give a GeoTIFF or another raster GDAL "
            "reads, or a PNG + world file"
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
        check_crs(crs_obj, str(path))
    return Raster(
        pixels,
        transform,
        crs_obj,
        None if mask.all() else mask,
        None if nodata is None else float(nodata),
    )

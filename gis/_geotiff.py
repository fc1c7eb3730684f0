"""A small GeoTIFF reader (Pillow): pixels, the world-file affine and the EPSG code.

It reads what north-up GeoTIFFs carry: ModelPixelScale + ModelTiepoint (or
ModelTransformation), the GeoKey directory's EPSG code (projected 3072 or geographic 2048)
and GDAL's nodata tag. Compressed, tiled or multi-page files work as far as Pillow reads
them; rotated rasters via ModelTransformation are supported, user-defined CRSs are not.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pyproj

from ._errors import GISError

__all__ = ["read_geotiff"]

_PIXEL_SCALE, _TIEPOINT, _TRANSFORMATION = 33550, 33922, 34264
_GEOKEYS, _NODATA = 34735, 42113
_RASTER_TYPE, _GEOGRAPHIC, _PROJECTED = 1025, 2048, 3072
_PIXEL_IS_POINT = 2


def _geokeys(raw: tuple[int, ...]) -> dict[int, int]:
    keys = {}
    for k in range(4, 4 + 4 * raw[3], 4):
        key, location, _count, value = raw[k : k + 4]
        if location == 0:
            keys[key] = value
    return keys


def read_geotiff(
    path: Path,
) -> tuple[np.ndarray, tuple[float, ...] | None, pyproj.CRS | None, float | None]:
    """Read a GeoTIFF's pixels and georeference.

    Parameters
    ----------
    path : pathlib.Path
        The ``.tif`` file.

    Returns
    -------
    pixels : numpy.ndarray
        (H, W) or (H, W, bands); row 0 at the top.
    transform : tuple of float or None
        World-file affine ``(A, D, B, E, C, F)`` of pixel centres, or None.
    crs : pyproj.CRS or None
        From the EPSG code in the GeoKeys, or None.
    nodata : float or None
        GDAL's nodata value, or None.

    Raises
    ------
    GISError
        When Pillow cannot read the file.
    """
    from PIL import Image, UnidentifiedImageError

    try:
        with warnings.catch_warnings():
            # Pillow warns about damaged tags; a damaged file still fails below
            warnings.simplefilter("ignore")
            with Image.open(path) as img:
                tags = dict(img.tag_v2) if hasattr(img, "tag_v2") else {}
                pixels = np.array(img)
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError) as exc:
        raise GISError(
            f"{path}: cannot read the TIFF ({exc}); save it uncompressed or as PNG + world file"
        ) from None
    keys = _geokeys(tuple(tags[_GEOKEYS])) if _GEOKEYS in tags else {}
    half = 0.0 if keys.get(_RASTER_TYPE) == _PIXEL_IS_POINT else 0.5
    transform = None
    if _TRANSFORMATION in tags:
        m = [float(v) for v in tags[_TRANSFORMATION]]
        a, b, c, d, e, f = m[0], m[1], m[3], m[4], m[5], m[7]
        transform = (a, d, b, e, c + half * (a + b), f + half * (d + e))
    elif _PIXEL_SCALE in tags and _TIEPOINT in tags:
        sx, sy = float(tags[_PIXEL_SCALE][0]), float(tags[_PIXEL_SCALE][1])
        i, j, _, x, y, _ = (float(v) for v in tags[_TIEPOINT][:6])
        transform = (sx, 0.0, 0.0, -sy, x + (half - i) * sx, y - (half - j) * sy)
    crs = None
    code = keys.get(_PROJECTED) or keys.get(_GEOGRAPHIC)
    if code and code != 32767:
        try:
            crs = pyproj.CRS.from_epsg(code)
        except pyproj.exceptions.CRSError:
            crs = None
    nodata = None
    if _NODATA in tags:
        try:
            nodata = float(str(tags[_NODATA]).strip().strip("\x00"))
        except ValueError:
            nodata = None
    return pixels, transform, crs, nodata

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

from ._checks import shown
from ._crs import check_crs
from ._errors import GISError

__all__ = ["read_geotiff"]

_PIXEL_SCALE, _TIEPOINT, _TRANSFORMATION = 33550, 33922, 34264
_GEOKEYS, _NODATA = 34735, 42113
_RASTER_TYPE, _GEOGRAPHIC, _PROJECTED = 1025, 2048, 3072
_PIXEL_IS_POINT = 2


_TAG_NAMES = {
    _PIXEL_SCALE: "ModelPixelScale",
    _TIEPOINT: "ModelTiepoint",
    _TRANSFORMATION: "ModelTransformation",
    _GEOKEYS: "GeoKeyDirectory",
}


def _numbers(tags: dict, tag: int, least: int, path: Path) -> np.ndarray:
    """Return the first ``least`` values of a numeric tag, finite, or raise naming it."""
    raw = tags[tag]
    values = raw if isinstance(raw, (tuple, list)) else (raw,)
    try:
        numbers = np.array(values[:least], dtype=np.float64)
    except (TypeError, ValueError):
        numbers = np.zeros(0)
    if numbers.shape != (least,) or not np.all(np.isfinite(numbers)):
        raise GISError(
            f"{path}: the GeoTIFF tag {_TAG_NAMES[tag]} ({tag}) is damaged (needs {least} "
            f"finite numbers, holds {shown(raw)}); re-export the GeoTIFF from a GIS, or save "
            "it as PNG + world file"
        )
    return numbers


def _geokeys(tags: dict, path: Path) -> dict[int, int]:
    """Return the GeoKeys held in the directory itself (location 0): key -> value."""
    head = _numbers(tags, _GEOKEYS, 4, path)
    count = int(head[3])
    raw = _numbers(tags, _GEOKEYS, 4 + 4 * count, path).astype(np.int64)
    keys = {}
    for k in range(4, 4 + 4 * count, 4):
        key, location, _count, value = raw[k : k + 4].tolist()
        if location == 0:
            keys[key] = value
    return keys


def _affine(tags: dict, half: float, path: Path) -> tuple[float, ...] | None:
    """Return the world-file affine ``(A, D, B, E, C, F)`` of pixel centres, or None."""
    if _TRANSFORMATION in tags:
        m = _numbers(tags, _TRANSFORMATION, 16, path).tolist()
        a, b, c, d, e, f = m[0], m[1], m[3], m[4], m[5], m[7]
        transform = (a, d, b, e, c + half * (a + b), f + half * (d + e))
        tag = _TRANSFORMATION
    elif _PIXEL_SCALE in tags and _TIEPOINT in tags:
        sx, sy = _numbers(tags, _PIXEL_SCALE, 2, path).tolist()
        i, j, _, x, y, _ = _numbers(tags, _TIEPOINT, 6, path).tolist()
        transform = (sx, 0.0, 0.0, -sy, x + (half - i) * sx, y - (half - j) * sy)
        tag = _PIXEL_SCALE
    else:
        return None
    a, d, b, e = transform[:4]
    if a * e - b * d == 0 or not np.all(np.isfinite(transform)):
        raise GISError(
            f"{path}: the GeoTIFF tag {_TAG_NAMES[tag]} ({tag}) gives pixels of no size "
            f"(affine {tuple(round(v, 9) for v in transform)}); re-export the GeoTIFF from a "
            "GIS, or save it as PNG + world file"
        )
    return transform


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
        When Pillow cannot read the file, it is too big, or its georeference tags are
        damaged or name an EPSG code without a conversion to lon/lat.
    """
    from PIL import Image, UnidentifiedImageError

    try:
        with warnings.catch_warnings():
            # Pillow warns about damaged tags; a damaged file still fails below
            warnings.simplefilter("ignore")
            with Image.open(path) as img:
                tags = dict(img.tag_v2) if hasattr(img, "tag_v2") else {}
                pixels = np.array(img)
    except Image.DecompressionBombError as exc:
        raise GISError(
            f"{path}: the TIFF is too big to read ({exc}); crop or downsample it first"
        ) from None
    except MemoryError:
        raise GISError(
            f"{path}: the TIFF does not fit in memory; crop or downsample it first"
        ) from None
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError, TypeError) as exc:
        raise GISError(
            f"{path}: cannot read the TIFF ({exc}); save it uncompressed or as PNG + world file"
        ) from None
    keys = _geokeys(tags, path) if _GEOKEYS in tags else {}
    half = 0.0 if keys.get(_RASTER_TYPE) == _PIXEL_IS_POINT else 0.5
    transform = _affine(tags, half, path)
    crs = None
    code = keys.get(_PROJECTED) or keys.get(_GEOGRAPHIC)
    if code and code != 32767:
        try:
            crs = pyproj.CRS.from_epsg(code)
        except (pyproj.exceptions.CRSError, OverflowError, TypeError):
            raise GISError(
                f"{path}: the GeoTIFF names EPSG code {code}, which pyproj does not know; "
                "re-export it from a GIS with a known CRS, or save it as PNG + world file "
                "and give its CRS"
            ) from None
        check_crs(crs, str(path))
    nodata = None
    if _NODATA in tags:
        try:
            nodata = float(str(tags[_NODATA]).strip().strip("\x00"))
        except ValueError:
            nodata = None
    return pixels, transform, crs, nodata

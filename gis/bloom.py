"""Observed blooms (beyond the paper): a satellite bloom map -> a bloom mask on the lake grid.

The app turns the mask into the starting level set with ``solver.signed_distance``. A map
can be a vector outline of the bloom (GeoJSON / Shapefile), a georeferenced mask image
(non-zero = bloom), or an index image: one band of index values (NDVI, FAI, ...) or a
colour-mapped picture of one (viridis by default, as matplotlib draws it), cut at a
threshold. In the Gaofen-1 NDVI picture of Taihu the bright green-yellow streaks are the
bloom, dark blue / purple is clear water, and white is land.
"""

from __future__ import annotations

from functools import lru_cache
from os import PathLike
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from ._errors import GISError
from .image import GeoImage, _cells, _grid_points, _sample, patch_average, read_image
from .outline import read_outline
from .projection import Projection
from .rasterize import grid_shape, project_rings, water_fraction

__all__ = ["DEFAULT_COLOUR_THRESHOLD", "bloom_index", "bloom_pixels", "read_bloom_map"]

#: Default cut on the colour-mapped index (0 = the map's low end, 1 = its high end): 0.6 is
#: where viridis turns from teal to green, so "green to yellow" is bloom.
DEFAULT_COLOUR_THRESHOLD = 0.6
#: RGB distance (0..255 units) beyond which a pixel is not a colour of the map (land, text).
_COLOUR_TOLERANCE = 12.0


@lru_cache(maxsize=8)
def _lut(colormap: str) -> np.ndarray:
    import matplotlib

    try:
        cmap = matplotlib.colormaps[colormap]
    except KeyError:
        raise GISError(
            f"colormap={colormap!r} is not a matplotlib colormap; give the one the bloom "
            "picture was drawn with, e.g. 'viridis'"
        ) from None
    return (cmap(np.linspace(0.0, 1.0, 256))[:, :3] * 255.0).astype(np.float32)


def bloom_index(image: Any, colormap: str = "viridis") -> np.ndarray:
    """Recover the index from a colour-mapped picture (the inverse of the colormap).

    Parameters
    ----------
    image : array_like or GeoImage
        (H, W, 3) RGB picture of an index drawn with ``colormap``.
    colormap : str
        A matplotlib colormap name (default ``"viridis"``).

    Returns
    -------
    numpy.ndarray
        float64 (H, W): the index scaled to 0..1 along the colormap; NaN on pixels that
        are not a colour of the colormap (land, background, labels).
    """
    rgb = image.pixels if isinstance(image, GeoImage) else np.asarray(image)
    if rgb.ndim != 3 or rgb.shape[2] < 3:
        raise GISError(f"bloom_index needs an (H, W, 3) RGB picture, not shape {rgb.shape}")
    from scipy.spatial import cKDTree

    flat = np.clip(np.asarray(rgb[:, :, :3], dtype=np.float64), 0, 255).reshape(-1, 3)
    key = (np.rint(flat).astype(np.int64) * [65536, 256, 1]).sum(axis=1)
    keys, inverse = np.unique(key, return_inverse=True)
    colours = np.column_stack([keys // 65536, (keys // 256) % 256, keys % 256])
    dist, idx = cKDTree(_lut(colormap)).query(colours.astype(np.float32))
    value = np.where(dist <= _COLOUR_TOLERANCE, idx / 255.0, np.nan)
    return value[inverse.ravel()].reshape(rgb.shape[:2])


def bloom_pixels(
    image: Any, threshold: float | None = None, colormap: str | None = "viridis"
) -> np.ndarray:
    """Find the bloom in a bloom-map image, pixel by pixel.

    Parameters
    ----------
    image : array_like or GeoImage
        A bool mask (True = bloom); a one-band image or a grey RGB picture (two values:
        the higher is bloom, as in a black/white mask; more: an index cut at
        ``threshold``); or a colour RGB picture of an index drawn with ``colormap``
        (with ``colormap=None`` it is taken as grey).
    threshold : float, optional
        The cut: bloom where index >= threshold. Default: 0.6 of the colormap's range for
        pictures (:data:`DEFAULT_COLOUR_THRESHOLD`), Otsu's threshold for one-band index
        images.
    colormap : str or None
        The picture's colormap (default ``"viridis"``).

    Returns
    -------
    numpy.ndarray
        bool (H, W), True on bloom, in the image's orientation (row 0 at the top).

    Raises
    ------
    GISError
        When ``threshold`` is not a number, the map has no data, or a colour picture has
        no colour of ``colormap``.
    """
    pixels = image.pixels if isinstance(image, GeoImage) else np.asarray(image)
    where = image.source if isinstance(image, GeoImage) and image.source else "bloom map"
    if pixels.dtype == bool and pixels.ndim == 2:
        return pixels.copy()
    if threshold is not None:
        try:
            threshold = float(threshold)
        except (TypeError, ValueError):
            raise GISError(f"threshold={threshold!r} must be a number (the index cut)") from None
    if pixels.ndim == 3 and pixels.shape[2] >= 3:
        grey = np.all(pixels[:, :, :3] == pixels[:, :, :1], axis=2).all()
        if colormap is not None and not grey:
            index = bloom_index(pixels, colormap)
            if np.isnan(index).all():
                raise GISError(
                    f"{where}: no pixel has a colour of the colormap {colormap!r}; give the "
                    "colormap the picture was drawn with, or colormap=None for a mask picture"
                )
            cut = DEFAULT_COLOUR_THRESHOLD if threshold is None else threshold
            return np.nan_to_num(index, nan=-np.inf) >= cut
        band = pixels[:, :, :3].astype(np.float64).mean(axis=2)  # a grey or mask picture
    else:
        band = pixels.astype(np.float64)
    finite = np.isfinite(band)
    values = np.unique(band[finite])
    if len(values) == 0:
        raise GISError(f"{where}: the bloom map has no data (every pixel is NaN)")
    if threshold is None:
        if len(values) <= 2:
            return finite & (band == values[-1]) & (len(values) == 2)
        lo, hi = values[0], values[-1]
        scaled = np.zeros(band.shape, np.uint8)
        scaled[finite] = np.round((band[finite] - lo) / (hi - lo) * 255).astype(np.uint8)
        t, _ = cv2.threshold(scaled[finite], 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
        threshold = lo + (t + 0.5) / 255 * (hi - lo)
    with np.errstate(invalid="ignore"):
        return finite & (band >= threshold)


def read_bloom_map(
    source: str | PathLike[str] | GeoImage | np.ndarray,
    projection: Projection,
    shape: tuple[int, int],
    spacing: float | tuple[float, float],
    origin: tuple[float, float],
    *,
    threshold: float | None = None,
    colormap: str | None = "viridis",
    crs: object = None,
    world_file: str | PathLike[str] | None = None,
    solid: np.ndarray | None = None,
    supersample: int = 3,
) -> np.ndarray:
    """Read an observed bloom map onto the lake's grid: a bool mask (ny, nx) of the bloom.

    A cell is bloom when at least half of it is bloom (``supersample**2`` samples per cell,
    like :func:`gis.rasterize`). Feed the result to ``solver.signed_distance`` for phi0.

    Parameters
    ----------
    source : path, GeoImage or numpy.ndarray
        A GeoJSON / Shapefile outline of the bloom; a georeferenced image (PNG/JPEG with a
        world file: a mask, a one-band index or a colour-mapped index picture); or an
        image without georeference (array or file), laid over the whole grid.
    projection : Projection
        The grid's projection.
    shape : tuple of int
        ``(ny, nx)`` of the grid.
    spacing : float or (float, float)
        Cell size in metres.
    origin : tuple of float
        Centre of cell ``[0, 0]``.
    threshold : float, optional
        The index cut (see :func:`bloom_pixels`).
    colormap : str or None
        The colormap of an index picture (default ``"viridis"``; None for masks).
    crs : int, str or pyproj.CRS, optional
        The CRS of the image's world file or of the outline, e.g. ``"EPSG:32651"``.
    world_file : path, optional
        The image's world file, when not beside it with the usual name.
    solid : numpy.ndarray, optional
        The grid's ``solid``: bloom on land is dropped.
    supersample : int
        Samples per cell along each axis (default 3).

    Returns
    -------
    numpy.ndarray
        bool (ny, nx), True on bloom, row 0 south.

    Raises
    ------
    GISError
        On a missing or unreadable file, a bad or too big grid, a ``solid`` of the wrong
        shape, a georeferenced image that does not overlap the grid, or a bad threshold.
    """
    shape = grid_shape(shape, spacing, "read_bloom_map")
    if solid is not None and np.shape(solid) != shape:
        raise GISError(f"read_bloom_map: solid has shape {np.shape(solid)}, the grid is {shape}")
    if isinstance(source, (GeoImage, np.ndarray)):
        image = source if isinstance(source, GeoImage) else GeoImage(source, source="bloom map")
    elif Path(source).suffix.lower() in (".geojson", ".json", ".shp"):
        image = None
        rings = project_rings(read_outline(source, crs=crs), projection)
        bloom = water_fraction(rings, shape, spacing, origin, supersample) >= 0.5
    elif not Path(source).is_file():
        raise GISError(
            f"{source}: bloom map not found; give a GeoJSON/Shapefile of the bloom or a "
            "georeferenced image (PNG + world file)"
        )
    else:
        image = read_image(source, crs=crs, world_file=world_file)
    if image is not None:
        pixels = bloom_pixels(image, threshold, colormap)
        if image.valid is not None:
            pixels &= image.valid
        if image.georeferenced:
            col, row = _grid_points(projection, shape, spacing, origin, image, supersample)
            samples = _sample(pixels, col, row, False)
            bloom = _cells(samples, shape, supersample).mean(axis=2) >= 0.5
        else:  # laid over the whole grid
            bloom = np.ascontiguousarray((patch_average(pixels, shape) >= 0.5)[::-1])
    return bloom & ~np.asarray(solid, bool) if solid is not None else bloom

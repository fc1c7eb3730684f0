"""Observed blooms (beyond the paper): a satellite bloom map -> a bloom mask on the lake grid.

The app turns the mask into the starting level set with ``solver.signed_distance``. A map
can be a vector outline of the bloom (GeoJSON / Shapefile), a georeferenced mask image
(non-zero = bloom), or an index image: one band of index values (NDVI, FAI, ...) or a
colour-mapped picture of one (viridis by default, as matplotlib draws it), cut at a
threshold. In the Gaofen-1 NDVI picture of Taihu the bright green-yellow streaks are the
bloom, dark blue / purple is clear water, and white is land.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from os import PathLike
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from scipy import ndimage

from ._checks import check_path
from ._crs import from_lonlat
from ._errors import GISError
from ._raster import RASTER_SUFFIXES
from .image import GeoImage, _cells, _grid_points, _sample, patch_average, read_image
from .outline import read_outline
from .projection import Projection, check_projection
from .rasterize import grid_origin, grid_shape, grid_spacing, project_rings, water_fraction

__all__ = [
    "CYAN_CLOUD",
    "CYAN_LAND",
    "DEFAULT_COLOUR_THRESHOLD",
    "DEFAULT_MIN_PATCH",
    "BloomStart",
    "bloom_index",
    "bloom_pixels",
    "clean_bloom",
    "cyan_index",
    "read_bloom_map",
    "read_bloom_phi",
]

#: Default cut on the colour-mapped index (0 = the map's low end, 1 = its high end): 0.6 is
#: where viridis turns from teal to green, so "green to yellow" is bloom.
DEFAULT_COLOUR_THRESHOLD = 0.6
#: RGB distance (0..255 units) beyond which a pixel is not a colour of the map (land, text).
_COLOUR_TOLERANCE = 12.0
#: NOAA CyAN's flag values: 250 to 255 are not an index; 253 is cloud, 254 land.
CYAN_CLOUD, CYAN_LAND = 253, 254
_CYAN_FLAGS = 250


def cyan_index(dn: np.ndarray) -> np.ndarray:
    """Return NOAA CyAN's cyanobacteria index of its 8-bit values.

    CI = 10 ** (3 / 250 * DN - 4.2) for DN 1 to 249; DN 0 (no detection) is CI 0; the
    flags (250 to 255: 253 cloud, 254 land, the others no data) are NaN.

    Parameters
    ----------
    dn : numpy.ndarray
        The product's pixel values (0 to 255).

    Returns
    -------
    numpy.ndarray
        float64 CI, NaN on flags.
    """
    dn = np.asarray(dn, dtype=np.float64)
    ci = np.where(dn == 0, 0.0, 10.0 ** (3.0 / 250.0 * dn - 4.2))
    return np.where((dn >= _CYAN_FLAGS) | (dn < 0), np.nan, ci)


def _decode_product(
    image: GeoImage, product: str | None, threshold: float | None, valid_range
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Return ``(bloom, nodata, cloud)`` of an index product (CyAN) or a one-band index.

    A CyAN map's clouds are neither bloom nor known water: they come back as ``cloud``;
    its land and other flags are ``nodata``. A one-band index is cut at ``threshold``,
    with values outside ``valid_range`` as nodata.
    """
    pixels = np.asarray(image.pixels)
    where = image.source or "bloom map"
    if pixels.ndim != 2:
        raise GISError(
            f"{where}: a {product or 'index'} map has one band, this one "
            f"{pixels.shape[2]}; give the product's GeoTIFF itself"
        )
    nodata = np.zeros(pixels.shape, bool) if image.valid is None else ~image.valid
    cloud = None
    if product == "cyan":
        if not np.issubdtype(pixels.dtype, np.integer) or pixels.min() < 0 or pixels.max() > 255:
            raise GISError(
                f"{where}: not a CyAN map (8-bit values 0 to 255, it holds {pixels.dtype} "
                f"{pixels.min():g} to {pixels.max():g}); give the product's GeoTIFF"
            )
        index = cyan_index(pixels)
        cloud = (pixels == CYAN_CLOUD) & ~nodata
        nodata = nodata | (np.isnan(index) & ~cloud)
        cut = cyan_index(np.array(1)) if threshold is None else float(threshold)
    else:
        index = pixels.astype(np.float64)
        lo, hi = valid_range
        with np.errstate(invalid="ignore"):
            nodata = nodata | ~((index >= lo) & (index <= hi))
        if threshold is None:
            raise GISError(f"{where}: an index map with valid_range needs a threshold")
        cut = float(threshold)
    with np.errstate(invalid="ignore"):
        bloom = (index >= cut) & ~nodata
    if not (~nodata).any():
        raise GISError(f"{where}: the map has no valid pixel (every one is a flag or nodata)")
    return bloom, nodata, cloud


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
    return _classify(image, threshold, colormap)[0]


def _classify(
    image: Any, threshold: float | None, colormap: str | None
) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(bloom, nodata)`` of a bloom-map image: see :func:`bloom_pixels`.

    ``nodata`` is True where the map says nothing about the water: transparent pixels,
    NaN in a band, and pixels of a colour-mapped picture that are no colour of the map
    (white land, labels).
    """
    pixels = image.pixels if isinstance(image, GeoImage) else np.asarray(image)
    where = image.source if isinstance(image, GeoImage) and image.source else "bloom map"
    nodata = np.zeros(pixels.shape[:2], dtype=bool)
    if isinstance(image, GeoImage) and image.valid is not None:
        nodata |= ~np.asarray(image.valid, dtype=bool)
    if pixels.dtype == bool and pixels.ndim == 2:
        return pixels & ~nodata, nodata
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
            nodata |= np.isnan(index)
            return (np.nan_to_num(index, nan=-np.inf) >= cut) & ~nodata, nodata
        band = pixels[:, :, :3].astype(np.float64).mean(axis=2)  # a grey or mask picture
    else:
        band = pixels.astype(np.float64)
    finite = np.isfinite(band)
    nodata |= ~finite
    values = np.unique(band[finite])
    if len(values) == 0:
        raise GISError(f"{where}: the bloom map has no data (every pixel is NaN)")
    if threshold is None:
        if len(values) <= 2:
            return finite & (band == values[-1]) & (len(values) == 2) & ~nodata, nodata
        lo, hi = values[0], values[-1]
        scaled = np.zeros(band.shape, np.uint8)
        scaled[finite] = np.round((band[finite] - lo) / (hi - lo) * 255).astype(np.uint8)
        t, _ = cv2.threshold(scaled[finite], 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
        threshold = lo + (t + 0.5) / 255 * (hi - lo)
    with np.errstate(invalid="ignore"):
        return finite & (band >= threshold) & ~nodata, nodata


def _bloom_source(source: object, where: str) -> GeoImage | np.ndarray | Path:
    """Return a bloom map source as given (an image) or as a Path, or raise naming it."""
    if isinstance(source, (GeoImage, np.ndarray)):
        return source
    what = "a bloom map (GeoJSON, Shapefile, or an image with its world file)"
    return check_path(source, what, f"{where}: source")


def _read_bloom(source, projection: Projection, crs, world_file):
    """Return a checked bloom map source as (image, None), or (None, rings) for an outline.

    The rings are in the grid's projection; a file that is not there is refused.
    """
    if isinstance(source, GeoImage):
        return source, None
    if isinstance(source, np.ndarray):
        return GeoImage(source, source="bloom map"), None
    if Path(source).suffix.lower() in (".geojson", ".json", ".shp"):
        return None, project_rings(read_outline(source, crs=crs), projection)
    if not Path(source).is_file():
        raise GISError(
            f"{source}: bloom map not found; give a GeoJSON/Shapefile of the bloom or a "
            "georeferenced image (PNG + world file)"
        )
    return read_image(source, crs=crs, world_file=world_file), None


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
    origin = grid_origin(origin, "read_bloom_map")
    projection = check_projection(projection, "read_bloom_map")
    source = _bloom_source(source, "read_bloom_map")
    if solid is not None and np.shape(solid) != shape:
        raise GISError(f"read_bloom_map: solid has shape {np.shape(solid)}, the grid is {shape}")
    image, rings = _read_bloom(source, projection, crs, world_file)
    if rings is not None:
        bloom = water_fraction(rings, shape, spacing, origin, supersample) >= 0.5
    else:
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


#: Default ``min_patch`` (metres): the smallest bloom patch, and the widest gap between
#: patches, that the cleaning of an observed map keeps apart. 500 m (a disc of radius
#: 250 m) is about seven pixels of the 75 m Gaofen-1 map: pixel noise and single-pixel
#: streaks go, so that growth along the edge converges as the grid is refined (the start
#: and the day's end of examples/taihu_bloom_map.toml agree within about 1 % at 500, 1000
#: and 1500 cells; with 250 m the ends differ by 4 %).
DEFAULT_MIN_PATCH = 500.0
#: Most cells of the fine working grid the map is cleaned on (bounds its memory).
_MAX_WORK_CELLS = 16_000_000


@dataclass(frozen=True, eq=False)
class BloomStart:
    """The starting level set of an observed bloom map, and what cleaning it did.

    Attributes
    ----------
    phi : numpy.ndarray
        float64 (ny, nx) on the lake grid: the signed distance in metres to the cleaned
        bloom (negative inside), sampled bilinearly from the working grid; positive on
        ``solid``.
    min_patch : float
        The cleaning length in metres (0: no cleaning).
    work_spacing : tuple of float
        ``(dx, dy)`` metres of the working grid the map was cleaned on.
    map_area_m2 : float
        Bloom area of the map before cleaning (on the working grid).
    area_m2 : float
        Bloom area after cleaning.
    removed_m2 : float
        Bloom area the cleaning removed (small patches, thin spurs).
    added_m2 : float
        Area the cleaning added (gaps between close patches, narrow holes).
    cloud_share : float or None
        Fraction of the lake grid's water under cloud in the map (a product with a cloud
        flag, CyAN); None for maps without one.
    cloud_filled : bool
        Whether the clouded part was filled from a prior map (else it was left out: no
        bloom starts there).
    """

    phi: np.ndarray
    min_patch: float
    work_spacing: tuple[float, float]
    map_area_m2: float
    area_m2: float
    removed_m2: float
    added_m2: float
    cloud_share: float | None = None
    cloud_filled: bool = False


def _dilate(mask: np.ndarray, radius: float, sampling: tuple[float, float]) -> np.ndarray:
    """Points within ``radius`` metres of ``mask`` (a dilation by an exact Euclidean disc)."""
    if not mask.any():
        return mask.copy()
    return ndimage.distance_transform_edt(~mask, sampling=sampling) <= radius


def _erode(mask: np.ndarray, radius: float, sampling: tuple[float, float]) -> np.ndarray:
    """Points of ``mask`` farther than ``radius`` metres from its outside (an erosion)."""
    if mask.all():
        return mask.copy()
    return ndimage.distance_transform_edt(mask, sampling=sampling) > radius


def clean_bloom(
    bloom: np.ndarray,
    spacing: float | tuple[float, float],
    min_patch: float = DEFAULT_MIN_PATCH,
    nodata: np.ndarray | None = None,
) -> tuple[np.ndarray, float, float]:
    """Clean a bloom mask at a length in metres: a closing, then an opening.

    Both use a disc of radius ``min_patch / 2``. The closing merges patches closer than
    ``min_patch`` and fills narrower gaps and holes; the opening then drops patches (and
    spurs) that a disc of diameter ``min_patch`` does not fit in. The discs are exact
    Euclidean ones made from distance transforms (``scipy.ndimage.distance_transform_edt``),
    so the cost does not grow with the radius and the result does not depend on the
    pixel grid's orientation the way a pixel stencil's would. ``nodata`` (land, off the
    map) counts as clear water in the closing and as bloom in the opening, so that bloom
    along a shore is not eaten away because the shore cuts it; it is never bloom in the
    result.

    Parameters
    ----------
    bloom : numpy.ndarray
        bool (ny, nx), True on bloom.
    spacing : float or (float, float)
        Pixel size ``(dx, dy)`` in metres.
    min_patch : float
        The cleaning length in metres (>= 0); 0 leaves the mask as it is.
    nodata : numpy.ndarray, optional
        bool (ny, nx), True where the map has no water (land, no data).

    Returns
    -------
    cleaned : numpy.ndarray
        bool (ny, nx).
    removed_m2 : float
        Bloom area the cleaning removed.
    added_m2 : float
        Area it added.

    Raises
    ------
    GISError
        When ``min_patch`` is negative or not finite, or the arrays do not match.
    """
    dx, dy = grid_spacing(spacing, "clean_bloom")
    try:
        min_patch = float(min_patch)
    except (TypeError, ValueError):
        min_patch = math.nan
    if not math.isfinite(min_patch) or min_patch < 0:
        raise GISError(f"clean_bloom: min_patch={min_patch!r} must be a length >= 0 m")
    bloom = np.asarray(bloom, dtype=bool)
    land = np.zeros(bloom.shape, bool) if nodata is None else np.asarray(nodata, dtype=bool)
    if land.shape != bloom.shape:
        raise GISError(f"clean_bloom: nodata has shape {land.shape}, bloom {bloom.shape}")
    bloom = bloom & ~land
    if min_patch == 0:
        return bloom.copy(), 0.0, 0.0
    r, sampling = 0.5 * min_patch, (dy, dx)
    closed = _erode(_dilate(bloom, r, sampling), r, sampling)
    cleaned = _dilate(_erode(closed | land, r, sampling), r, sampling) & ~land
    cell = dx * dy
    removed = float(np.count_nonzero(bloom & ~cleaned)) * cell
    added = float(np.count_nonzero(cleaned & ~bloom)) * cell
    return cleaned, removed, added


def _signed_distance(inside: np.ndarray, sampling: tuple[float, float]) -> np.ndarray:
    """Signed distance (metres, negative inside) to the edge half-way between pixels."""
    if not inside.any():
        return np.full(inside.shape, np.inf)
    if inside.all():
        return np.full(inside.shape, -np.inf)
    half = 0.5 * min(sampling)
    out_d = ndimage.distance_transform_edt(~inside, sampling=sampling)
    in_d = ndimage.distance_transform_edt(inside, sampling=sampling)
    return np.where(inside, half - in_d, out_d - half)


def _pixel_size(image: GeoImage, projection: Projection, at: tuple[float, float]) -> float:
    """Side in metres of a square of the same area as a pixel of ``image`` near ``at``."""
    step = 100.0
    x = np.array([at[0], at[0] + step, at[0]])
    y = np.array([at[1], at[1], at[1] + step])
    lon, lat = projection.inverse(x, y)
    col, row = image.pixel_of(*from_lonlat(lon, lat, image.crs))
    jac = abs((col[1] - col[0]) * (row[2] - row[0]) - (col[2] - col[0]) * (row[1] - row[0]))
    return step / math.sqrt(jac) if jac > 0 else math.inf


def _work_grid(
    box: tuple[float, float, float, float], h: float, pad: float
) -> tuple[tuple[int, int], float, tuple[float, float]]:
    """Return a grid of spacing ``h`` on the fixed lattice ``x = (k + 1/2) h`` over ``box``.

    The lattice does not depend on the lake grid, so neither does the cleaned map.
    """
    left, bottom, right, top = box
    while True:
        i0, i1 = math.floor((left - pad) / h), math.ceil((right + pad) / h)
        j0, j1 = math.floor((bottom - pad) / h), math.ceil((top + pad) / h)
        if (i1 - i0 + 1) * (j1 - j0 + 1) <= _MAX_WORK_CELLS:
            break
        h *= math.sqrt((i1 - i0 + 1) * (j1 - j0 + 1) / _MAX_WORK_CELLS) * 1.01
    return (j1 - j0 + 1, i1 - i0 + 1), h, ((i0 + 0.5) * h, (j0 + 0.5) * h)


def read_bloom_phi(
    source: str | PathLike[str] | GeoImage | np.ndarray,
    projection: Projection,
    shape: tuple[int, int],
    spacing: float | tuple[float, float],
    origin: tuple[float, float],
    *,
    min_patch: float = DEFAULT_MIN_PATCH,
    threshold: float | None = None,
    colormap: str | None = "viridis",
    crs: object = None,
    world_file: str | PathLike[str] | None = None,
    solid: np.ndarray | None = None,
    work_spacing: float | None = None,
    product: str | None = None,
    valid_range: tuple[float, float] | None = None,
    prior: str | PathLike[str] | None = None,
) -> BloomStart:
    """Read an observed bloom map, clean it at ``min_patch`` metres and give phi0 on the grid.

    Unlike :func:`read_bloom_map`, which samples the map onto each lake grid as a mask,
    the map is read onto a fine working grid of its own (half a pixel of a georeferenced
    image, on a fixed lattice in the grid's projection, covering the lake grid's box; the
    image's own pixels for an image laid over the whole grid; ``min_patch / 4`` for a
    vector outline), cleaned there with :func:`clean_bloom`, and its signed distance is
    sampled bilinearly (``scipy.ndimage.map_coordinates``, order 1) at the lake grid's
    points. The start then does not depend on the lake grid beyond its sub-cell
    resolution: the covered area converges as the grid is refined, where a mask's pixel
    noise would not.

    Parameters
    ----------
    source : path, GeoImage or numpy.ndarray
        As for :func:`read_bloom_map`.
    projection : Projection
        The grid's projection.
    shape : tuple of int
        ``(ny, nx)`` of the grid.
    spacing : float or (float, float)
        Cell size in metres.
    origin : tuple of float
        Centre of cell ``[0, 0]``.
    min_patch : float
        Cleaning length in metres (default :data:`DEFAULT_MIN_PATCH`, 500 m): patches
        narrower than this are dropped, gaps narrower than this closed; 0 cleans nothing.
    threshold : float, optional
        The index cut (see :func:`bloom_pixels`).
    colormap : str or None
        The colormap of an index picture (default ``"viridis"``; None for masks).
    crs : int, str or pyproj.CRS, optional
        The CRS of the image's world file or of the outline.
    world_file : path, optional
        The image's world file, when not beside it with the usual name.
    solid : numpy.ndarray, optional
        The grid's ``solid``: phi is made positive (no bloom) on land.
    work_spacing : float, optional
        The working grid's spacing in metres, instead of the default above.
    product : {"cyan"}, optional
        A satellite product to decode: "cyan" is NOAA CyAN's 8-bit cyanobacteria index
        (:func:`cyan_index`; ``threshold`` in CI units, default any detection; clouds are
        unknown, land and flags no data).
    valid_range : pair of float, optional
        For a one-band index map: its valid values (others are no data); needs
        ``threshold``.
    prior : path, optional
        An earlier bloom map (any kind this function reads; a raster is decoded as
        ``product``) that fills the product's clouds; without it the clouded water is left
        out (no bloom starts there) and counted.

    Returns
    -------
    BloomStart
        phi0 on the grid and the areas the cleaning removed and added.

    Raises
    ------
    GISError
        As :func:`read_bloom_map`, and when ``min_patch`` or ``work_spacing`` is bad.
    """
    shape = grid_shape(shape, spacing, "read_bloom_phi")
    origin = grid_origin(origin, "read_bloom_phi")
    projection = check_projection(projection, "read_bloom_phi")
    source = _bloom_source(source, "read_bloom_phi")
    dx, dy = grid_spacing(spacing, "read_bloom_phi")
    ny, nx = shape
    if solid is not None and np.shape(solid) != shape:
        raise GISError(f"read_bloom_phi: solid has shape {np.shape(solid)}, the grid is {shape}")
    try:
        min_patch = float(min_patch)
    except (TypeError, ValueError):
        min_patch = math.nan
    if not math.isfinite(min_patch) or min_patch < 0:
        raise GISError(f"read_bloom_phi: min_patch={min_patch!r} must be a length >= 0 m")
    if work_spacing is not None:
        work_spacing = grid_spacing(work_spacing, "read_bloom_phi (work_spacing)")[0]
    left, bottom = origin[0] - 0.5 * dx, origin[1] - 0.5 * dy
    box = (left, bottom, left + nx * dx, bottom + ny * dy)
    pad = min_patch + 2.0 * max(dx, dy)
    image, rings = _read_bloom(source, projection, crs, world_file)
    if rings is not None:
        h = work_spacing or (0.25 * min_patch if min_patch > 0 else min(dx, dy) / 3)
        fshape, h, forigin = _work_grid(box, h, pad)
        bloom = water_fraction(rings, fshape, h, forigin, 1) >= 0.5
        nodata = None
        hx = hy = h
    cloud = None
    if image is not None:
        if product is not None or valid_range is not None:
            pixels, missing, cloud = _decode_product(image, product, threshold, valid_range)
        else:
            pixels, missing = _classify(image, threshold, colormap)
        if image.georeferenced:
            centre = (0.5 * (box[0] + box[2]), 0.5 * (box[1] + box[3]))
            h = work_spacing or 0.5 * _pixel_size(image, projection, centre)
            if not math.isfinite(h):
                raise GISError(f"{image.source or 'bloom map'}: its world file has no extent")
            fshape, h, forigin = _work_grid(box, h, pad)
            col, row = _grid_points(projection, fshape, h, forigin, image, 1)
            bloom = _sample(pixels, col, row, False)
            nodata = _sample(missing, col, row, False)
            cloud = None if cloud is None else _sample(cloud, col, row, False)
            hx = hy = h
        else:  # laid over the whole grid: the image's own pixels, row 0 south
            bloom, nodata = pixels[::-1], missing[::-1]
            cloud = None if cloud is None else cloud[::-1]
            hx, hy = (box[2] - box[0]) / bloom.shape[1], (box[3] - box[1]) / bloom.shape[0]
            forigin = (box[0] + 0.5 * hx, box[1] + 0.5 * hy)
    cloud_share = None
    if cloud is not None:
        cloud_share = _share_on_water(cloud, (hx, hy), forigin, shape, (dx, dy), origin, solid)
        if prior is not None:
            # an earlier product is decoded as the map is (its own clouds left out)
            earlier = read_bloom_phi(
                prior,
                projection,
                bloom.shape,
                (hx, hy),
                forigin,
                min_patch=0.0,
                threshold=threshold if product is not None else None,
                product=product if Path(prior).suffix.lower() in RASTER_SUFFIXES else None,
                crs=crs,
                work_spacing=min(hx, hy),
            )
            bloom = np.where(cloud, earlier.phi <= 0, bloom)
        else:
            nodata = nodata | cloud
    cleaned, removed, added = clean_bloom(bloom, (hx, hy), min_patch, nodata)
    fine_phi = _signed_distance(cleaned, (hy, hx))
    if np.isinf(fine_phi).all():
        phi = np.full(shape, fine_phi.flat[0])
    else:
        gx = (origin[0] + dx * np.arange(nx) - forigin[0]) / hx
        gy = (origin[1] + dy * np.arange(ny) - forigin[1]) / hy
        rows, cols = np.meshgrid(gy, gx, indexing="ij")
        phi = ndimage.map_coordinates(fine_phi, [rows, cols], order=1, mode="nearest")
    if solid is not None:
        land = np.asarray(solid, dtype=bool)
        phi[land] = np.maximum(phi[land], 0.5 * min(dx, dy))
    cell = hx * hy
    water = bloom if nodata is None else bloom & ~nodata
    return BloomStart(
        phi=phi,
        min_patch=min_patch,
        work_spacing=(float(hx), float(hy)),
        map_area_m2=float(np.count_nonzero(water)) * cell,
        area_m2=float(np.count_nonzero(cleaned)) * cell,
        removed_m2=removed,
        added_m2=added,
        cloud_share=cloud_share,
        cloud_filled=cloud_share is not None and prior is not None,
    )


def _share_on_water(mask, fine_spacing, fine_origin, shape, spacing, origin, solid) -> float:
    """Return the fraction of the lake grid's water points where a working-grid mask is set."""
    ny, nx = shape
    gx = np.rint((origin[0] + spacing[0] * np.arange(nx) - fine_origin[0]) / fine_spacing[0])
    gy = np.rint((origin[1] + spacing[1] * np.arange(ny) - fine_origin[1]) / fine_spacing[1])
    cols = np.clip(gx.astype(int), 0, mask.shape[1] - 1)
    rows = np.clip(gy.astype(int), 0, mask.shape[0] - 1)
    on_grid = mask[np.ix_(rows, cols)]
    water = np.ones(shape, bool) if solid is None else ~np.asarray(solid, bool)
    return float(on_grid[water].mean()) if water.any() else 0.0

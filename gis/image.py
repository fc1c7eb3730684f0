"""The image path (paper section IV): top-view images -> water mask -> boundary grid.

Step 1 segments water from land with GrabCut (``cv2.grabCut``), the paper's equation (1):
T = 0 on water (foreground), 1 on land (background). Step 2 maps every grid cell to the
patch of pixels it covers, averages T over the patch (equation 2, F) and marks the cell
solid where F >= 0.5 (equation 3, V). Images are in their own orientation (row 0 at the
top, north up); the grids returned follow DESIGN.md (row 0 south).
"""

from __future__ import annotations

import contextlib
import logging
import os
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pyproj
from scipy.interpolate import RectBivariateSpline

from ._checks import check_path, shown
from ._crs import WGS84, crs_from_prj, from_lonlat, parse_crs
from ._errors import GISError
from ._raster import RASTER_SUFFIXES, read_raster
from .projection import Projection, check_projection
from .rasterize import check_grid_size, grid_origin, grid_shape, grid_spacing

__all__ = [
    "GeoImage",
    "patch_average",
    "read_image",
    "sample_image",
    "segment_water",
    "voxelize_geoimage",
    "voxelize_image",
]

_WORLD_SUFFIXES = {
    ".png": (".pgw", ".pngw"),
    ".jpg": (".jgw", ".jpgw"),
    ".jpeg": (".jgw", ".jpegw"),
    ".tif": (".tfw", ".tifw"),
    ".tiff": (".tfw", ".tiffw"),
}


@dataclass(frozen=True, eq=False)
class GeoImage:
    """An image with (optionally) its place on the map.

    Attributes
    ----------
    pixels : numpy.ndarray
        (H, W, 3) uint8 RGB, or (H, W) for one band; row 0 is the top (north).
    transform : tuple of float or None
        World-file affine ``(A, D, B, E, C, F)``: the centre of pixel (col, row) lies at
        ``X = A col + B row + C``, ``Y = D col + E row + F`` in ``crs``. None when the
        image has no georeference.
    crs : pyproj.CRS or None
        The CRS of ``X, Y`` (None: lon/lat WGS84 when there is a transform).
    source : str
        The file it came from.
    valid : numpy.ndarray or None
        (H, W) bool, False on transparent pixels (alpha 0); None when all are valid.
    """

    pixels: np.ndarray
    transform: tuple[float, float, float, float, float, float] | None = None
    crs: pyproj.CRS | None = None
    source: str = ""
    valid: np.ndarray | None = None

    def __post_init__(self) -> None:
        where = self.source or "image"
        pixels = _image_array(self.pixels, where)
        object.__setattr__(self, "pixels", pixels)
        if self.transform is not None:
            transform = _affine(self.transform)
            if transform is None:
                raise GISError(
                    f"{where}: transform={self.transform!r} must be the six finite numbers "
                    "A D B E C F of a world file, with A E - B D != 0"
                )
            object.__setattr__(self, "transform", transform)
        if self.valid is not None and np.shape(self.valid) != pixels.shape[:2]:
            raise GISError(
                f"{where}: valid has shape {np.shape(self.valid)}, the pixels "
                f"{pixels.shape[:2]}; give a bool (H, W) mask or None"
            )

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)`` in pixels."""
        return int(self.pixels.shape[0]), int(self.pixels.shape[1])

    @property
    def georeferenced(self) -> bool:
        """True when the image has a world-file transform."""
        return self.transform is not None

    def pixel_of(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Map coordinates in ``crs`` to fractional pixel (col, row) (centres at integers).

        Parameters
        ----------
        x, y : numpy.ndarray
            Coordinates in the image's CRS.

        Returns
        -------
        col, row : numpy.ndarray
            Fractional pixel coordinates.
        """
        if self.transform is None:
            raise GISError(f"{self.source or 'image'}: has no georeference (world file)")
        a, d, b, e, c, f = self.transform
        det = a * e - b * d
        dx, dy = np.asarray(x) - c, np.asarray(y) - f
        return (e * dx - b * dy) / det, (-d * dx + a * dy) / det


def _affine(values: object) -> tuple[float, float, float, float, float, float] | None:
    """Return ``values`` as a world-file affine (six finite numbers, A E - B D != 0), or None."""
    try:
        t = tuple(float(v) for v in values)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        return None
    if len(t) != 6 or not np.all(np.isfinite(t)) or t[0] * t[3] - t[1] * t[2] == 0:
        return None
    return t  # type: ignore[return-value]


def _image_array(pixels: object, where: str) -> np.ndarray:
    """Return ``pixels`` as an (H, W) or (H, W, bands) array of numbers, or raise."""
    try:
        arr = np.asarray(pixels)
    except ValueError:  # ragged nested lists
        arr = np.asarray(None)
    if arr.dtype.kind not in "biuf":
        raise GISError(
            f"{where}: pixels of dtype {arr.dtype} are not an image; give numbers (uint8 RGB, "
            "or one band of values)"
        )
    if arr.ndim not in (2, 3) or min(arr.shape[:2]) < 1:
        raise GISError(
            f"{where}: pixels of shape {arr.shape} are not an image; give (H, W), (H, W, 3) "
            "RGB or (H, W, 4) RGBA"
        )
    return arr


@contextlib.contextmanager
def _c_stderr_to_log(path: Path) -> Iterator[None]:
    """Send what C libraries print to stderr meanwhile (libpng's warnings) to the log.

    libpng writes its warnings ("iCCP: known incorrect sRGB profile", "Not enough image
    data") straight to file descriptor 2, past Python; they go to the ``bloomfront``
    logger instead, so that a bad image gives one line, the error.
    """
    try:
        saved = os.dup(2)
    except OSError:  # no stderr to redirect
        yield
        return
    with tempfile.TemporaryFile() as caught:
        os.dup2(caught.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            caught.seek(0)
            text = caught.read().decode(errors="replace").strip()
            if text:
                logging.getLogger("bloomfront").info("reading %s: %s", path, text)


def _read_world_file(path: Path) -> tuple[float, float, float, float, float, float]:
    try:
        transform = _affine(path.read_text(errors="replace").split())
    except OSError:
        transform = None
    if transform is None:
        raise GISError(
            f"{path}: not a world file (needs six finite numbers A D B E C F, one a line, with "
            "A E - B D != 0); fix it or leave it out"
        )
    return transform


def read_image(
    path: str | PathLike[str],
    *,
    crs: object = None,
    world_file: str | PathLike[str] | bool | None = None,
) -> GeoImage:
    """Read a top-view image (PNG, JPEG, GeoTIFF, ...) and its georeference.

    Parameters
    ----------
    path : str or os.PathLike
        The image.
    crs : int, str or pyproj.CRS, optional
        The CRS of the world file's coordinates (a world file does not say): for example
        ``"EPSG:32651"``. Default: the CRS of an ``<image>.prj`` beside the image, else a
        GeoTIFF's own EPSG code, else lon/lat WGS84.
    world_file : str or os.PathLike, optional
        The world file; default ``<image>.pgw`` / ``.pngw`` / ``.jgw`` / ``.tfw`` / ``.wld``
        beside the image, when there is one (it wins over a GeoTIFF's own tags);
        ``False`` ignores all georeference.

    Returns
    -------
    GeoImage
        RGB pixels (row 0 at the top), the transform and CRS when georeferenced.

    Raises
    ------
    GISError
        When the file is missing or not an image, or the world file or CRS is bad.
    """
    path = check_path(path, "an image (PNG, JPEG or GeoTIFF)", "read_image: path")
    if not path.is_file():
        raise GISError(f"{path}: image file not found; give the path of a PNG, JPEG or GeoTIFF")
    valid = None
    tif_transform, tif_crs = None, None
    if path.suffix.lower() in RASTER_SUFFIXES:
        raster = read_raster(path)
        pixels, tif_transform, tif_crs, valid = (
            raster.pixels,
            raster.transform,
            raster.crs,
            raster.valid,
        )
        if pixels.ndim == 3 and pixels.shape[2] > 3:  # a multi-band product: its first 3
            pixels = pixels[:, :, :3]
        elif pixels.ndim == 3 and pixels.shape[2] == 2:  # grey and alpha
            alpha = pixels[:, :, 1] > 0
            valid = alpha if valid is None else valid & alpha
            pixels = pixels[:, :, 0]
    else:
        try:
            with _c_stderr_to_log(path):
                raw = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
        except cv2.error as exc:  # OpenCV 5 raises where 4 returned None (2**30 pixels)
            reason = str(exc).strip().splitlines()[-1]
            too_big = "CV_IO_MAX_IMAGE_PIXELS" in reason or "validateInputImageSize" in reason
            raise GISError(
                f"{path}: the image is too big to read (over 2**30 pixels); crop or "
                "downsample it first"
                if too_big
                else f"{path}: OpenCV cannot read the image ({reason}); give a PNG, JPEG "
                "or GeoTIFF file"
            ) from None
        except MemoryError:
            raise GISError(
                f"{path}: the image does not fit in memory; crop or downsample it first"
            ) from None
        if raw is None:
            raise GISError(
                f"{path}: not an image OpenCV can read; give a PNG, JPEG or GeoTIFF file"
            )
        if raw.dtype != np.uint8:
            raw = cv2.normalize(raw, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
        if raw.ndim == 3 and raw.shape[2] == 4:
            valid = raw[:, :, 3] > 0
            if valid.all():
                valid = None
            pixels = cv2.cvtColor(raw, cv2.COLOR_BGRA2RGB)
        elif raw.ndim == 3:
            pixels = cv2.cvtColor(raw, cv2.COLOR_BGR2RGB)
        else:
            pixels = raw
    if world_file is False:
        world = None
        tif_transform = None
    elif world_file is None:
        suffixes = _WORLD_SUFFIXES.get(path.suffix.lower(), ()) + (".wld",)
        found = [path.with_suffix(s) for s in suffixes if path.with_suffix(s).is_file()]
        world = found[0] if found else None
    else:
        world = check_path(world_file, "a world file (.pgw, .jgw, .tfw, .wld)", "world_file")
        if not world.is_file():
            raise GISError(f"{world}: world file not found; give its path or leave it out")
    transform = _read_world_file(world) if world is not None else tif_transform
    crs_obj = None
    if transform is not None:
        if crs is not None:
            crs_obj = parse_crs(crs, str(path))
        elif path.with_suffix(".prj").is_file():
            crs_obj = crs_from_prj(path.with_suffix(".prj"))
        elif tif_crs is not None:
            crs_obj = None if tif_crs == WGS84 else tif_crs
        else:
            c, f = transform[4], transform[5]
            if abs(c) > 180 or abs(f) > 90:
                raise GISError(
                    f"{world or path}: the image's origin ({c:.6g}, {f:.6g}) is not lon/lat; "
                    "say the image's CRS with crs=..., for example crs='EPSG:32651' "
                    "for UTM zone 51N"
                )
    return GeoImage(pixels, transform, crs_obj, str(path), valid)


def _as_pixels(image: Any) -> tuple[np.ndarray, np.ndarray | None, str]:
    if isinstance(image, GeoImage):
        return image.pixels, image.valid, image.source or "image"
    if isinstance(image, (str, PathLike)):
        img = read_image(image)
        return img.pixels, img.valid, img.source
    arr = _image_array(image, "image")
    if arr.ndim == 3 and arr.shape[2] not in (1, 2, 3, 4):
        raise GISError(
            f"image of shape {arr.shape} is not an image; give (H, W), (H, W, 2) grey and "
            "alpha, (H, W, 3) RGB or (H, W, 4) RGBA"
        )
    if min(arr.shape[:2]) < 2:
        raise GISError(f"image of shape {arr.shape} is too small; give at least 2 x 2 pixels")
    valid = None
    if arr.ndim == 3 and arr.shape[2] in (2, 4):  # the last band is alpha
        valid = arr[:, :, -1] > 0
        arr = arr[:, :, :-1]
    if arr.ndim == 3 and arr.shape[2] == 1:
        arr = arr[:, :, 0]
    return arr, valid, "image"


def _to_rgb8(pixels: np.ndarray) -> np.ndarray:
    if pixels.dtype == bool:
        pixels = pixels.astype(np.uint8) * 255
    if pixels.dtype != np.uint8:
        p = pixels.astype(np.float64)
        finite = p[np.isfinite(p)]
        lo, hi = (finite.min(), finite.max()) if finite.size else (0.0, 0.0)
        p = (p - lo) / (hi - lo) * 255 if hi > lo else np.zeros_like(p)
        pixels = np.nan_to_num(p, nan=0.0, posinf=255.0, neginf=0.0).astype(np.uint8)
    if pixels.ndim == 2:
        pixels = np.repeat(pixels[:, :, None], 3, axis=2)
    return np.ascontiguousarray(pixels)


_CLUSTERS = 4


def _water_score(lab: np.ndarray) -> float:
    # water in a top view: blue (Lab b* < 0) and darker than land
    return float(-(lab[2] - 128.0) - 0.25 * lab[0] * 100.0 / 255.0)


def _clusters(rgb: np.ndarray, valid: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Cluster the colours (k-means in Lab, seeded, so deterministic): labels, centres."""
    h, w = rgb.shape[:2]
    lab = cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB).reshape(-1, 3).astype(np.float32)
    pool = lab[valid.ravel()] if valid is not None else lab
    sample = pool[:: max(1, len(pool) // 60_000)]
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 20, 0.5)
    k = min(_CLUSTERS, len(np.unique(sample, axis=0)))
    cv2.setRNGSeed(20240530)
    _, _, centres = cv2.kmeans(sample, k, None, criteria, 3, cv2.KMEANS_PP_CENTERS)
    label = np.empty(len(lab), dtype=np.int64)
    for a in range(0, len(lab), 1 << 18):
        d = ((lab[a : a + (1 << 18), None, :] - centres[None, :, :]) ** 2).sum(axis=2)
        label[a : a + (1 << 18)] = np.argmin(d, axis=1)
    return label.reshape(h, w), centres


def _water_clusters(label: np.ndarray, centres: np.ndarray, frame: tuple) -> np.ndarray:
    """Pick the water clusters.

    Water clusters are those rare in the frame's corners (the image's or the hint
    rectangle's: squares of a tenth of its shorter side), where land is: at most half as
    common there as in the whole frame. A lake in a top view often touches the frame's
    edges, but seldom fills its corners. Failing that, the bluest, darkest cluster.
    """
    k = len(centres)
    inside = label[frame]
    c = max(2, min(inside.shape) // 10)
    corners = np.concatenate(
        [inside[:c, :c], inside[:c, -c:], inside[-c:, :c], inside[-c:, -c:]], axis=None
    )
    share_all = np.bincount(inside.ravel(), minlength=k) / inside.size
    share_corners = np.bincount(corners, minlength=k) / corners.size
    water = (share_all > 0) & (share_corners < 0.5 * share_all)
    if not water.any() or water.all():
        water = np.zeros(k, bool)
        water[int(np.argmax([_water_score(c) for c in centres]))] = True
    return water


def _two_groups(centres: np.ndarray) -> np.ndarray:
    """Split the colour clusters in two by single linkage (merge the closest first)."""
    group = np.arange(len(centres))
    d = np.linalg.norm(centres[:, None, :] - centres[None, :, :], axis=2)
    pairs = sorted((d[i, j], i, j) for i in range(len(d)) for j in range(i + 1, len(d)))
    for _, i, j in pairs:
        if len(np.unique(group)) <= 2:
            break
        group[group == group[j]] = group[i]
    return (group != group[0]).astype(np.int64)


def _initial_labels(rgb: np.ndarray, valid: np.ndarray | None, hint: Any) -> np.ndarray:
    """Build GrabCut's starting mask.

    The colours are clustered (k-means in Lab, 4 clusters); clusters rare in the image's
    corners (where land is, in a view of a lake) are probable water, the rest probable
    land. A hint overrides: a rectangle (outside it is land; its corners play the image's),
    a rough mask (used as the start), or water seed points (the clusters are split in two
    groups by colour, and the seeds' group is water).
    """
    h, w = rgb.shape[:2]
    label, centres = _clusters(rgb, valid)
    frame = (slice(None), slice(None))
    outside = None
    seeds = None
    if hint is not None:
        hint_arr = np.asarray(hint)
        if hint_arr.dtype.kind not in "biuf" or not np.all(np.isfinite(hint_arr)):
            raise GISError(
                "hint must be numbers: a rectangle (x, y, width, height), a water mask or "
                f"seed points (col, row); got {str(hint)[:60]!r}"
            )
        if hint_arr.shape == (h, w):
            mask = hint_arr
            if mask.dtype == bool:
                mask = np.where(mask, cv2.GC_PR_FGD, cv2.GC_PR_BGD)
            mask = mask.astype(np.uint8)
            if valid is not None:
                mask[~valid] = cv2.GC_BGD
            return mask
        if hint_arr.ndim == 1 and hint_arr.shape == (4,):
            x, y, rw, rh = (int(v) for v in hint_arr)
            x0, y0, x1, y1 = max(0, x), max(0, y), min(w, x + rw), min(h, y + rh)
            if x1 - x0 < 2 or y1 - y0 < 2:
                raise GISError(
                    f"hint rectangle {tuple(int(v) for v in hint_arr)} (x, y, width, height) "
                    f"must cover at least 2 x 2 pixels of the {w} x {h} image"
                )
            frame = (slice(y0, y1), slice(x0, x1))
            outside = np.ones((h, w), bool)
            outside[frame] = False
        elif hint_arr.ndim == 2 and hint_arr.shape[1] == 2 and len(hint_arr) >= 1:
            seeds = np.round(hint_arr).astype(int)
            if not (
                np.all((seeds[:, 0] >= 0) & (seeds[:, 0] < w))
                and np.all((seeds[:, 1] >= 0) & (seeds[:, 1] < h))
            ):
                raise GISError(
                    f"hint seed points must be (col, row) pixels inside the {w} x {h} image"
                )
        else:
            raise GISError(
                f"hint of shape {hint_arr.shape} not understood; give a rectangle (x, y, "
                f"width, height), a rough water mask of shape ({h}, {w}), or water seed "
                "points as an (n, 2) array of (col, row)"
            )
    if seeds is not None:
        group = _two_groups(centres)
        votes = np.bincount(group[label[seeds[:, 1], seeds[:, 0]]], minlength=2)
        water = group == int(np.argmax(votes))
    else:
        water = _water_clusters(label, centres, frame)
    mask = np.where(water[label], cv2.GC_PR_FGD, cv2.GC_PR_BGD).astype(np.uint8)
    if outside is not None:
        mask[outside] = cv2.GC_BGD
    if seeds is not None:
        radius = max(1, min(h, w) // 100)
        for col, row in seeds:
            cv2.circle(mask, (int(col), int(row)), radius, int(cv2.GC_FGD), -1)
    if valid is not None:
        mask[~valid] = cv2.GC_BGD
    return mask


def segment_water(
    image: Any, hint: Any = None, *, iterations: int = 3, max_pixels: int = 4_000_000
) -> np.ndarray:
    """Segment water from land in a top-view image with GrabCut (paper eq. 1).

    GrabCut is started automatically: the colours are grouped in four clusters (k-means in
    Lab, seeded); clusters that are rare in the image's corners - where the land around a
    lake is, even when the lake touches the image's edges - are probable water, the others
    probable land (if none is rare there, the bluest, darkest cluster is water). This
    suits an ordinary top view of a lake where water has colours of its own; for a crop
    inside a lake, or other hard images, a hint helps.

    Parameters
    ----------
    image : array_like, GeoImage or path
        (H, W, 3) RGB (uint8, or any numbers scaled to 0..255), (H, W) grey, or
        (H, W, 4) RGBA (transparent pixels are land). A bool (H, W) array is taken as
        the water mask itself and returned as is.
    hint : optional
        A rectangle ``(x, y, width, height)`` in pixels that holds all the water (outside:
        land); a rough water mask (H, W) (bool: True water, or uint8 GrabCut labels
        ``cv2.GC_*``); or water seed points, an (n, 2) array of (col, row).
    iterations : int
        GrabCut iterations (default 3).
    max_pixels : int
        Larger images are segmented on a copy scaled down to this many pixels and the
        result scaled back (GrabCut takes about 2 s per million pixels).

    Returns
    -------
    numpy.ndarray
        bool (H, W), True on water, in the image's orientation (row 0 at the top).

    Raises
    ------
    GISError
        When the image has no water (a single colour, or GrabCut finds none), or the
        hint is not understood.
    """
    for name, value, least in (("iterations", iterations, 1), ("max_pixels", max_pixels, 4)):
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < least:
            raise GISError(f"segment_water: {name}={value!r} must be a whole number >= {least}")
    pixels, valid, where = _as_pixels(image)
    if pixels.dtype == bool and pixels.ndim == 2:
        water = pixels.copy()
    else:
        rgb = _to_rgb8(pixels)
        flat = rgb.reshape(-1, 3)[valid.ravel()] if valid is not None else rgb.reshape(-1, 3)
        if len(flat) == 0 or float(flat.astype(np.float32).std(axis=0).max()) < 2.0:
            raise GISError(
                f"{where}: no water found: the image is a single colour, so water and land "
                "cannot be told apart; give a top view where water has its own colour, or "
                "a hint"
            )
        mask = _initial_labels(rgb, valid, hint)
        h, w = mask.shape
        small = h * w > max_pixels
        if small:
            f = np.sqrt(max_pixels / (h * w))
            size = (max(2, int(w * f)), max(2, int(h * f)))
            rgb = cv2.resize(rgb, size, interpolation=cv2.INTER_AREA)
            mask = cv2.resize(mask, size, interpolation=cv2.INTER_NEAREST)
        bgd, fgd = np.zeros((1, 65)), np.zeros((1, 65))
        fg = (mask == cv2.GC_FGD) | (mask == cv2.GC_PR_FGD)
        if fg.all() or not fg.any():
            water = fg
        else:
            try:
                cv2.grabCut(rgb, mask, None, bgd, fgd, iterations, cv2.GC_INIT_WITH_MASK)
            except cv2.error as exc:  # pragma: no cover - OpenCV refusing a mask
                raise GISError(f"{where}: GrabCut failed ({exc}); try another hint") from None
            water = (mask == cv2.GC_FGD) | (mask == cv2.GC_PR_FGD)
        if small:
            water = cv2.resize(water.astype(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST)
            water = water.astype(bool)
    if valid is not None:
        water &= valid
    if water.mean() < 1e-4:
        raise GISError(
            f"{where}: no water found in the image ({int(water.sum())} water pixels); give "
            "a top view that shows the lake, or a hint (a rectangle around the water or "
            "seed points on it)"
        )
    return water


def _patch_bounds(n_pixels: int, n_cells: int) -> tuple[np.ndarray, np.ndarray]:
    """Return the lower and upper (inclusive) pixel index of the patch of each cell along one axis.

    The paper's mapping: when the image is coarser (I <= R), P_L = P_U = floor(I/R x)
    (one pixel); when finer, the patch runs from floor(I/R x) to the last pixel that
    overlaps the cell, ceil(I/R (x+1)) - 1.
    """
    x = np.arange(n_cells)
    ratio = n_pixels / n_cells
    lower = np.floor(ratio * x + 1e-9).astype(np.int64)
    if n_pixels <= n_cells:
        upper = lower.copy()
    else:
        upper = np.ceil(ratio * (x + 1) - 1e-9).astype(np.int64) - 1
    return np.clip(lower, 0, n_pixels - 1), np.clip(upper, 0, n_pixels - 1)


def patch_average(background: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Compute the paper's F (equation 2): the mean of T over each cell's pixel patch.

    Parameters
    ----------
    background : numpy.ndarray
        T, (H, W) with 1 on land (background) and 0 on water, row 0 at the top.
    shape : tuple of int
        ``(R_y, R_x)``: the grid's rows and columns.

    Returns
    -------
    numpy.ndarray
        float64 ``shape``, in the image's orientation (row 0 at the top).
    """
    t = np.asarray(background, dtype=np.float64)
    ry, rx = shape
    rl, ru = _patch_bounds(t.shape[0], ry)
    cl, cu = _patch_bounds(t.shape[1], rx)
    integral = np.zeros((t.shape[0] + 1, t.shape[1] + 1))
    integral[1:, 1:] = t.cumsum(axis=0).cumsum(axis=1)
    r0, r1 = rl[:, None], ru[:, None] + 1
    c0, c1 = cl[None, :], cu[None, :] + 1
    total = integral[r1, c1] - integral[r0, c1] - integral[r1, c0] + integral[r0, c0]
    return total / ((r1 - r0) * (c1 - c0))


def _grid_shape(cells: Any, h: int, w: int) -> tuple[int, int]:
    """``(ny, nx)`` of a grid over an (h, w) image: ``cells`` along its longer side, or a pair."""
    if isinstance(cells, (int, np.integer)) and not isinstance(cells, bool):
        n = int(cells)
        if n < 2:
            raise GISError(f"cells={cells!r} must be 2 or more")
        ny, nx = (max(1, round(n * h / w)), n) if w >= h else (n, max(1, round(n * w / h)))
    else:
        try:
            ny, nx = (int(v) for v in cells)
        except (TypeError, ValueError):
            raise GISError(
                f"cells={cells!r} must be an integer (cells along the longer side) or (ny, nx)"
            ) from None
        if ny < 1 or nx < 1:
            raise GISError(f"cells={cells!r}: (ny, nx) must be positive")
    check_grid_size(nx, ny, None, "voxelize_image")
    return ny, nx


def voxelize_image(image: Any, cells: int | tuple[int, int], hint: Any = None) -> np.ndarray:
    """Voxelize a top-view image into a ``solid`` grid (the paper's image path).

    GrabCut separates water (foreground, T = 0) from land (background, T = 1); each grid
    cell is mapped to its pixel patch (one pixel when the image is coarser than the grid
    along an axis, the pixels it covers when finer), F is the mean of T over the patch and
    the cell is solid where ``F >= 0.5`` (equations 1-3). The image spans the grid; pixels
    are taken as square when ``cells`` is one number.

    Parameters
    ----------
    image : array_like, GeoImage or path
        The top view, north up (see :func:`segment_water`); a bool (H, W) array is used
        as the water mask directly.
    cells : int or (int, int)
        The grid: cells along the image's longer side, or ``(ny, nx)``.
    hint : optional
        Passed to :func:`segment_water`.

    Returns
    -------
    numpy.ndarray
        ``solid``, bool (ny, nx), True on land; row 0 south (the image's bottom row).

    Raises
    ------
    GISError
        When the image has no water, or ``cells`` is bad or too big for memory.
    """
    if isinstance(image, (str, PathLike)):
        image = read_image(image)
    pixels, _, _ = _as_pixels(image)
    shape = _grid_shape(cells, pixels.shape[0], pixels.shape[1])
    water = segment_water(image, hint)
    f = patch_average(~water, shape)
    return np.ascontiguousarray((f >= 0.5)[::-1])


def _grid_points(
    projection: Projection,
    shape: tuple[int, int],
    spacing: float | tuple[float, float],
    origin: tuple[float, float],
    image: GeoImage,
    supersample: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Pixel (col, row) of ``supersample**2`` points in each cell: (ny * s, nx * s) each.

    Raises when the image has no georeference, the grid is bad or too big, or no point
    of the grid falls on the image.
    """
    if not isinstance(image, GeoImage):
        raise GISError(
            f"image={shown(image)} (type {type(image).__name__}) is not a gis.GeoImage; "
            "read it with gis.read_image(path) (a georeferenced image: with its world file)"
        )
    projection = check_projection(projection, image.source or "image")
    where = image.source or "image"
    if image.transform is None:
        raise GISError(
            f"{where}: has no georeference, so it cannot be placed on "
            "the lake's grid; give its world file (.pgw) and crs, or use "
            "voxelize_image(image, cells=(ny, nx)) to lay it over the whole grid"
        )
    ny, nx = grid_shape(shape, spacing, where)
    dx, dy = grid_spacing(spacing, where)
    origin = grid_origin(origin, where)
    s = int(supersample)
    off = (np.arange(s) + 0.5) / s - 0.5
    xs = origin[0] + dx * (np.arange(nx)[:, None] + off[None, :]).ravel()
    ys = origin[1] + dy * (np.arange(ny)[:, None] + off[None, :]).ravel()

    def exact(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        lon, lat = projection.inverse(*np.meshgrid(x, y))
        return image.pixel_of(*from_lonlat(lon, lat, image.crs))

    # the map is smooth: exact on a lattice every 16 samples, bicubic in between (the
    # error is far below a millimetre), unless the grid is small
    step = 16
    if len(xs) < 8 * step or len(ys) < 8 * step:
        col, row = exact(xs, ys)
    else:
        kx = np.unique(np.r_[np.arange(0, len(xs), step), len(xs) - 1])
        ky = np.unique(np.r_[np.arange(0, len(ys), step), len(ys) - 1])
        col_c, row_c = exact(xs[kx], ys[ky])
        col = RectBivariateSpline(ys[ky], xs[kx], col_c)(ys, xs)
        row = RectBivariateSpline(ys[ky], xs[kx], row_c)(ys, xs)
    if not _on_image(image.shape, col, row).any():
        h, w = image.shape
        lon, lat = projection.inverse(xs[len(xs) // 2], ys[len(ys) // 2])
        raise GISError(
            f"{where}: the image ({w} x {h} pixels) does not overlap the grid centred at "
            f"lon {float(lon):.5f}, lat {float(lat):.5f}; check its world file and its crs "
            "(a world file in metres needs crs=..., e.g. 'EPSG:32651')"
        )
    return col, row


def _on_image(shape: tuple[int, int], col: np.ndarray, row: np.ndarray) -> np.ndarray:
    """Tell where the nearest pixel of fractional (col, row) lies on an image of ``shape``."""
    h, w = shape
    c, r = np.rint(col), np.rint(row)
    return (c >= 0) & (c < w) & (r >= 0) & (r < h)


def _sample(values: np.ndarray, col: np.ndarray, row: np.ndarray, fill: Any) -> np.ndarray:
    """Pick the pixel of ``values`` nearest each fractional (col, row); ``fill`` off the image."""
    inside = _on_image(values.shape[:2], col, row)
    c, r = np.where(inside, np.rint(col), 0), np.where(inside, np.rint(row), 0)
    c, r = c.astype(np.int64), r.astype(np.int64)
    out = np.empty(col.shape + values.shape[2:], dtype=np.result_type(values, np.asarray(fill)))
    out[...] = fill
    out[inside] = values[r[inside], c[inside]]
    return out


def _cells(a: np.ndarray, shape: tuple[int, int], s: int) -> np.ndarray:
    ny, nx = shape
    return (
        a.reshape(ny, s, nx, s, *a.shape[2:]).swapaxes(1, 2).reshape(ny, nx, s * s, *a.shape[2:])
    )


def sample_image(
    image: GeoImage,
    projection: Projection,
    shape: tuple[int, int],
    spacing: float | tuple[float, float],
    origin: tuple[float, float],
    *,
    fill: Any = 255,
) -> tuple[np.ndarray, np.ndarray]:
    """Place a georeferenced image on a grid: its pixel at each cell centre.

    Each cell centre is taken to lon/lat by ``projection.inverse``, then to the image's
    CRS and pixel (nearest), so the result lines up with :func:`rasterize`'s grid.

    Parameters
    ----------
    image : GeoImage
        A georeferenced image (:func:`read_image` with a world file).
    projection : Projection
        The grid's projection.
    shape : tuple of int
        ``(ny, nx)``.
    spacing : float or (float, float)
        Cell size in metres.
    origin : tuple of float
        Centre of cell ``[0, 0]``.
    fill : scalar
        The value for cells outside the image (default 255, white).

    Returns
    -------
    values : numpy.ndarray
        (ny, nx) or (ny, nx, 3), row 0 south.
    inside : numpy.ndarray
        bool (ny, nx), True where the cell centre lies on the image.

    Raises
    ------
    GISError
        When the image has no georeference or does not overlap the grid, or the grid is
        bad or too big for memory.
    """
    col, row = _grid_points(projection, shape, spacing, origin, image, 1)
    inside = _on_image(image.shape, col, row)
    if image.valid is not None:
        inside &= _sample(image.valid, col, row, False)
    return _sample(image.pixels, col, row, fill), inside


def voxelize_geoimage(
    image: GeoImage,
    projection: Projection,
    shape: tuple[int, int],
    spacing: float | tuple[float, float],
    origin: tuple[float, float],
    *,
    hint: Any = None,
    water: np.ndarray | None = None,
    supersample: int = 3,
) -> np.ndarray:
    """Voxelize a georeferenced image onto a given (lake) grid: ``solid``.

    Water is segmented at the image's own resolution (:func:`segment_water`), then each
    grid cell is sampled at ``supersample**2`` points taken to image pixels through the
    projection and the image's CRS; F is the land fraction of the samples (points off the
    image count as land) and the cell is solid where ``F >= 0.5``.

    Parameters
    ----------
    image : GeoImage
        A georeferenced image.
    projection : Projection
        The grid's projection.
    shape : tuple of int
        ``(ny, nx)``.
    spacing : float or (float, float)
        Cell size in metres.
    origin : tuple of float
        Centre of cell ``[0, 0]``.
    hint : optional
        Passed to :func:`segment_water`.
    water : numpy.ndarray, optional
        A water mask (H, W) already computed for ``image`` (skips GrabCut).
    supersample : int
        Samples per cell along each axis (default 3).

    Returns
    -------
    numpy.ndarray
        ``solid``, bool (ny, nx), row 0 south.

    Raises
    ------
    GISError
        When the image has no georeference, no water or does not overlap the grid, or
        the grid is bad or too big for memory.
    """
    col, row = _grid_points(projection, shape, spacing, origin, image, supersample)
    if water is None:
        water = segment_water(image, hint)
    land = _sample(~np.asarray(water, bool), col, row, True)
    f = _cells(land, shape, supersample).mean(axis=2)
    return f >= 0.5

"""The observed bloom density of a start from an index map, on the lake grid.

Where the start comes from an index map (``[seed_map]``: a colour-mapped NDVI picture, a
one-band index GeoTIFF with ``valid_range``, NOAA CyAN), the bloom texture's opacity follows
the observed index: :func:`observed_density` samples it at the lake grid's nodes and scales
it to a density in [0, 1] between the map's threshold and the top of its range, and
:class:`app._texture.BloomImage` draws it. A mask or an outline of the bloom says nothing of
its density: none is made, and the bloom is drawn at ``render.bloom_opacity``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

import gis
from gis.bloom import DEFAULT_COLOUR_THRESHOLD, cyan_index

if TYPE_CHECKING:
    import solver
    from app.scenario import SeedMapSpec

__all__ = ["index_density", "observed_density"]

_OUTLINE_SUFFIXES = (".geojson", ".json", ".shp")


def index_density(index: np.ndarray, cut: float, top: float) -> np.ndarray:
    """Scale an index to a density: 0 at ``cut`` (the bloom threshold), 1 at ``top``.

    Parameters
    ----------
    index : numpy.ndarray
        Index values; NaN where there is no observation.
    cut, top : float
        The map's threshold and the top of its valid range (``top > cut``).

    Returns
    -------
    numpy.ndarray
        float64 in [0, 1] where ``index >= cut`` (the observed bloom), NaN elsewhere:
        clear water and no data are no observation of the bloom.
    """
    index = np.asarray(index, dtype=float)
    if not top > cut:
        raise ValueError(f"top ({top!r}) must be above the threshold ({cut!r})")
    with np.errstate(invalid="ignore"):
        scaled = np.clip((index - cut) / (top - cut), 0.0, 1.0)
        return np.where(index >= cut, scaled, np.nan)


def _on_grid(
    image: gis.GeoImage, domain: solver.Domain, projection: gis.Projection
) -> tuple[np.ndarray, np.ndarray]:
    """Return the image's pixel nearest each node (ny, nx, ...) as float, row 0 south.

    A georeferenced image is placed with :func:`gis.sample_image`; one without
    georeference is laid over the whole grid, as :func:`gis.bloom.read_bloom_phi` lays it.
    Also returns a mask (ny, nx) of the nodes on valid pixels.
    """
    if image.georeferenced:
        values, inside = gis.sample_image(
            image, projection, domain.shape, domain.spacing, domain.origin, fill=0
        )
        return np.asarray(values, dtype=float), inside
    ny, nx = domain.shape
    h, w = image.shape
    rows = h - 1 - np.minimum(((np.arange(ny) + 0.5) / ny * h).astype(int), h - 1)
    cols = np.minimum(((np.arange(nx) + 0.5) / nx * w).astype(int), w - 1)
    values = np.asarray(image.pixels, dtype=float)[np.ix_(rows, cols)]
    inside = (
        np.ones(domain.shape, bool)
        if image.valid is None
        else np.asarray(image.valid)[np.ix_(rows, cols)]
    )
    return values, inside


def observed_density(
    spec: SeedMapSpec | None, domain: solver.Domain, projection: gis.Projection
) -> np.ndarray | None:
    """Return the observed bloom density (ny, nx) of a ``[seed_map]`` start, or None.

    The index is the map's own: a colour-mapped picture's position along its colormap
    (0..1, :func:`gis.bloom_index`; top 1, threshold default 0.6), a one-band index map's
    values (top ``valid_range[1]``; with no valid range but a threshold, the map's highest
    value), and CyAN's on its log scale (log10 CI between the threshold, default the
    lowest detection, and the product's top, DN 249). Each node takes the pixel nearest it.

    Parameters
    ----------
    spec : SeedMapSpec or None
        The scenario's ``[seed_map]``.
    domain : solver.Domain
        The lake grid.
    projection : gis.Projection
        Its projection.

    Returns
    -------
    numpy.ndarray or None
        float64 (ny, nx): the density (:func:`index_density`) on the observed bloom, NaN
        where the map saw no bloom or has no data; None when there is no seed map, or it is
        an outline, a mask or a one-band index with neither threshold nor valid range (its
        scale is not known).
    """
    if spec is None or Path(spec.file).suffix.lower() in _OUTLINE_SUFFIXES:
        return None
    image = gis.read_image(spec.file, crs=spec.crs, world_file=spec.world_file)
    pixels, inside = _on_grid(image, domain, projection)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = _index(spec, pixels, inside)
        if scale is None:
            return None
        index, cut, top = scale
        return index_density(np.where(inside, index, np.nan), float(cut), float(top))


def _index(spec: SeedMapSpec, pixels: np.ndarray, inside: np.ndarray):
    """Return the map's ``(index, threshold, top)`` at the nodes, or None (scale unknown)."""
    if spec.product == "cyan":
        index = np.log10(cyan_index(np.rint(pixels)))  # DN 0 (no detection) is -inf
        cut = np.log10(cyan_index(np.array(1)) if spec.threshold is None else spec.threshold)
        top = float(np.log10(cyan_index(np.array(249))))
    elif pixels.ndim == 3 and pixels.shape[2] >= 3:
        rgb = pixels[..., :3]
        grey = np.all(rgb == rgb[..., :1], axis=2).all()
        if spec.colormap.lower() == "none" or grey:
            return None  # a mask picture
        index = gis.bloom_index(rgb, spec.colormap)
        cut = DEFAULT_COLOUR_THRESHOLD if spec.threshold is None else spec.threshold
        top = 1.0
    elif spec.valid_range is not None:
        low, top = spec.valid_range
        index = np.where((pixels >= low) & (pixels <= top), pixels, np.nan)
        cut = spec.threshold
    elif spec.threshold is not None:
        index, cut = pixels, spec.threshold
        top = float(np.max(pixels[inside], initial=-np.inf))
    else:
        return None
    return (index, cut, top) if top > cut else None

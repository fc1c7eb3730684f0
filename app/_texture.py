"""The bloom as an RGBA image: the paper's "image with alpha channel" (section V-C).

The image is laid over the water as a 2D texture. Its texels sit on the grid's nodes and
``upsample - 1`` texels in between, so texel (p, q) lies at
``x = origin_x + p * dx / upsample`` and ``y = origin_y + q * dy / upsample``; row 0 is the
southern edge (y up, as in the grid). Colour comes from a procedural algae noise tinted with
the bloom colour, a tile that repeats seamlessly and is computed once. The alpha channel
follows phi (0 at the front, feathered to full over a width in metres) and, where the start
came from an observed index map, the observed density; the colour and the density are
shifted with the patch's drift (:meth:`BloomImage.update`), so that they move with the
patch instead of sliding under it.
"""

from __future__ import annotations

import functools

import numpy as np

__all__ = [
    "DENSITY_FLOOR",
    "FEATHER_CELLS",
    "GROWN_DENSITY",
    "TILE",
    "BloomImage",
    "algae_rgb",
    "upsample_factor",
]

_MAX_TEXELS = 1024
_MAX_UPSAMPLE = 8
#: Side of the seamless texture tile in texels (a multiple of every noise wavelength).
TILE = 768
_WAVELENGTHS = ((48, 1.0), (24, 0.7), (12, 0.5), (6, 0.35), (3, 0.25))
#: Default feather (``render.feather`` not given), in grid cells: phi between the nodes is
#: bilinear, so a ramp much narrower than a cell shows the grid's cells, and two cells stay
#: a small part of any patch the grid resolves.
FEATHER_CELLS = 2.0
#: Density drawn where the bloom has no observation (grown or drifted beyond the observed
#: patch, gaps that cleaning closed, clouds): half-way between the map's threshold and its top.
GROWN_DENSITY = 0.5
#: Share of the opacity drawn at density 0 (a patch just at the map's threshold): it stays
#: visible; density 1 (the top of the map's range) is drawn at the full opacity.
DENSITY_FLOOR = 0.2


def upsample_factor(shape: tuple[int, int]) -> int:
    """Texels per grid cell for a grid of ``shape`` (ny, nx), keeping the image <= 1024 px."""
    cells = max(max(shape) - 1, 1)
    return int(np.clip(_MAX_TEXELS // cells, 1, _MAX_UPSAMPLE))


def _weights(n: int, factor: int) -> tuple[np.ndarray, np.ndarray]:
    """Left node index and weight of each of the ``(n - 1) * factor + 1`` texels along an axis."""
    pos = np.arange((n - 1) * factor + 1) / factor
    left = np.minimum(np.floor(pos).astype(np.intp), max(n - 2, 0))
    return left, pos - left


def _bilinear(
    values: np.ndarray, rows: tuple[np.ndarray, np.ndarray], cols: tuple[np.ndarray, np.ndarray]
) -> np.ndarray:
    """Separable linear interpolation of ``values`` (ny, nx) at precomputed texel positions."""
    if values.shape[1] == 1:
        along_x = np.repeat(values, cols[0].size, axis=1)
    else:
        i, wx = cols
        along_x = values[:, i] * (1.0 - wx) + values[:, i + 1] * wx
    if values.shape[0] == 1:
        return np.repeat(along_x, rows[0].size, axis=0)
    j, wy = rows
    return along_x[j] * (1.0 - wy)[:, None] + along_x[j + 1] * wy[:, None]


def _value_noise(size: int, rng: np.random.Generator) -> np.ndarray:
    """Smooth multi-octave value noise in [0, 1], a seamless ``size`` x ``size`` tile."""
    total = np.zeros((size, size))
    weight_sum = 0.0
    for wavelength, weight in _WAVELENGTHS:
        n = size // wavelength
        coarse = rng.random((n, n))
        pos = np.arange(size) / wavelength
        left = np.floor(pos).astype(np.intp)
        w = pos - left
        left, right = left % n, (left + 1) % n  # wrapped: the tile's edges meet
        along_x = coarse[:, left] * (1.0 - w) + coarse[:, right] * w
        layer = along_x[left] * (1.0 - w)[:, None] + along_x[right] * w[:, None]
        layer = layer * layer * (3.0 - 2.0 * layer)  # smoothstep: rounder blobs
        total += weight * layer
        weight_sum += weight
    total /= weight_sum
    low, high = total.min(), total.max()
    return (total - low) / (high - low) if high > low else np.full(total.shape, 0.5)


def algae_rgb(
    shape: tuple[int, int],
    rgb: tuple[float, float, float],
    seed: int = 0,
    shift: tuple[int, int] = (0, 0),
) -> np.ndarray:
    """Make a deterministic algae-scum texture tinted with ``rgb``.

    Parameters
    ----------
    shape : tuple of int
        Image shape (height, width).
    rgb : tuple of float
        Bloom colour, each component in [0, 1].
    seed : int, optional
        Seed of the noise; the same seed gives the same image.
    shift : tuple of int, optional
        Texels (rows, columns) by which the pattern is moved: texel ``(r, c)`` shows what
        texel ``(r - shift[0], c - shift[1])`` shows unshifted. The pattern repeats every
        :data:`TILE` texels, seamlessly.

    Returns
    -------
    numpy.ndarray
        uint8 array (height, width, 3).
    """
    tile = _algae_tile(tuple(float(c) for c in rgb), int(seed))
    rows = (np.arange(shape[0]) - int(shift[0])) % TILE
    cols = (np.arange(shape[1]) - int(shift[1])) % TILE
    return tile[rows[:, None], cols[None, :]]


@functools.lru_cache(maxsize=4)
def _algae_tile(rgb: tuple[float, float, float], seed: int) -> np.ndarray:
    """Make the seamless TILE x TILE algae texture (read-only; cached: frames shift it)."""
    rng = np.random.default_rng(seed)
    brightness = _value_noise(TILE, rng)
    streaks = _value_noise(TILE, rng)
    base = np.asarray(rgb, dtype=float)
    light = np.clip(base * np.array([1.25, 1.2, 0.9]) + np.array([0.05, 0.06, 0.0]), 0.0, 1.0)
    dark = base * np.array([0.55, 0.62, 0.55])
    mix = brightness[..., None] * 0.85 + 0.15 * streaks[..., None] ** 3
    colour = dark + (light - dark) * mix
    tile = np.round(np.clip(colour, 0.0, 1.0) * 255.0).astype(np.uint8)
    tile.flags.writeable = False
    return tile


def _shifted(values: np.ndarray, shift: tuple[int, int], fill: float) -> np.ndarray:
    """Move ``values`` by ``shift`` (rows, columns); what comes in from outside is ``fill``."""
    out = np.full(values.shape, fill, dtype=values.dtype)
    (r, c), (h, w) = shift, values.shape
    if abs(r) < h and abs(c) < w:
        out[max(r, 0) : h + min(r, 0), max(c, 0) : w + min(c, 0)] = values[
            max(-r, 0) : h + min(-r, 0), max(-c, 0) : w + min(-c, 0)
        ]
    return out


class BloomImage:
    """RGBA image of the bloom over a grid, recomputed in place from phi.

    Alpha is ``opacity * edge * look`` where phi <= 0 on water, 0 elsewhere: ``edge`` ramps
    linearly from 0 at the front (phi = 0) to 1 at ``feather`` metres inside it, and
    ``look`` is ``DENSITY_FLOOR + (1 - DENSITY_FLOOR) * density`` with an observed density,
    1 without one.

    Parameters
    ----------
    solid : numpy.ndarray
        (ny, nx), True (or a land fraction >= 0.5) on land; the image is transparent there.
    spacing : tuple of float
        Grid spacing (dx, dy) in metres.
    rgb : tuple of float
        Bloom colour.
    opacity : float
        Alpha where the bloom is fully present, in (0, 1].
    upsample : int, optional
        Texels per grid cell; by default :func:`upsample_factor` of the grid.
    feather : float, optional
        Width in metres over which alpha ramps up inside the front; 0 draws a hard edge.
        By default :data:`FEATHER_CELLS` cells (of the smaller spacing).
    density : numpy.ndarray, optional
        The observed bloom density (ny, nx) in [0, 1] at the grid's nodes at time 0, NaN
        where there is no observation (:data:`GROWN_DENSITY` is drawn there); None draws
        every covered texel at the full opacity.

    Attributes
    ----------
    feather : float
        The feather width in metres.
    density : numpy.ndarray or None
        The density at the texels as last drawn (moved with the drift), shape :attr:`shape`.
    """

    def __init__(
        self,
        solid: np.ndarray,
        spacing: tuple[float, float],
        rgb: tuple[float, float, float],
        opacity: float,
        upsample: int | None = None,
        *,
        feather: float | None = None,
        density: np.ndarray | None = None,
    ) -> None:
        ny, nx = solid.shape
        self.upsample = upsample_factor(solid.shape) if upsample is None else int(upsample)
        self._rows = _weights(ny, self.upsample)
        self._cols = _weights(nx, self.upsample)
        self.shape = (self._rows[0].size, self._cols[0].size)
        self.feather = FEATHER_CELLS * float(min(spacing)) if feather is None else float(feather)
        if not self.feather >= 0:
            raise ValueError(f"feather must be a width >= 0 m, not {feather!r}")
        self._opacity = float(opacity)
        self._water = _bilinear(solid.astype(float), self._rows, self._cols) < 0.5
        self._rgb = tuple(rgb)
        self._texel = (spacing[1] / self.upsample, spacing[0] / self.upsample)
        self.shift = (0, 0)
        self._density0 = None
        if density is not None:
            density = np.asarray(density, dtype=float)
            if density.shape != solid.shape:
                raise ValueError(f"density has shape {density.shape}, the grid {solid.shape}")
            known = np.clip(np.nan_to_num(density, nan=GROWN_DENSITY), 0.0, 1.0)
            self._density0 = _bilinear(known, self._rows, self._cols)
        self.density = self._density0
        self.rgba = np.zeros((*self.shape, 4), dtype=np.uint8)
        self.rgba[..., :3] = algae_rgb(self.shape, rgb)

    def phi_at_texels(self, phi: np.ndarray) -> np.ndarray:
        """Phi interpolated (bilinearly) at the texels, shape :attr:`shape`."""
        return _bilinear(np.asarray(phi, dtype=float), self._rows, self._cols)

    def update(self, phi: np.ndarray, drift: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
        """Recompute the alpha channel from ``phi`` (ny, nx), in place; return :attr:`rgba`.

        Parameters
        ----------
        phi : numpy.ndarray
            Level set (ny, nx), a signed distance in metres.
        drift : tuple of float, optional
            How far (east, north metres) the water has carried the patch since the start:
            the colour pattern and the observed density are moved as far (to the nearest
            texel), so that they go with the patch.
        """
        shift = (
            int(round(float(drift[1]) / self._texel[0])),
            int(round(float(drift[0]) / self._texel[1])),
        )
        if shift != self.shift:
            self.rgba[..., :3] = algae_rgb(self.shape, self._rgb, shift=shift)
            if self._density0 is not None:
                self.density = _shifted(self._density0, shift, GROWN_DENSITY)
            self.shift = shift
        at = self.phi_at_texels(phi)
        if self.feather > 0:
            edge = np.clip(-at / self.feather, 0.0, 1.0)
        else:
            edge = np.ones(self.shape)
        if self.density is not None:
            edge = edge * (DENSITY_FLOOR + (1.0 - DENSITY_FLOOR) * self.density)
        covered = (at <= 0.0) & self._water
        # every covered texel keeps at least 1/255, even on the front itself
        alpha = np.maximum(np.ceil(edge * self._opacity * 255.0 - 1e-9), 1.0)
        self.rgba[..., 3] = np.where(covered, alpha, 0.0).astype(np.uint8)
        return self.rgba

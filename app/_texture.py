"""The bloom as an RGBA image: the paper's "image with alpha channel" (section V-C).

The image is laid over the water as a 2D texture. Its texels sit on the grid's nodes and
``upsample - 1`` texels in between, so texel (p, q) lies at
``x = origin_x + p * dx / upsample`` and ``y = origin_y + q * dy / upsample``; row 0 is the
southern edge (y up, as in the grid). Colour comes from a fixed procedural algae noise tinted
with the bloom colour and is computed once; only the alpha channel follows phi.
"""

from __future__ import annotations

import numpy as np

__all__ = ["BloomImage", "algae_rgb", "upsample_factor"]

_MAX_TEXELS = 1024
_MAX_UPSAMPLE = 8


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


def _value_noise(shape: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
    """Smooth multi-octave value noise in [0, 1] of ``shape``, from a seeded generator."""
    height, width = shape
    total = np.zeros(shape)
    weight_sum = 0.0
    for wavelength, weight in ((48, 1.0), (24, 0.7), (12, 0.5), (6, 0.35), (3, 0.25)):
        coarse = rng.random((height // wavelength + 2, width // wavelength + 2))
        rows = _weights(coarse.shape[0], wavelength)
        cols = _weights(coarse.shape[1], wavelength)
        layer = _bilinear(coarse, rows, cols)[:height, :width]
        layer = layer * layer * (3.0 - 2.0 * layer)  # smoothstep: rounder blobs
        total += weight * layer
        weight_sum += weight
    total /= weight_sum
    low, high = total.min(), total.max()
    return (total - low) / (high - low) if high > low else np.full(shape, 0.5)


def algae_rgb(
    shape: tuple[int, int], rgb: tuple[float, float, float], seed: int = 0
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

    Returns
    -------
    numpy.ndarray
        uint8 array (height, width, 3).
    """
    rng = np.random.default_rng(seed)
    brightness = _value_noise(shape, rng)
    streaks = _value_noise(shape, rng)
    base = np.asarray(rgb, dtype=float)
    light = np.clip(base * np.array([1.25, 1.2, 0.9]) + np.array([0.05, 0.06, 0.0]), 0.0, 1.0)
    dark = base * np.array([0.55, 0.62, 0.55])
    mix = brightness[..., None] * 0.85 + 0.15 * streaks[..., None] ** 3
    colour = dark + (light - dark) * mix
    return np.round(np.clip(colour, 0.0, 1.0) * 255.0).astype(np.uint8)


class BloomImage:
    """RGBA image of the bloom over a grid, recomputed in place from phi.

    Parameters
    ----------
    solid : numpy.ndarray
        (ny, nx), True (or a land fraction >= 0.5) on land; the image is transparent there.
    spacing : tuple of float
        Grid spacing (dx, dy) in metres; the alpha edge is about one cell wide.
    rgb : tuple of float
        Bloom colour.
    opacity : float
        Alpha where the bloom is fully present, in (0, 1].
    upsample : int, optional
        Texels per grid cell; by default :func:`upsample_factor` of the grid.
    """

    def __init__(
        self,
        solid: np.ndarray,
        spacing: tuple[float, float],
        rgb: tuple[float, float, float],
        opacity: float,
        upsample: int | None = None,
    ) -> None:
        ny, nx = solid.shape
        self.upsample = upsample_factor(solid.shape) if upsample is None else int(upsample)
        self._rows = _weights(ny, self.upsample)
        self._cols = _weights(nx, self.upsample)
        self.shape = (self._rows[0].size, self._cols[0].size)
        self._edge = float(min(spacing))
        self._opacity = float(opacity)
        self._water = _bilinear(solid.astype(float), self._rows, self._cols) < 0.5
        self.rgba = np.zeros((*self.shape, 4), dtype=np.uint8)
        self.rgba[..., :3] = algae_rgb(self.shape, rgb)

    def phi_at_texels(self, phi: np.ndarray) -> np.ndarray:
        """Phi interpolated (bilinearly) at the texels, shape :attr:`shape`."""
        return _bilinear(np.asarray(phi, dtype=float), self._rows, self._cols)

    def update(self, phi: np.ndarray) -> np.ndarray:
        """Recompute the alpha channel from ``phi`` (ny, nx), in place; return :attr:`rgba`.

        Alpha is 0 where phi > 0 and on land; where phi <= 0 it ramps from 10 % of the
        opacity at the front to the full opacity one cell inside.
        """
        at = self.phi_at_texels(phi)
        ramp = np.clip(0.1 + 0.9 * (-at / self._edge), 0.1, 1.0)
        alpha = np.where((at <= 0.0) & self._water, ramp * self._opacity, 0.0)
        # ceil keeps every covered texel visibly above 0, even with a tiny opacity
        self.rgba[..., 3] = np.ceil(alpha * 255.0 - 1e-9).astype(np.uint8)
        return self.rgba

"""Narrow-band bookkeeping on tiles: which blocks of the grid a step has to touch."""

from __future__ import annotations

import numpy as np

from ._kernels import TILE

__all__ = ["tile_shape", "all_tiles", "dilate", "tile_list"]


def tile_shape(shape: tuple[int, int]) -> tuple[int, int]:
    """Return the number of tile rows and columns covering a grid of ``shape``."""
    ny, nx = shape
    return -(-ny // TILE), -(-nx // TILE)


def all_tiles(shape: tuple[int, int]) -> np.ndarray:
    """Return every tile of a grid of ``shape`` as an int array (n, 2)."""
    nty, ntx = tile_shape(shape)
    jj, ii = np.mgrid[0:nty, 0:ntx]
    return np.ascontiguousarray(np.stack([jj.ravel(), ii.ravel()], axis=1).astype(np.int64))


def dilate(flags: np.ndarray, rings: int) -> np.ndarray:
    """Grow a tile mask by ``rings`` tiles (8-neighbourhood)."""
    out = flags.astype(bool)
    for _ in range(rings):
        grown = out.copy()
        grown[1:, :] |= out[:-1, :]
        grown[:-1, :] |= out[1:, :]
        grown[:, 1:] |= out[:, :-1]
        grown[:, :-1] |= out[:, 1:]
        grown[1:, 1:] |= out[:-1, :-1]
        grown[:-1, :-1] |= out[1:, 1:]
        grown[1:, :-1] |= out[:-1, 1:]
        grown[:-1, 1:] |= out[1:, :-1]
        out = grown
    return out


def tile_list(mask: np.ndarray) -> np.ndarray:
    """Return the tiles set in ``mask`` as an int array (n, 2)."""
    return np.ascontiguousarray(np.argwhere(mask).astype(np.int64))

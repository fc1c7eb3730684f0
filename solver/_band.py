"""Tiles of a grid: the blocks that the narrow band is made of (see _kernels.grow_band)."""

from __future__ import annotations

import numpy as np

__all__ = ["TILE", "tile_shape", "all_tiles"]

#: Side of a tile in grid points.
TILE = 8


def tile_shape(shape: tuple[int, int]) -> tuple[int, int]:
    """Return the number of tile rows and columns covering a grid of ``shape``."""
    ny, nx = shape
    return -(-ny // TILE), -(-nx // TILE)


def all_tiles(shape: tuple[int, int]) -> np.ndarray:
    """Return every tile of a grid of ``shape`` as an int array (n, 2)."""
    nty, ntx = tile_shape(shape)
    jj, ii = np.mgrid[0:nty, 0:ntx]
    return np.ascontiguousarray(np.stack([jj.ravel(), ii.ravel()], axis=1).astype(np.int64))

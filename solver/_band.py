"""Tiles of a grid: the blocks that the narrow band is made of (see _kernels.grow_band)."""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["TILE", "tile_shape", "all_tiles", "dilate_tiles"]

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


@njit(cache=True)
def dilate_tiles(tiles, rings, mark, flags, active_only):
    """Return the tiles within ``rings`` of ``tiles`` (of those flagged, when ``active_only``).

    Each tile comes once; the cost follows the tiles, not the grid. ``mark`` is a zeroed
    uint8 array of the tile grid's shape, left zeroed on return; ``flags`` (the same
    shape) flags the active tiles.
    """
    nty, ntx = mark.shape
    out = np.empty((tiles.shape[0] * (2 * rings + 1) ** 2, 2), dtype=np.int64)
    n = 0
    for t in range(tiles.shape[0]):
        tj = tiles[t, 0]
        ti = tiles[t, 1]
        if active_only and flags[tj, ti] == 0:
            continue
        for a in range(max(tj - rings, 0), min(tj + rings + 1, nty)):
            for b in range(max(ti - rings, 0), min(ti + rings + 1, ntx)):
                if mark[a, b] == 0:
                    mark[a, b] = 1
                    out[n, 0] = a
                    out[n, 1] = b
                    n += 1
    for k in range(n):
        mark[out[k, 0], out[k, 1]] = 0
    return out[:n].copy()

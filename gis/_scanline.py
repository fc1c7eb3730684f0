"""Exact even-odd polygon fill at pixel centres (a scanline rasterizer in numpy).

A pixel (row r, column c) has its centre at (u, v) = (c, r) in pixel units. It is filled
when its centre lies inside an odd number of rings (half-open rule: a centre on a left or
bottom edge is in, on a right or top edge out), so a ring's pixel count has no bias.
OpenCV's ``fillPoly`` fills both ends of each span, which grows every shore by half a
pixel; this one does not.
"""

from __future__ import annotations

import numpy as np

__all__ = ["Crossings"]


class Crossings:
    """The crossings of all ring edges with the pixel-centre rows, sorted by row then u.

    Parameters
    ----------
    rings : list of numpy.ndarray
        Rings (n, 2) in pixel units (u = column, v = row), closed or not.
    n_rows : int
        The number of rows of the raster.
    """

    def __init__(self, rings: list[np.ndarray], n_rows: int) -> None:
        rows_all, u_all = [], []
        for ring in rings:
            u0, v0 = ring[:, 0], ring[:, 1]
            u1, v1 = np.roll(u0, -1), np.roll(v0, -1)
            lo, hi = np.minimum(v0, v1), np.maximum(v0, v1)
            # rows r with lo <= r < hi (half-open); horizontal edges give none
            first = np.clip(np.ceil(lo), 0, n_rows).astype(np.int64)
            stop = np.clip(np.ceil(hi), 0, n_rows).astype(np.int64)
            count = np.maximum(stop - first, 0)
            if not count.any():
                continue
            edge = np.repeat(np.arange(len(u0)), count)
            offset = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
            r = first[edge] + offset
            t = (r - v0[edge]) / (v1[edge] - v0[edge])
            rows_all.append(r)
            u_all.append(u0[edge] + t * (u1[edge] - u0[edge]))
        if rows_all:
            rows, u = np.concatenate(rows_all), np.concatenate(u_all)
            order = np.lexsort((u, rows))
            self.rows, self.u = rows[order], u[order]
        else:
            self.rows, self.u = np.zeros(0, np.int64), np.zeros(0)
        self.n_rows = n_rows

    def fill(self, row0: int, row1: int, n_cols: int) -> np.ndarray:
        """Fill rows ``row0 <= r < row1``.

        Parameters
        ----------
        row0, row1 : int
            The row range.
        n_cols : int
            The raster's width.

        Returns
        -------
        numpy.ndarray
            uint8 array (row1 - row0, n_cols): 1 inside, 0 outside.
        """
        a, b = np.searchsorted(self.rows, [row0, row1])
        rows, u = self.rows[a:b] - row0, self.u[a:b]
        diff = np.zeros((row1 - row0, n_cols + 1), dtype=np.int16)
        if len(rows):
            # crossings pair up within each row (each closed ring crosses a row an even
            # number of times); a pixel c is in when u_in <= c < u_out
            start = np.clip(np.ceil(u[0::2]), 0, n_cols).astype(np.int64)
            stop = np.clip(np.ceil(u[1::2]), 0, n_cols).astype(np.int64)
            np.add.at(diff, (rows[0::2], start), 1)
            np.add.at(diff, (rows[1::2], stop), -1)
        return (np.cumsum(diff[:, :-1], axis=1) > 0).astype(np.uint8)

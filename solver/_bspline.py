"""Numba kernels for cubic B-spline interpolation on a narrow band of tiles.

Semi-Lagrangian advection with Catmull-Rom interpolation has a phase error, odd in the
fraction of a cell the foot point falls at, that adds up with the number of steps. A cubic
B-spline on prefiltered coefficients (Unser, Aldroubi & Eden 1991; Thevenaz, Blu & Unser
2000) does much better: :func:`prefilter` turns samples into coefficients with the
recursive (IIR) filter of pole ``z = sqrt(3) - 2`` and gain 6, along rows then along
columns; :func:`evaluate` sums the 4 x 4 B-spline weights of the coefficients around a
point.

Boundaries are whole-sample symmetric ("mirror", as ``scipy.ndimage``'s ``mode='mirror'``):
at the grid's edges, and at the ends of each run of band tiles, where the filter starts as
if the signal were mirrored there. Beyond the band phi is clamped to a constant, so this
start is exact up to the filter's decay (``|z| ** k = 0.268 ** k`` at k samples from the run's
end): one tile in, the coefficients are those of the whole grid.

Grid indices are [j, i] with i along x; ``tiles`` is an int array (n, 2) of tile rows and
columns (:data:`solver._band.TILE` points a side).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ._band import TILE, dilate_tiles  # not ._kernels: that module imports this one

__all__ = ["PARALLEL", "POLE", "prefilter", "evaluate"]

#: Run the rows (then the columns) of :func:`prefilter` on several threads, as
#: :data:`solver._kernels.PARALLEL` does the tile loops.
PARALLEL = True

#: The pole of the cubic B-spline's direct (interpolation) filter.
POLE = np.sqrt(3.0) - 2.0
_GAIN = (1.0 - POLE) * (1.0 - 1.0 / POLE)  # 6
#: Terms of the causal start beyond which ``POLE ** k`` (< 1e-22) no longer counts.
_HORIZON = 40


@njit(cache=True)
def _filter_line(c):
    """Replace the samples in the 1-D array ``c`` by their cubic B-spline coefficients.

    Mirror (whole-sample symmetric) boundaries at both ends; the same recursion, starts and
    order of operations as ``scipy.ndimage.spline_filter1d(mode='mirror')``.
    """
    n = c.shape[0]
    if n < 2:
        return  # a single sample: the spline of a constant is that constant
    z = POLE
    for k in range(n):
        c[k] = c[k] * _GAIN
    # Causal start: sum of z**k times the mirrored signal (exact, or to the filter's decay).
    if n - 1 <= _HORIZON:
        zn1 = z ** (n - 1)
        zk = z
        s = c[0] + zn1 * c[n - 1]
        for k in range(1, n - 1):
            s += zk * (c[k] + zn1 * c[n - 1 - k])
            zk *= z
        c[0] = s / (1.0 - zn1 * zn1)
    else:
        zk = z
        s = c[0] * 1.0
        for k in range(1, _HORIZON + 1):
            s += zk * c[k]
            zk *= z
        c[0] = s
    for k in range(1, n):
        c[k] = c[k] + z * c[k - 1]
    # Anti-causal start, then the anti-causal pass.
    c[n - 1] = (z * c[n - 2] + c[n - 1]) * z / (z * z - 1.0)
    for k in range(n - 2, -1, -1):
        c[k] = z * (c[k + 1] - c[k])


@njit(cache=True)
def _runs(region, axis, nty, ntx):
    """Maximal runs of consecutive tiles of ``region`` along ``axis`` (1: i, 0: j).

    Returns an array (m, 3) of (line, first, stop): the tile row (axis 1) or column (axis 0)
    and the tiles [first, stop) along the other index.
    """
    n = region.shape[0]
    keys = np.empty(n, dtype=np.int64)
    for k in range(n):
        if axis == 1:
            keys[k] = region[k, 0] * ntx + region[k, 1]
        else:
            keys[k] = region[k, 1] * nty + region[k, 0]
    keys.sort()
    size = ntx if axis == 1 else nty
    runs = np.empty((n, 3), dtype=np.int64)
    m = 0
    k = 0
    while k < n:
        line = keys[k] // size
        first = keys[k] % size
        stop = first + 1
        k += 1
        while k < n and stop < size and keys[k] == line * size + stop:
            stop += 1
            k += 1
        runs[m, 0] = line
        runs[m, 1] = first
        runs[m, 2] = stop
        m += 1
    return runs[:m]


@njit(cache=True, parallel=PARALLEL)
def _filter_rows(phi, coef, runs):
    ny, nx = phi.shape
    for q in prange(runs.shape[0] * TILE):
        r = q // TILE
        j = runs[r, 0] * TILE + q % TILE
        if j >= ny:
            continue
        i0 = runs[r, 1] * TILE
        i1 = min(runs[r, 2] * TILE, nx)
        for i in range(i0, i1):
            coef[j, i] = phi[j, i]
        _filter_line(coef[j, i0:i1])


@njit(cache=True)
def _filter_columns_of_tile(coef, j0, j1, i0, i1, acc):
    """:func:`_filter_line` on each column i0 <= i < i1 of ``coef[j0:j1]``, side by side.

    The columns of a tile go together so that memory is read along rows; ``acc`` is float64
    scratch of at least ``i1 - i0``.
    """
    n = j1 - j0
    if n < 2:
        return
    z = POLE
    for j in range(j0, j1):
        for i in range(i0, i1):
            coef[j, i] = coef[j, i] * _GAIN
    if n - 1 <= _HORIZON:
        zn1 = z ** (n - 1)
        for i in range(i0, i1):
            acc[i - i0] = coef[j0, i] + zn1 * coef[j1 - 1, i]
        zk = z
        for k in range(1, n - 1):
            for i in range(i0, i1):
                acc[i - i0] += zk * (coef[j0 + k, i] + zn1 * coef[j1 - 1 - k, i])
            zk *= z
        for i in range(i0, i1):
            coef[j0, i] = acc[i - i0] / (1.0 - zn1 * zn1)
    else:
        for i in range(i0, i1):
            acc[i - i0] = coef[j0, i]
        zk = z
        for k in range(1, _HORIZON + 1):
            for i in range(i0, i1):
                acc[i - i0] += zk * coef[j0 + k, i]
            zk *= z
        for i in range(i0, i1):
            coef[j0, i] = acc[i - i0]
    for j in range(j0 + 1, j1):
        for i in range(i0, i1):
            coef[j, i] = coef[j, i] + z * coef[j - 1, i]
    f = z / (z * z - 1.0)
    for i in range(i0, i1):
        coef[j1 - 1, i] = (z * coef[j1 - 2, i] + coef[j1 - 1, i]) * f
    for j in range(j1 - 2, j0 - 1, -1):
        for i in range(i0, i1):
            coef[j, i] = z * (coef[j + 1, i] - coef[j, i])


@njit(cache=True, parallel=PARALLEL)
def _filter_columns(coef, runs):
    ny, nx = coef.shape
    for r in prange(runs.shape[0]):
        acc = np.empty(TILE)
        i0 = runs[r, 0] * TILE
        _filter_columns_of_tile(coef, runs[r, 1] * TILE, min(runs[r, 2] * TILE, ny), i0,
                                min(i0 + TILE, nx), acc)


@njit(cache=True)
def prefilter(phi, coef, tiles, mark, halo):
    """Write the cubic B-spline coefficients of ``phi`` to ``coef`` on a region of tiles.

    The region R is ``tiles`` dilated by ``halo`` rings of tiles. The recursive filter runs,
    for each grid row of a tile row, over each maximal run of consecutive tiles of R along
    i, then the same along columns on the row-filtered values, with mirror (whole-sample
    symmetric) starts at the runs' ends. At the grid's edges that is exactly
    ``scipy.ndimage.spline_filter(phi, order=3, mode='mirror')``; at R's inner ends it is
    that too, to the filter's decay (``0.268 ** k`` at k points in), where phi is locally
    constant beyond R. Points outside R are not written.

    Parameters
    ----------
    phi : ndarray (ny, nx)
        Samples.
    coef : ndarray (ny, nx)
        Output, of the same shape (and usually dtype) as ``phi``; may not be ``phi``.
    tiles : ndarray (n, 2) of int64
        Tile rows and columns (duplicates allowed).
    mark : ndarray (ceil(ny / TILE), ceil(nx / TILE)) of uint8
        Zeroed scratch, left zeroed on return.
    halo : int
        Rings of tiles added around ``tiles`` (0: the tiles themselves).

    Returns
    -------
    ndarray (m, 2) of int64
        The tiles of R, each once.
    """
    nty, ntx = mark.shape
    region = dilate_tiles(tiles, halo, mark, mark, False)
    _filter_rows(phi, coef, _runs(region, 1, nty, ntx))
    _filter_columns(coef, _runs(region, 0, nty, ntx))
    return region


@njit(cache=True)
def _locate(x, n):
    """Clamp ``x`` to [0, n - 1]; return the cell index (at most n - 2) and the fraction."""
    if n < 2:
        return 0, 0.0
    x = min(max(x, 0.0), n - 1.0)
    i = min(int(x), n - 2)
    return i, x - i


@njit(cache=True)
def _stencil(i, n):
    """Return i - 1, i, i + 1, i + 2 (0 <= i <= n - 2), mirrored into [0, n - 1]."""
    if n < 2:
        return 0, 0, 0, 0
    a = i - 1 if i > 0 else 1
    d = i + 2 if i + 2 < n else n - 2
    return a, i, i + 1, d


@njit(cache=True)
def _weights(t):
    t2 = t * t
    t3 = t2 * t
    u = 1.0 - t
    return (
        u * u * u / 6.0,
        (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0,
        (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0,
        t3 / 6.0,
    )


@njit(cache=True)
def _row(c, j, ia, ib, ic, id_, w0, w1, w2, w3):
    return w0 * c[j, ia] + w1 * c[j, ib] + w2 * c[j, ic] + w3 * c[j, id_]


@njit(cache=True)
def evaluate(coef, x, y):
    """Value of the cubic B-spline of coefficients ``coef`` at fractional index (x, y).

    ``x`` is along i, ``y`` along j; both are clamped into the grid, and the 4 x 4 stencil's
    indices beyond it are mirrored as in :func:`prefilter`, so that on whole-grid
    coefficients this is ``scipy.ndimage.map_coordinates(phi, [[y], [x]], order=3,
    mode='mirror')``.

    Parameters
    ----------
    coef : ndarray (ny, nx)
        Coefficients from :func:`prefilter` (valid over the stencil of the point).
    x, y : float
        Fractional grid indices.

    Returns
    -------
    float
        The interpolated value.
    """
    ny, nx = coef.shape
    i, tx = _locate(x, nx)
    j, ty = _locate(y, ny)
    ia, ib, ic, id_ = _stencil(i, nx)
    ja, jb, jc, jd = _stencil(j, ny)
    wx0, wx1, wx2, wx3 = _weights(tx)
    wy0, wy1, wy2, wy3 = _weights(ty)
    return (
        wy0 * _row(coef, ja, ia, ib, ic, id_, wx0, wx1, wx2, wx3)
        + wy1 * _row(coef, jb, ia, ib, ic, id_, wx0, wx1, wx2, wx3)
        + wy2 * _row(coef, jc, ia, ib, ic, id_, wx0, wx1, wx2, wx3)
        + wy3 * _row(coef, jd, ia, ib, ic, id_, wx0, wx1, wx2, wx3)
    )

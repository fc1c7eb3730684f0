"""Reinitialisation to a signed distance that keeps the interface where it is.

Each grid cell (quad) that the front crosses contributes the segments of its marching-squares
interface (linear crossings on its edges); every point within the band takes its exact
Euclidean distance to the nearest such segment, with the sign it had. The zero contour is
therefore not moved (to second order: a straight front is kept exactly), unlike a
sign-based distance transform that snaps it to half-cells. The work scatters from the
crossed cells only, so its cost follows the front, not the grid.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange

from ._kernels import PARALLEL, TILE

__all__ = ["reinit_tiles", "covered_area", "label_areas"]


@njit(cache=True)
def _seg_dist2(px, py, ax, ay, bx, by):
    ex = bx - ax
    ey = by - ay
    ll = ex * ex + ey * ey
    s = 0.0
    if ll > 0.0:
        s = ((px - ax) * ex + (py - ay) * ey) / ll
        s = min(max(s, 0.0), 1.0)
    qx = ax + s * ex - px
    qy = ay + s * ey - py
    return qx * qx + qy * qy


@njit(cache=True)
def _crossing(pa, pb):
    return pa / (pa - pb)


@njit(cache=True)
def _quad_segments(p00, p10, p11, p01, seg, ex, ey, cut):
    """Write the quad's interface segments (unit-square coordinates) to ``seg``; return count.

    ``ex``, ``ey``, ``cut`` are scratch arrays of 4 (edge crossings).

    Inside is phi <= 0. Edges: 0 bottom (00-10), 1 right (10-11), 2 top (01-11), 3 left
    (00-01). A saddle is split by the sign of the centre value.
    """
    s00 = p00 <= 0.0
    s10 = p10 <= 0.0
    s11 = p11 <= 0.0
    s01 = p01 <= 0.0
    for e in range(4):
        cut[e] = False
    if s00 != s10:
        ex[0] = _crossing(p00, p10)
        ey[0] = 0.0
        cut[0] = True
    if s10 != s11:
        ex[1] = 1.0
        ey[1] = _crossing(p10, p11)
        cut[1] = True
    if s01 != s11:
        ex[2] = _crossing(p01, p11)
        ey[2] = 1.0
        cut[2] = True
    if s00 != s01:
        ex[3] = 0.0
        ey[3] = _crossing(p00, p01)
        cut[3] = True
    ncut = cut[0] + cut[1] + cut[2] + cut[3]
    if ncut == 2:
        k = 0
        for e in range(4):
            if cut[e]:
                seg[0, 2 * k] = ex[e]
                seg[0, 2 * k + 1] = ey[e]
                k += 1
        return 1
    if ncut == 4:
        centre_in = 0.25 * (p00 + p10 + p11 + p01) <= 0.0
        if centre_in == s00:
            pairs = ((0, 1), (2, 3))
        else:
            pairs = ((0, 3), (1, 2))
        for k in range(2):
            a, b = pairs[k]
            seg[k, 0] = ex[a]
            seg[k, 1] = ey[a]
            seg[k, 2] = ex[b]
            seg[k, 3] = ey[b]
        return 2
    return 0


@njit(cache=True)
def reinit_tiles(phi, work, tiles, mask, dx, dy, width, keep):
    """Replace phi on the tiles by the signed distance to its own zero contour.

    Parameters
    ----------
    phi : ndarray (ny, nx)
        Level set, updated in place on the tiles.
    work : ndarray (ny, nx)
        Scratch of the same shape.
    tiles : ndarray (n, 2)
        Tiles to reinitialise.
    mask : ndarray (nty, ntx) of uint8
        1 on the tiles in ``tiles``: only their points are written.
    dx, dy : float
        Spacing in metres.
    width : float
        Band half-width in metres; distances are clamped to it.
    keep : float
        Points nearer than ``keep`` (metres) to the front keep their value:
        redistancing only the outer band never moves the front, nor rounds the thin
        filaments and corners that lie within ``keep`` of it (0: every point is
        redistanced).
    """
    ny, nx = phi.shape
    for t in range(tiles.shape[0]):
        j0 = tiles[t, 0] * TILE
        i0 = tiles[t, 1] * TILE
        for j in range(j0, min(j0 + TILE, ny)):
            for i in range(i0, min(i0 + TILE, nx)):
                work[j, i] = width * width
    rx = int(np.ceil(width / dx)) + 1
    ry = int(np.ceil(width / dy)) + 1
    seg = np.empty((2, 4))
    ex = np.empty(4)
    ey = np.empty(4)
    cut = np.zeros(4, dtype=np.bool_)
    for t in range(tiles.shape[0]):
        j0 = tiles[t, 0] * TILE
        i0 = tiles[t, 1] * TILE
        for j in range(j0, min(j0 + TILE, ny - 1)):
            for i in range(i0, min(i0 + TILE, nx - 1)):
                n = _quad_segments(phi[j, i], phi[j, i + 1], phi[j + 1, i + 1],
                                   phi[j + 1, i], seg, ex, ey, cut)
                for s in range(n):
                    ax = seg[s, 0] * dx
                    ay = seg[s, 1] * dy
                    bx = seg[s, 2] * dx
                    by = seg[s, 3] * dy
                    for jj in range(max(j - ry + 1, 0), min(j + ry + 1, ny)):
                        py = (jj - j) * dy
                        for ii in range(max(i - rx + 1, 0), min(i + rx + 1, nx)):
                            if mask[jj // TILE, ii // TILE] == 0:
                                continue
                            d2 = _seg_dist2((ii - i) * dx, py, ax, ay, bx, by)
                            if d2 < work[jj, ii]:
                                work[jj, ii] = d2
    for t in range(tiles.shape[0]):
        j0 = tiles[t, 0] * TILE
        i0 = tiles[t, 1] * TILE
        for j in range(j0, min(j0 + TILE, ny)):
            for i in range(i0, min(i0 + TILE, nx)):
                d = np.sqrt(work[j, i])
                if d < keep:
                    continue
                phi[j, i] = d if phi[j, i] > 0.0 else -d


@njit(cache=True)
def _quad_area(p0, p1, p2, p3, px, py):
    """Covered fraction (phi <= 0) of a unit quad with corner values counter-clockwise.

    The quad is clipped by its marching-squares interface (linear crossings on its
    edges); ``px``, ``py`` are scratch arrays of 8.
    """
    p = (p0, p1, p2, p3)
    nin = (p0 <= 0.0) + (p1 <= 0.0) + (p2 <= 0.0) + (p3 <= 0.0)
    if nin == 4:
        return 1.0
    if nin == 0:
        return 0.0
    cx = (0.0, 1.0, 1.0, 0.0)
    cy = (0.0, 0.0, 1.0, 1.0)
    m = 0
    for k in range(4):
        a = p[k]
        b = p[(k + 1) % 4]
        if a <= 0.0:
            px[m] = cx[k]
            py[m] = cy[k]
            m += 1
        if (a <= 0.0) != (b <= 0.0):
            f = a / (a - b)
            px[m] = cx[k] + f * (cx[(k + 1) % 4] - cx[k])
            py[m] = cy[k] + f * (cy[(k + 1) % 4] - cy[k])
            m += 1
    area = 0.0
    for k in range(m):
        area += px[k] * py[(k + 1) % m] - px[(k + 1) % m] * py[k]
    return 0.5 * abs(area)


@njit(cache=True)
def covered_area(phi, dx, dy):
    """Area (m^2) of phi <= 0, each quad clipped by its marching-squares interface."""
    ny, nx = phi.shape
    total = 0.0
    px = np.empty(8)
    py = np.empty(8)
    for j in range(ny - 1):
        for i in range(nx - 1):
            total += _quad_area(phi[j, i], phi[j, i + 1], phi[j + 1, i + 1], phi[j + 1, i],
                                px, py)
    return total * dx * dy


@njit(cache=True, parallel=PARALLEL)
def _label_areas(phi, labels, out):
    """Add each quad's covered fraction to ``out[chunk, label]`` (rows in chunks)."""
    ny, nx = phi.shape
    chunks = out.shape[0]
    for c in prange(chunks):
        px = np.empty(8)
        py = np.empty(8)
        for j in range(c * (ny - 1) // chunks, (c + 1) * (ny - 1) // chunks):
            p0, p1, l0, l1 = phi[j], phi[j + 1], labels[j], labels[j + 1]
            # A run of quads with one owner sums in a local (not through memory).
            run, total = 0, 0.0
            for i in range(nx - 1):
                a, b, d, e = p0[i], p0[i + 1], p1[i + 1], p1[i]
                if a > 0.0 and b > 0.0 and d > 0.0 and e > 0.0:
                    continue  # the common quads first: clear, or covered (area 1)
                if a <= 0.0 and b <= 0.0 and d <= 0.0 and e <= 0.0:
                    area = 1.0
                else:
                    area = _quad_area(a, b, d, e, px, py)
                owner = max(l0[i], l0[i + 1], l1[i + 1], l1[i])
                if owner != run:
                    out[c, run] += total
                    run, total = owner, 0.0
                total += area
            out[c, run] += total


def label_areas(phi, labels, n, dx, dy):
    """Covered area (m^2) of each label, as :func:`covered_area` measures it.

    Each quad's covered part goes to the largest label among its corners (``labels`` > 0
    on the patches' points); returns an array of ``n + 1`` areas (index 0: quads whose
    corners carry no label).
    """
    ny, nx = phi.shape
    if ny < 2 or nx < 2:
        return np.zeros(n + 1)
    out = np.zeros((min(numba.get_num_threads(), ny - 1), n + 1))
    _label_areas(phi, labels, out)
    return out.sum(axis=0) * (dx * dy)

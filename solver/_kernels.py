"""Numba kernels of one step, each run over a list of tiles (the narrow band).

A tile is a ``TILE x TILE`` block of grid points; ``tiles`` is an int array (n, 2) of tile
rows and columns. Grid indices are [j, i] with i along x. ``layer`` classifies points: 0 water,
1 a solid point with a water 4-neighbour (the paper's L/B/R/T boundary cells, equation 8),
2 and more solid points further in (the interior, equation 7).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

__all__ = [
    "TILE",
    "extrapolate_into_solid",
    "is_held",
    "velocity",
    "advect",
    "copy_tiles",
    "clamp_solid",
    "active_tiles",
    "gradient_error",
    "grow_band",
    "max_speed2",
]

TILE = 8
#: Run the tile loops on several threads. Off: on a busy 2-core machine the threads cost
#: more than they save for a narrow band (measured: 10 ms per parallel region).
PARALLEL = False


@njit(cache=True)
def _bounds(tiles, t, ny, nx):
    j0 = tiles[t, 0] * TILE
    i0 = tiles[t, 1] * TILE
    return j0, min(j0 + TILE, ny), i0, min(i0 + TILE, nx)


@njit(cache=True, parallel=PARALLEL)
def extrapolate_into_solid(phi, layer, tiles, solid_tiles, nlayers):
    """Extend phi into the first ``nlayers`` solid layers by averaging the layer before.

    ``solid_tiles`` flags the tiles that hold solid points; the others are skipped.
    """
    ny, nx = phi.shape
    for k in range(1, nlayers + 1):
        for t in prange(tiles.shape[0]):
            if solid_tiles[tiles[t, 0], tiles[t, 1]] == 0:
                continue
            j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
            for j in range(j0, j1):
                for i in range(i0, i1):
                    if layer[j, i] != k:
                        continue
                    s = 0.0
                    n = 0
                    if i > 0 and layer[j, i - 1] < k:
                        s += phi[j, i - 1]
                        n += 1
                    if i < nx - 1 and layer[j, i + 1] < k:
                        s += phi[j, i + 1]
                        n += 1
                    if j > 0 and layer[j - 1, i] < k:
                        s += phi[j - 1, i]
                        n += 1
                    if j < ny - 1 and layer[j + 1, i] < k:
                        s += phi[j + 1, i]
                        n += 1
                    if n > 0:
                        phi[j, i] = s / n


@njit(cache=True)
def _drift_at(dux, duy, uniform, j, i):
    if uniform:
        return dux[0, 0], duy[0, 0]
    return dux[j, i], duy[j, i]


@njit(cache=True)
def is_held(shore, dux, duy, d_uniform, j, i):
    """Whether water point (j, i) is next to land that the drift pushes it onto.

    ``shore`` holds, for water points, bit 1 for land to the east (i + 1), 2 west, 4 north
    (j + 1), 8 south.
    """
    s = shore[j, i]
    if s == 0:
        return False
    vx, vy = _drift_at(dux, duy, d_uniform, j, i)
    return (
        ((s & 1) != 0 and vx > 0.0)
        or ((s & 2) != 0 and vx < 0.0)
        or ((s & 4) != 0 and vy > 0.0)
        or ((s & 8) != 0 and vy < 0.0)
    )


@njit(cache=True, parallel=PARALLEL)
def velocity(phi, layer, tiles, solid_tiles, dx, dy, growth, g_uniform, dux, duy,
             d_uniform, width, ux, uy, vx, vy):
    """Compute the two parts of equation 4's velocity with solid walls: drift, growth * n.

    Writes the drift to (``ux``, ``uy``) and ``growth * grad(phi) / |grad(phi)|`` to
    (``vx``, ``vy``). Interior solid points get the solid's velocity (zero); boundary solid
    points get the normal component mirrored from their water neighbour, so that it
    vanishes on the wall between them, and keep the tangential one (slip, equations 6-8).
    """
    ny, nx = phi.shape
    for t in prange(tiles.shape[0]):
        j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
        for j in range(j0, j1):
            jm = max(j - 1, 0)
            jp = min(j + 1, ny - 1)
            for i in range(i0, i1):
                if layer[j, i] >= 2:
                    ux[j, i] = 0.0
                    uy[j, i] = 0.0
                    vx[j, i] = 0.0
                    vy[j, i] = 0.0
                    continue
                ux[j, i], uy[j, i] = _drift_at(dux, duy, d_uniform, j, i)
                im = max(i - 1, 0)
                ip = min(i + 1, nx - 1)
                p = phi[j, i]
                if abs(p) >= width:
                    if (phi[j, im] == p and phi[j, ip] == p and phi[jm, i] == p
                            and phi[jp, i] == p and phi[jm, im] == p and phi[jm, ip] == p
                            and phi[jp, im] == p and phi[jp, ip] == p):
                        vx[j, i] = 0.0  # far from the front: no normal
                        vy[j, i] = 0.0
                        continue
                    # Clamped at the band's edge: the normal points away from the nearest
                    # unclamped neighbour (of 8), so that the band follows the front.
                    best = abs(p)
                    bi = 0
                    bj = 0
                    for a in range(jm, jp + 1):
                        for b in range(im, ip + 1):
                            q = abs(phi[a, b])
                            if q < best:
                                best = q
                                bi = b - i
                                bj = a - j
                    gx = -bi * dx if p > 0 else bi * dx
                    gy = -bj * dy if p > 0 else bj * dy
                else:
                    gx = (phi[j, ip] - phi[j, im]) / ((ip - im) * dx) if ip > im else 0.0
                    gy = (phi[jp, i] - phi[jm, i]) / ((jp - jm) * dy) if jp > jm else 0.0
                norm = np.sqrt(gx * gx + gy * gy)
                g = growth[0, 0] if g_uniform else growth[j, i]
                if norm > 1e-6 and g != 0.0:
                    vx[j, i] = g * gx / norm
                    vy[j, i] = g * gy / norm
                else:
                    vx[j, i] = 0.0
                    vy[j, i] = 0.0
    _walls(layer, tiles, solid_tiles, ux, uy)
    _walls(layer, tiles, solid_tiles, vx, vy)


@njit(cache=True, parallel=PARALLEL)
def _walls(layer, tiles, solid_tiles, ux, uy):
    """Mirror the wall-normal component into boundary solid points; keep the tangential."""
    ny, nx = layer.shape
    for t in prange(tiles.shape[0]):
        if solid_tiles[tiles[t, 0], tiles[t, 1]] == 0:
            continue
        j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
        for j in range(j0, j1):
            for i in range(i0, i1):
                if layer[j, i] != 1:
                    continue
                wl = i > 0 and layer[j, i - 1] == 0
                wr = i < nx - 1 and layer[j, i + 1] == 0
                wb = j > 0 and layer[j - 1, i] == 0
                wt = j < ny - 1 and layer[j + 1, i] == 0
                if wl and wr:
                    ux[j, i] = 0.0
                elif wl:
                    ux[j, i] = -ux[j, i - 1]
                elif wr:
                    ux[j, i] = -ux[j, i + 1]
                if wb and wt:
                    uy[j, i] = 0.0
                elif wb:
                    uy[j, i] = -uy[j - 1, i]
                elif wt:
                    uy[j, i] = -uy[j + 1, i]


@njit(cache=True)
def _cell(x, n):
    """Clamp ``x`` to [0, n - 1]; return the cell index (at most n - 2) and the fraction."""
    x = min(max(x, 0.0), n - 1.0)
    i = min(int(x), n - 2)
    return i, x - i


@njit(cache=True)
def _bilinear(a, x, y):
    ny, nx = a.shape
    i, fx = _cell(x, nx)
    j, fy = _cell(y, ny)
    return (1.0 - fy) * ((1.0 - fx) * a[j, i] + fx * a[j, i + 1]) + fy * (
        (1.0 - fx) * a[j + 1, i] + fx * a[j + 1, i + 1]
    )


@njit(cache=True)
def _cr_weights(f):
    f2 = f * f
    f3 = f2 * f
    return (
        0.5 * (-f3 + 2.0 * f2 - f),
        0.5 * (3.0 * f3 - 5.0 * f2 + 2.0),
        0.5 * (-3.0 * f3 + 4.0 * f2 + f),
        0.5 * (f3 - f2),
    )


@njit(cache=True)
def _row(a, j, ia, i, ib, ic, w0, w1, w2, w3):
    return w0 * a[j, ia] + w1 * a[j, i] + w2 * a[j, ib] + w3 * a[j, ic]


@njit(cache=True)
def _cubic(a, x, y):
    """Catmull-Rom bicubic interpolation (third order), indices clamped at the edges."""
    ny, nx = a.shape
    i, fx = _cell(x, nx)
    j, fy = _cell(y, ny)
    wx0, wx1, wx2, wx3 = _cr_weights(fx)
    wy0, wy1, wy2, wy3 = _cr_weights(fy)
    ia = max(i - 1, 0)
    ic = min(i + 2, nx - 1)
    ja = max(j - 1, 0)
    jc = min(j + 2, ny - 1)
    return (
        wy0 * _row(a, ja, ia, i, i + 1, ic, wx0, wx1, wx2, wx3)
        + wy1 * _row(a, j, ia, i, i + 1, ic, wx0, wx1, wx2, wx3)
        + wy2 * _row(a, j + 1, ia, i, i + 1, ic, wx0, wx1, wx2, wx3)
        + wy3 * _row(a, jc, ia, i, i + 1, ic, wx0, wx1, wx2, wx3)
    )


@njit(cache=True)
def _bilinear2(ax, ay, x, y):
    ny, nx = ax.shape
    i, fx = _cell(x, nx)
    j, fy = _cell(y, ny)
    w00 = (1.0 - fx) * (1.0 - fy)
    w10 = fx * (1.0 - fy)
    w01 = (1.0 - fx) * fy
    w11 = fx * fy
    return (
        w00 * ax[j, i] + w10 * ax[j, i + 1] + w01 * ax[j + 1, i] + w11 * ax[j + 1, i + 1],
        w00 * ay[j, i] + w10 * ay[j, i + 1] + w01 * ay[j + 1, i] + w11 * ay[j + 1, i + 1],
    )


@njit(cache=True)
def _water_side(phi, layer, x, y, v):
    """Clamp ``v``, interpolated at (x, y), to the corners of its cell on its side of walls.

    Next to land the interpolation stencil reaches across walls one point thick, to the
    water beyond: unclamped, a patch would leak through. A cell split by a diagonal
    wall (two opposite solid corners) leaves out the water corner across the wall from
    (x, y); a cell without solid corners leaves ``v`` as it is.
    """
    ny, nx = phi.shape
    i, fx = _cell(x, nx)
    j, fy = _cell(y, ny)
    w00 = layer[j, i] == 0
    w10 = layer[j, i + 1] == 0
    w01 = layer[j + 1, i] == 0
    w11 = layer[j + 1, i + 1] == 0
    if w00 and w10 and w01 and w11:
        return v
    u00 = u10 = u01 = u11 = True
    if w10 and w01 and not (w00 or w11):
        u10 = fx >= fy
        u01 = not u10
    elif w00 and w11 and not (w10 or w01):
        u00 = fx + fy <= 1.0
        u11 = not u00
    lo = np.inf
    hi = -np.inf
    if u00:
        lo = min(lo, phi[j, i])
        hi = max(hi, phi[j, i])
    if u10:
        lo = min(lo, phi[j, i + 1])
        hi = max(hi, phi[j, i + 1])
    if u01:
        lo = min(lo, phi[j + 1, i])
        hi = max(hi, phi[j + 1, i])
    if u11:
        lo = min(lo, phi[j + 1, i + 1])
        hi = max(hi, phi[j + 1, i + 1])
    return min(max(v, lo), hi)


@njit(cache=True)
def _growth_foot(vx, vy, x, y, sx, sy):
    """Trace (x, y) back through the growth velocity with the midpoint rule."""
    gx, gy = _bilinear2(vx, vy, x, y)
    gx, gy = _bilinear2(vx, vy, x - 0.5 * sx * gx, y - 0.5 * sy * gy)
    return x - sx * gx, y - sy * gy


@njit(cache=True)
def _no_jump(layer, x, y, x0, y0):
    """Return the foot (x0, y0) of water point (x, y), cut short where the way jumps land.

    With long steps a backtrace can cross a thin wall and take the patch from its far
    side. Walking the straight way in quarter cells from grid point to nearest grid
    point, land is met on a solid point, or between two diagonal water points whose
    two common neighbours are solid (a diagonal wall). A foot in water reached so is
    moved back to the last point before it; a foot in land is moved to the solid point
    met, whose value (clear water, see :func:`clamp_solid`) it then takes.
    """
    ny, nx = layer.shape
    n = int(np.ceil(4.0 * max(abs(x0 - x), abs(y0 - y))))
    if n < 2:
        return x0, y0
    pi = min(max(int(x + 0.5), 0), nx - 1)
    pj = min(max(int(y + 0.5), 0), ny - 1)
    px, py = x, y
    for k in range(1, n + 1):
        qx = x + (x0 - x) * k / n
        qy = y + (y0 - y) * k / n
        i = min(max(int(qx + 0.5), 0), nx - 1)
        j = min(max(int(qy + 0.5), 0), ny - 1)
        hit = layer[j, i] != 0
        if not hit and i != pi and j != pj and layer[pj, i] != 0 and layer[j, pi] != 0:
            hit = True
            j = pj
        if hit:
            fi = min(max(int(x0 + 0.5), 0), nx - 1)
            fj = min(max(int(y0 + 0.5), 0), ny - 1)
            return (px, py) if layer[fj, fi] == 0 else (float(i), float(j))
        pi, pj, px, py = i, j, qx, qy
    return x0, y0


@njit(cache=True)
def _sample(phi, layer, x, y, cubic, near):
    """Interpolate phi at (x, y), kept to its side of the walls when ``near``."""
    v = _cubic(phi, x, y) if cubic else _bilinear(phi, x, y)
    return _water_side(phi, layer, x, y, v) if near else v


@njit(cache=True, parallel=PARALLEL)
def advect(phi, out, ux, uy, vx, vy, layer, shore, tiles, near_solid, dx, dy, dt, cubic,
           d_uniform, width):
    """Semi-Lagrangian step (equation 5): drift backtrace, then growth, both midpoint (RK2).

    ``x1 = x - dt * u(x - dt/2 * u(x))`` with the drift u, then
    ``x0 = x1 - dt * v(x1 - dt/2 * v(x1))`` with the growth velocity v = growth * n where
    the point came from, and
    ``out[x] = phi(x0)``, interpolated with Catmull-Rom bicubic (``cubic``) or bilinear,
    clamped to +/- ``width``. Splitting so keeps a drifting, growing patch exact however
    far a step drifts it. Land must hold the mirror of the shore's water points (see
    :func:`clamp_solid`): it reads as clear water, so a patch drifts off the shore
    rather than out of it; a shore point that the drift pulls off the land traces back
    with its own drift. A water point next to land that the drift pushes onshore
    holds its patch: there the value is also at most what the drift along the shore
    (its onshore part dropped) brings, so a held patch slides along the shore. Near
    land, feet do not jump walls (:func:`_no_jump`) and stencils keep to their side
    (:func:`_water_side`).
    """
    ny, nx = phi.shape
    sx = dt / dx
    sy = dt / dy
    for t in prange(tiles.shape[0]):
        j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
        near = near_solid[tiles[t, 0], tiles[t, 1]] != 0
        # A uniform drift away from walls is its own midpoint value.
        straight = d_uniform and not near
        for j in range(j0, j1):
            for i in range(i0, i1):
                p = phi[j, i]
                if abs(p) >= width and shore[j, i] == 0:
                    # Far from the front: if the foot's cell is clamped alike, so is this.
                    ci, _ = _cell(i - sx * (ux[j, i] + vx[j, i]), nx)
                    cj, _ = _cell(j - sy * (uy[j, i] + vy[j, i]), ny)
                    if (phi[cj, ci] == p and phi[cj, ci + 1] == p and phi[cj + 1, ci] == p
                            and phi[cj + 1, ci + 1] == p):
                        out[j, i] = p
                        continue
                mx = ux[j, i]
                my = uy[j, i]
                if not straight:
                    hx = i - 0.5 * sx * mx
                    hy = j - 0.5 * sy * my
                    # (A midpoint in land would read the wall's mirrored velocity.)
                    if not (near and layer[min(max(int(hy + 0.5), 0), ny - 1),
                                           min(max(int(hx + 0.5), 0), nx - 1)] != 0):
                        mx, my = _bilinear2(ux, uy, hx, hy)
                s = shore[j, i]
                if s != 0 and (((s & 1) != 0 and ux[j, i] < 0.0)
                               or ((s & 2) != 0 and ux[j, i] > 0.0)
                               or ((s & 4) != 0 and uy[j, i] < 0.0)
                               or ((s & 8) != 0 and uy[j, i] > 0.0)):
                    # Drift off the land next to it: the water here comes from the
                    # shore (clear), not from the wall's mirrored velocity, which
                    # would leave the point standing and its patch streaming off it.
                    mx = ux[j, i]
                    my = uy[j, i]
                x0, y0 = _growth_foot(vx, vy, i - sx * mx, j - sy * my, sx, sy)
                if near:
                    x0, y0 = _no_jump(layer, float(i), float(j), x0, y0)
                v = _sample(phi, layer, x0, y0, cubic, near)
                if s != 0:
                    # Held where the drift pushes this point onto the land next to it:
                    # the patch cannot leave through the shore, so what drifts along
                    # the shore (the onshore part dropped) stays too.
                    tx = 0.0 if ((s & 1) != 0 and mx > 0.0) or ((s & 2) != 0 and mx < 0.0) else mx
                    ty = 0.0 if ((s & 4) != 0 and my > 0.0) or ((s & 8) != 0 and my < 0.0) else my
                    if tx != mx or ty != my:
                        x0, y0 = _growth_foot(vx, vy, i - sx * tx, j - sy * ty, sx, sy)
                        x0, y0 = _no_jump(layer, float(i), float(j), x0, y0)
                        v = min(v, _sample(phi, layer, x0, y0, cubic, near))
                out[j, i] = min(max(v, -width), width)


@njit(cache=True, parallel=PARALLEL)
def copy_tiles(src, dst, tiles):
    """Copy ``src`` into ``dst`` on the tiles."""
    ny, nx = src.shape
    for t in prange(tiles.shape[0]):
        j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
        for j in range(j0, j1):
            for i in range(i0, i1):
                dst[j, i] = src[j, i]


@njit(cache=True, parallel=PARALLEL)
def clamp_solid(phi, layer, tiles, solid_tiles, eps, width):
    """Make phi > 0 on every solid point of the tiles: land is never covered.

    A boundary solid point takes at least the mirror of its most covered water neighbour,
    so that a patch against the shore ends half-way between the last water point and the
    first land point, where the shore is.
    """
    ny, nx = phi.shape
    for t in prange(tiles.shape[0]):
        if solid_tiles[tiles[t, 0], tiles[t, 1]] == 0:
            continue
        j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
        for j in range(j0, j1):
            for i in range(i0, i1):
                k = layer[j, i]
                if k == 0:
                    continue
                v = max(phi[j, i], eps)
                if k == 1:
                    if i > 0 and layer[j, i - 1] == 0:
                        v = max(v, -phi[j, i - 1])
                    if i < nx - 1 and layer[j, i + 1] == 0:
                        v = max(v, -phi[j, i + 1])
                    if j > 0 and layer[j - 1, i] == 0:
                        v = max(v, -phi[j - 1, i])
                    if j < ny - 1 and layer[j + 1, i] == 0:
                        v = max(v, -phi[j + 1, i])
                phi[j, i] = min(v, width)


@njit(cache=True, parallel=PARALLEL)
def active_tiles(phi, tiles, width, flags):
    """Set ``flags[tile]`` to 1 where some |phi| < ``width`` on it, else 0."""
    ny, nx = phi.shape
    lim = width * (1.0 - 1e-6)
    for t in prange(tiles.shape[0]):
        j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
        f = 0
        for j in range(j0, j1):
            for i in range(i0, i1):
                if abs(phi[j, i]) < lim:
                    f = 1
                    break
            if f:
                break
        flags[tiles[t, 0], tiles[t, 1]] = f


@njit(cache=True, parallel=PARALLEL)
def gradient_error(phi, tiles, dx, dy, near):
    """Mean of ||grad(phi)| - 1| over the points with |phi| < ``near`` (0 when none)."""
    ny, nx = phi.shape
    total = 0.0
    count = 0
    for t in prange(tiles.shape[0]):
        j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
        for j in range(max(j0, 1), min(j1, ny - 1)):
            for i in range(max(i0, 1), min(i1, nx - 1)):
                if abs(phi[j, i]) >= near:
                    continue
                gx = (phi[j, i + 1] - phi[j, i - 1]) / (2.0 * dx)
                gy = (phi[j + 1, i] - phi[j - 1, i]) / (2.0 * dy)
                total += abs(np.sqrt(gx * gx + gy * gy) - 1.0)
                count += 1
    return total / count if count else 0.0


@njit(cache=True)
def max_speed2(ux, uy):
    """Largest ``ux**2 + uy**2`` of two arrays, in one pass without temporaries."""
    best = 0.0
    for j in range(ux.shape[0]):
        for i in range(ux.shape[1]):
            s = ux[j, i] * ux[j, i] + uy[j, i] * uy[j, i]
            if s > best:
                best = s
    return best


@njit(cache=True)
def grow_band(tiles, flags, rings, mark):
    """Tiles within ``rings`` of the active tiles among ``tiles``; cost follows the band.

    ``mark`` is a zeroed uint8 array of the tile grid's shape, left zeroed on return.
    """
    nty, ntx = flags.shape
    out = np.empty((tiles.shape[0] * (2 * rings + 1) ** 2, 2), dtype=np.int64)
    n = 0
    for t in range(tiles.shape[0]):
        tj = tiles[t, 0]
        ti = tiles[t, 1]
        if flags[tj, ti] == 0:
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

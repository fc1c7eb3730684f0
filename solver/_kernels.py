"""Numba kernels of one step, each run over a list of tiles (the narrow band).

A tile is a ``TILE x TILE`` block of grid points; ``tiles`` is an int array (n, 2) of tile
rows and columns. Grid indices are [j, i] with i along x. ``layer`` classifies points: 0 water,
1 a solid point with a water 4-neighbour (the paper's L/B/R/T boundary cells, equation 8),
2 and more solid points further in (the interior, equation 7).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ._band import TILE, dilate_tiles
from ._bspline import evaluate

__all__ = [
    "TILE",
    "extrapolate_into_solid",
    "drift_velocity",
    "walls",
    "band_speed2",
    "band_max_abs",
    "advect",
    "grow",
    "copy_tiles",
    "record_arrival",
    "intersect_water",
    "active_tiles",
    "gradient_error",
    "touches_land",
    "grow_band",
    "patches_window",
]
#: Run the tile loops on several threads (numba ``prange``): on 2 cores the growth pass
#: of the observed-map front at 1000 cells takes 7 ms instead of 34 (benchmarks/step.py).
PARALLEL = True
#: Cells from the front within which growth takes second-order ENO slopes.
ENO_CELLS = 3.0


@njit(cache=True)
def _bounds(tiles, t, ny, nx):
    j0 = tiles[t, 0] * TILE
    i0 = tiles[t, 1] * TILE
    return j0, min(j0 + TILE, ny), i0, min(i0 + TILE, nx)


@njit(cache=True, parallel=PARALLEL)
def extrapolate_into_solid(phi, wd, layer, points, starts, in_band, width):
    """Extend phi into the first solid layers: clear water, as far as it is.

    ``points`` (n, 2) lists the solid points of layers 1, 2, ... in that order, layer k
    from ``starts[k - 1]`` to ``starts[k]``. Each takes its own distance to the shore
    (``wd``, positive on land) plus the mean, over its 4-neighbours of a lower layer, of
    how far they are from being covered up to the shore (``phi - wd`` there), at most
    ``width``. Next to a patch that covers the water up to the wall the land is clear
    from the wall face on; next to clear water it is as far from the patch as that water
    plus the way to it, as a signed distance grows, so that water drifting off the shore
    is clear by the distance it came. Only points on tiles flagged in ``in_band`` are
    written, so the cost follows the band's stretch of shore.
    """
    ny, nx = phi.shape
    for k in range(1, starts.size):
        for q in prange(starts[k - 1], starts[k]):
            j = points[q, 0]
            i = points[q, 1]
            if in_band[j // TILE, i // TILE] == 0:
                continue
            s = 0.0
            n = 0
            if i > 0 and layer[j, i - 1] < k:
                s += phi[j, i - 1] - wd[j, i - 1]
                n += 1
            if i < nx - 1 and layer[j, i + 1] < k:
                s += phi[j, i + 1] - wd[j, i + 1]
                n += 1
            if j > 0 and layer[j - 1, i] < k:
                s += phi[j - 1, i] - wd[j - 1, i]
                n += 1
            if j < ny - 1 and layer[j + 1, i] < k:
                s += phi[j + 1, i] - wd[j + 1, i]
                n += 1
            if n > 0:
                phi[j, i] = min(wd[j, i] + max(s / n, 0.0), width)


@njit(cache=True)
def _drift_at(dux, duy, uniform, j, i):
    if uniform:
        return dux[0, 0], duy[0, 0]
    return dux[j, i], duy[j, i]


@njit(cache=True, parallel=PARALLEL)
def drift_velocity(layer, tiles, solid_tiles, dux, duy, d_uniform, less, unilateral, ux, uy):
    """Write the drift with the paper's solid walls (equations 6-8) to (``ux``, ``uy``).

    Water points take the drift, less ``less = (j0, i0, gx, gy)``: the correction
    (gx, gy) on the window whose first row and column are (j0, i0) (the congestion's
    pressure gradient; empty arrays for none). Interior solid points take the solid's
    velocity (zero);
    boundary solid points mirror the wall-normal component of their water neighbour, so
    that it vanishes on the wall face between them, and keep the tangential one (slip).
    With ``unilateral``, only a normal component towards the land is mirrored: one away
    from it is copied, so that floating matter leaves the shore freely (nothing flows
    into the solid, but nothing holds on to it either).
    """
    ny, nx = layer.shape
    cj0, ci0, gx, gy = less
    cny, cnx = gx.shape
    for t in prange(tiles.shape[0]):
        j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
        for j in range(j0, j1):
            for i in range(i0, i1):
                if layer[j, i] >= 2:
                    ux[j, i] = 0.0
                    uy[j, i] = 0.0
                else:
                    ux[j, i], uy[j, i] = _drift_at(dux, duy, d_uniform, j, i)
                    cj, ci = j - cj0, i - ci0
                    if 0 <= cj < cny and 0 <= ci < cnx:
                        ux[j, i] -= gx[cj, ci]
                        uy[j, i] -= gy[cj, ci]
    walls(layer, tiles, solid_tiles, unilateral, ux, uy)


@njit(cache=True)
def _mirror(u, into, unilateral):
    """Return the wall's value for a water neighbour's normal component ``u``.

    ``into`` is the sign of a component towards the land.
    """
    if unilateral and u * into <= 0.0:
        return u
    return -u


@njit(cache=True, parallel=PARALLEL)
def walls(layer, tiles, solid_tiles, unilateral, ux, uy):
    """Mirror the wall-normal component into boundary solid points; keep the tangential.

    With ``unilateral``, a normal component away from the land is copied instead.
    """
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
                    ux[j, i] = _mirror(ux[j, i - 1], 1.0, unilateral)
                elif wr:
                    ux[j, i] = _mirror(ux[j, i + 1], -1.0, unilateral)
                if wb and wt:
                    uy[j, i] = 0.0
                elif wb:
                    uy[j, i] = _mirror(uy[j - 1, i], 1.0, unilateral)
                elif wt:
                    uy[j, i] = _mirror(uy[j + 1, i], -1.0, unilateral)


@njit(cache=True)
def band_speed2(ux, uy, uniform, tiles):
    """Largest ``ux**2 + uy**2`` over the tiles (the whole field when ``uniform``)."""
    if uniform:
        return ux[0, 0] * ux[0, 0] + uy[0, 0] * uy[0, 0]
    ny, nx = ux.shape
    best = 0.0
    for t in range(tiles.shape[0]):
        j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
        for j in range(j0, j1):
            for i in range(i0, i1):
                s = ux[j, i] * ux[j, i] + uy[j, i] * uy[j, i]
                if s > best:
                    best = s
    return best


@njit(cache=True)
def band_max_abs(a, uniform, tiles):
    """Largest ``|a|`` over the tiles (``|a[0, 0]|`` when ``uniform``)."""
    if uniform:
        return abs(a[0, 0])
    ny, nx = a.shape
    best = 0.0
    for t in range(tiles.shape[0]):
        j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
        for j in range(j0, j1):
            for i in range(i0, i1):
                best = max(best, abs(a[j, i]))
    return best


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
def _no_jump(layer, x, y, x0, y0):
    """Return the foot (x0, y0) of water point (x, y), cut short where the way jumps land.

    With long steps a backtrace can cross a thin wall and take the patch from its far
    side. Walking the straight way in quarter cells from grid point to nearest grid
    point, land is met on a solid point, or between two diagonal water points whose
    two common neighbours are solid (a diagonal wall). A foot in water reached so is
    moved back to the last point before it; a foot in land is moved to the solid point
    met, whose value (clear water, see :func:`intersect_water`) it then takes.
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
def _held_cell(phi, wd, layer, x, y, tol):
    """Whether every water corner of (x, y)'s cell is covered up to the shore.

    Such a cell lies inside a mat pressed against the land (``phi <= wd`` at its water
    corners, ``wd`` the signed distance to the shore): what a foot there reads is the
    mat, not the land next to it.
    """
    ny, nx = phi.shape
    i, _ = _cell(x, nx)
    j, _ = _cell(y, ny)
    water = 0
    for b in range(j, j + 2):
        for a in range(i, i + 2):
            if layer[b, a] != 0:
                continue
            if phi[b, a] > wd[b, a] + tol:
                return False
            water += 1
    return water > 0


@njit(cache=True)
def _sample(phi, coef, layer, x, y, cubic, near):
    """Interpolate phi at (x, y), kept to its side of the walls when ``near``."""
    v = evaluate(coef, x, y) if cubic else _bilinear(phi, x, y)
    return _water_side(phi, layer, x, y, v) if near else v


@njit(cache=True, parallel=PARALLEL)
def advect(phi, coef, out, ux, uy, layer, wd, tiles, near_solid, dx, dy, dt, cubic,
           d_uniform, width):
    """Semi-Lagrangian drift step (equation 5) with the midpoint rule (RK2).

    ``out[x] = phi(x - dt * u(x - dt/2 * u(x)))``, interpolated from the cubic B-spline
    coefficients ``coef`` (``cubic``) or bilinearly from ``phi``, clamped to +/- ``width``.
    Land holds clear water (see :func:`intersect_water`), so a patch drifting off the
    shore leaves it. Near land, feet do not jump walls (:func:`_no_jump`) and the values
    keep to their side (:func:`_water_side`); a midpoint in land takes the point's own
    velocity rather than the wall's mirrored one; and a point whose foot lies within a
    mat pressed against the shore (:func:`_held_cell`), no nearer to the land than the
    point itself, stays covered up to the shore: the land's clear water is read only
    where the drift brings water off the land.
    """
    ny, nx = phi.shape
    sx = dt / dx
    sy = dt / dy
    tol = 1e-6 * min(dx, dy)
    for t in prange(tiles.shape[0]):
        j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
        near = near_solid[tiles[t, 0], tiles[t, 1]] != 0
        # A uniform drift away from walls is its own midpoint value.
        straight = d_uniform and not near
        for j in range(j0, j1):
            for i in range(i0, i1):
                p = phi[j, i]
                mx = ux[j, i]
                my = uy[j, i]
                if abs(p) >= width:
                    # Far from the front: if the foot's cell is clamped alike, so is this.
                    ci, _ = _cell(i - sx * mx, nx)
                    cj, _ = _cell(j - sy * my, ny)
                    if (phi[cj, ci] == p and phi[cj, ci + 1] == p and phi[cj + 1, ci] == p
                            and phi[cj + 1, ci + 1] == p):
                        out[j, i] = p
                        continue
                if not straight:
                    hx = i - 0.5 * sx * mx
                    hy = j - 0.5 * sy * my
                    if not (near and layer[min(max(int(hy + 0.5), 0), ny - 1),
                                           min(max(int(hx + 0.5), 0), nx - 1)] != 0):
                        mx, my = _bilinear2(ux, uy, hx, hy)
                x0 = i - sx * mx
                y0 = j - sy * my
                if near:
                    x0, y0 = _no_jump(layer, float(i), float(j), x0, y0)
                v = _sample(phi, coef, layer, x0, y0, cubic, near)
                if (near and layer[j, i] == 0 and wd[j, i] < v
                        and _bilinear(wd, x0, y0) <= wd[j, i]
                        and _held_cell(phi, wd, layer, x0, y0, tol)):
                    v = wd[j, i]
                out[j, i] = min(max(v, -width), width)


@njit(cache=True, inline="always")
def _godunov(g, a, b):
    """Upwind one-sided slopes ``a`` (backward) and ``b`` (forward): the squared term."""
    if g > 0.0:
        a = max(a, 0.0)
        b = min(b, 0.0)
    else:
        a = min(a, 0.0)
        b = max(b, 0.0)
    return max(a * a, b * b)


@njit(cache=True, inline="always")
def _minmod(a, b):
    if a * b <= 0.0:
        return 0.0
    return a if abs(a) < abs(b) else b


@njit(cache=True, inline="always")
def _seen(phi, wd, layer, j, i, p, h):
    """Return the point (j, i) as the Godunov stencil of a water point holding ``p`` sees.

    Returns ``(value, kind)``: kind 0 off the grid or solid (a wall face: no flux through
    it); 1 held at its distance to the shore (``phi <= wd``: the patch covers it up to
    the wall), which lies inside the patch as far as the free front is concerned, so it
    counts as a point a cell behind; 2 free.
    """
    ny, nx = phi.shape
    if j < 0 or j >= ny or i < 0 or i >= nx or layer[j, i] != 0:
        return 0.0, 0
    v = phi[j, i]
    if v <= wd[j, i] + 1e-9 * h:
        return min(v, p - h), 1
    return v, 2


@njit(cache=True, inline="always")
def _one_sided(layer, phi, wd, j, i, dj, di, h, eno):
    """Backward and forward slopes of phi at water point (j, i) along (dj, di).

    Second-order ENO (Osher & Shu) within ``eno`` of the front where the points two away
    are water and free, first order otherwise (farther out only the band's edge moves);
    a slope across a wall face is 0 (no flux through it). A held
    neighbour (see :func:`_seen`) counts as a point a cell behind this one, so that the
    shore neither slows a front running along it (a channel one point wide, where every
    covered point is held) nor lets die-off eat the patch from the wall.
    """
    p = phi[j, i]
    vm, km = _seen(phi, wd, layer, j - dj, i - di, p, h)
    vp, kp = _seen(phi, wd, layer, j + dj, i + di, p, h)
    back = (p - vm) / h if km else 0.0
    fwd = (vp - p) / h if kp else 0.0
    if km == 2 and kp == 2 and abs(p) < eno:
        c = (vp - 2.0 * p + vm) / h
        vmm, kmm = _seen(phi, wd, layer, j - 2 * dj, i - 2 * di, p, h)
        if kmm == 2:
            back += 0.5 * _minmod((p - 2.0 * vm + vmm) / h, c)
        vpp, kpp = _seen(phi, wd, layer, j + 2 * dj, i + 2 * di, p, h)
        if kpp == 2:
            fwd -= 0.5 * _minmod(c, (vpp - 2.0 * vp + p) / h)
    return back, fwd


@njit(cache=True, parallel=PARALLEL)
def grow(phi, out, layer, wd, tiles, growth, g_uniform, dx, dy, dt, width):
    """Move the front along its normal: ``out = phi - dt * growth * |grad phi|`` on water.

    The Godunov upwind gradient (Osher & Sethian) of ``phi_t + growth |grad phi| = 0``,
    with second-order ENO slopes: the discretisation of an Eikonal front, with no
    interpolation, so a step adds no diffusion, and a front runs through channels one
    point wide, straight or staircase. A solid 4-neighbour is a wall: its slope is left
    out (no flux through the wall face), so the shore neither feeds nor slows the front
    (see :func:`_one_sided`; ``wd`` is the signed distance to the shore). Solid points,
    and points clamped alike with their 4-neighbours (nothing to move), are copied.
    """
    ny, nx = phi.shape
    eno = ENO_CELLS * min(dx, dy)
    for t in prange(tiles.shape[0]):
        j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
        for j in range(j0, j1):
            for i in range(i0, i1):
                p = phi[j, i]
                g = growth[0, 0] if g_uniform else growth[j, i]
                if layer[j, i] != 0 or g == 0.0:
                    out[j, i] = p
                    continue
                if (abs(p) >= width and 0 < i < nx - 1 and 0 < j < ny - 1
                        and phi[j, i - 1] == p and phi[j, i + 1] == p
                        and phi[j - 1, i] == p and phi[j + 1, i] == p):
                    out[j, i] = p
                    continue
                a, b = _one_sided(layer, phi, wd, j, i, 0, 1, dx, eno)
                sq = _godunov(g, a, b)
                a, b = _one_sided(layer, phi, wd, j, i, 1, 0, dy, eno)
                sq += _godunov(g, a, b)
                out[j, i] = min(max(p - dt * g * np.sqrt(sq), -width), width)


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
def record_arrival(before, phi, arrival, tiles, t0, dt):
    """Set ``arrival`` where the step from ``t0`` to ``t0 + dt`` first covered a point.

    The crossing time is where phi, linear in time from ``before`` to ``phi``, reaches 0.
    Points with a finite arrival keep it (the first cover counts).
    """
    ny, nx = phi.shape
    for t in prange(tiles.shape[0]):
        j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
        for j in range(j0, j1):
            for i in range(i0, i1):
                p1 = phi[j, i]
                if p1 <= 0.0 and arrival[j, i] == np.inf:
                    p0 = before[j, i]
                    f = p0 / (p0 - p1) if p0 > 0.0 else 0.0
                    arrival[j, i] = t0 + dt * min(f, 1.0)


@njit(cache=True, parallel=PARALLEL)
def intersect_water(phi, water_distance, tiles, width):
    """Keep the patches to the water: ``phi = clip(max(phi, water_distance), +/- width)``.

    ``water_distance`` is the signed distance to the shore (negative on water), so a
    patch is the intersection of phi <= 0 with the water: land is never covered, and a
    patch pressed against the shore ends on the wall face with a distance to it, which
    a later step reads as clear water beyond the face.
    """
    ny, nx = phi.shape
    for t in prange(tiles.shape[0]):
        j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
        for j in range(j0, j1):
            for i in range(i0, i1):
                phi[j, i] = min(max(phi[j, i], water_distance[j, i], -width), width)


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
def gradient_error(phi, tiles, dx, dy, lo, hi):
    """Mean of ||grad(phi)| - 1| over the points with ``lo <= |phi| < hi`` (0 when none)."""
    ny, nx = phi.shape
    total = 0.0
    count = 0
    for t in prange(tiles.shape[0]):
        j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
        for j in range(max(j0, 1), min(j1, ny - 1)):
            for i in range(max(i0, 1), min(i1, nx - 1)):
                a = abs(phi[j, i])
                if a < lo or a >= hi:
                    continue
                gx = (phi[j, i + 1] - phi[j, i - 1]) / (2.0 * dx)
                gy = (phi[j + 1, i] - phi[j - 1, i]) / (2.0 * dy)
                total += abs(np.sqrt(gx * gx + gy * gy) - 1.0)
                count += 1
    return total / count if count else 0.0


@njit(cache=True)
def touches_land(phi, layer, tiles, solid_tiles):
    """Whether a covered water point on the tiles has a solid 4-neighbour."""
    ny, nx = phi.shape
    for t in range(tiles.shape[0]):
        if solid_tiles[tiles[t, 0], tiles[t, 1]] == 0:
            continue
        j0, j1, i0, i1 = _bounds(tiles, t, ny, nx)
        for j in range(j0, j1):
            for i in range(i0, i1):
                if layer[j, i] != 0 or phi[j, i] > 0.0:
                    continue
                if ((i > 0 and layer[j, i - 1] != 0) or (i < nx - 1 and layer[j, i + 1] != 0)
                        or (j > 0 and layer[j - 1, i] != 0)
                        or (j < ny - 1 and layer[j + 1, i] != 0)):
                    return True
    return False


@njit(cache=True)
def grow_band(tiles, flags, rings, mark):
    """Tiles within ``rings`` of the active tiles among ``tiles``; cost follows the band.

    ``mark`` is a zeroed uint8 array of the tile grid's shape, left zeroed on return.
    """
    return dilate_tiles(tiles, rings, mark, flags, True)


@njit(cache=True)
def _edge_hits(phi, solid, fixed, along_x, lo, hi):
    """First and last index of covered water on one grid edge (row or column ``fixed``)."""
    first, last = hi, lo - 1
    for k in range(lo, hi):
        j, i = (fixed, k) if along_x else (k, fixed)
        if phi[j, i] <= 0.0 and not solid[j, i]:
            if first == hi:
                first = k
            last = k
    return first, last


@njit(cache=True)
def patches_window(tiles, phi, solid):
    """Return rows j0:j1 and columns i0:i1 that hold every patch: the band's and the edges'.

    A patch's edge, at its front or along the shore (held near 0 there), is in the band,
    so a covered point outside the band's bounding box lies on a straight run of covered
    points off the band that ends on the grid's open edge (a patch reaching the edge has
    no front there): the covered points on the grid's four edges widen the box to them.
    """
    ny, nx = phi.shape
    j0, j1, i0, i1 = ny, 0, nx, 0
    for t in range(tiles.shape[0]):
        tj0, tj1, ti0, ti1 = _bounds(tiles, t, ny, nx)
        j0, j1, i0, i1 = min(j0, tj0), max(j1, tj1), min(i0, ti0), max(i1, ti1)
    for fixed, along_x in ((0, True), (ny - 1, True), (0, False), (nx - 1, False)):
        first, last = _edge_hits(phi, solid, fixed, along_x, 0, nx if along_x else ny)
        if first > last:
            continue
        if along_x:
            j0, j1 = min(j0, fixed), max(j1, fixed + 1)
            i0, i1 = min(i0, first), max(i1, last + 1)
        else:
            i0, i1 = min(i0, fixed), max(i1, fixed + 1)
            j0, j1 = min(j0, first), max(j1, last + 1)
    return j0, j1, i0, i1

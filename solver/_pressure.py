"""The mat's pressure equation on its box: the five-point stencil and the gradient.

Points of the box are classed by ``kind``: :data:`MAT` (a covered point of a patch that
touches land), :data:`WATER` (uncovered water), :data:`LAND`, or 0 (the box's ring and
covered points of free patches, which no mat point neighbours). See
:mod:`solver._congestion` for the model; the operator's layout is
:mod:`solver._multigrid`'s.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ._kernels import PARALLEL

__all__ = [
    "LAND", "MAT", "THETA_MIN", "WATER", "assemble", "classify", "extend_into_water",
    "free_negative", "gradient", "on_unknowns",
]

MAT, WATER, LAND = 1, 2, 3
#: Smallest fraction of a link at which the free front is placed (ghost fluid).
THETA_MIN = 1e-2


_FOUR = ((0, 1), (0, -1), (1, 0), (-1, 0))


@njit(cache=True, parallel=PARALLEL)
def classify(cov, sol, labels, count, phi, kind, act):
    """Class the box's points and find the mats; return their points' count and a check.

    ``cov``, ``sol`` (bool) and ``labels`` (the 4-connected patches of ``cov``, 1 ..
    ``count``) carry a ring of 0 around the box. Writes ``kind`` (:data:`MAT` on the
    points of patches with a land 4-neighbour, :data:`WATER` on uncovered water,
    :data:`LAND`, 0 on the ring and on free patches) and ``act`` (the mat points of
    patches that also have a free front, a water 4-neighbour: a mat without one, a whole
    basin covered, has no unique pressure). Returns the number of mat points, that of
    ``act``, and whether ``phi`` is finite on the mat points and the water points next
    to them.
    Rows run in parallel; the per-patch flags are only ever set to True.
    """
    ny, nx = kind.shape
    touches = np.zeros(count + 1, dtype=np.bool_)
    front = np.zeros(count + 1, dtype=np.bool_)
    kind[0] = kind[ny - 1] = 0
    act[0] = act[ny - 1] = False
    for j in prange(1, ny - 1):
        sn, sc, ss, lc = sol[j + 1], sol[j], sol[j - 1], labels[j]
        kind[j, 0] = kind[j, nx - 1] = 0
        act[j, 0] = act[j, nx - 1] = False
        for i in range(1, nx - 1):
            kind[j, i] = LAND if sc[i] else (0 if cov[j, i] else WATER)
            k = lc[i]
            if k and not touches[k] and (sc[i - 1] or sc[i + 1] or sn[i] or ss[i]):
                touches[k] = True
    mats = 0
    bad = 0
    for j in prange(1, ny - 1):
        kc, lc = kind[j], labels[j]
        for i in range(1, nx - 1):
            k = lc[i]
            if k == 0 or not touches[k]:
                continue
            kc[i] = MAT
            mats += 1
            if not np.isfinite(phi[j, i]):
                bad += 1
            for dj, di in _FOUR:
                if kind[j + dj, i + di] == WATER:
                    front[k] = True
                    if not np.isfinite(phi[j + dj, i + di]):
                        bad += 1
    active = 0
    for j in prange(1, ny - 1):
        kc, lc, ac = kind[j], labels[j], act[j]
        for i in range(1, nx - 1):
            ac[i] = kc[i] == MAT and front[lc[i]]
            if ac[i]:
                active += 1
    return mats, active, bad == 0


@njit(cache=True)
def _links(dx, dy):
    # (dj, di, spacing, sign along the axis, axis: 0 for x)
    return ((0, 1, dx, 1.0, 0), (0, -1, dx, -1.0, 0), (1, 0, dy, 1.0, 1), (-1, 0, dy, -1.0, 1))


@njit(cache=True, parallel=PARALLEL)
def assemble(kind, act, phi, ux, uy, dx, dy, diag, wx, wy, rhs):
    """Write -Laplace on the active mat points and its right-hand side.

    A link to a mat neighbour has weight ``1 / h**2`` (to a freed one, ``act`` False,
    it is a Dirichlet 0 a cell away); to uncovered water, the ghost-fluid Dirichlet 0 at
    ``theta = phi_a / (phi_a - phi_b)`` of the link adds ``1 / (theta h**2)`` to the
    diagonal; a land face adds its Neumann flux ``U . n_out / h`` to the right-hand side.
    Every output is written on every point (0 off the active ones). ``ux``, ``uy`` are
    the drift inside the box's ring (their (0, 0) is the box's (1, 1)).
    """
    ny, nx = kind.shape
    ix2, iy2 = 1.0 / (dx * dx), 1.0 / (dy * dy)
    diag[0] = wx[0] = wy[0] = rhs[0] = 0.0
    diag[ny - 1] = wx[ny - 1] = wy[ny - 1] = rhs[ny - 1] = 0.0
    for j in prange(1, ny - 1):
        an, ac, a_s = act[j + 1], act[j], act[j - 1]
        for i in range(nx):
            diag[j, i] = 0.0
            wx[j, i] = 0.0
            wy[j, i] = 0.0
            rhs[j, i] = 0.0
            if not ac[i]:
                continue
            if 0 < i < nx - 1 and ac[i - 1] and ac[i + 1] and an[i] and a_s[i]:
                # inside the unknowns (the common case): the plain five-point stencil
                diag[j, i] = 2.0 * (ix2 + iy2)
                wx[j, i] = ix2
                wy[j, i] = iy2
                continue
            for dj, di, h, sign, axis in _links(dx, dy):
                b = kind[j + dj, i + di]
                inv_h2 = 1.0 / (h * h)
                if b == MAT:
                    diag[j, i] += inv_h2
                    if act[j + dj, i + di] and dj + di > 0:
                        if axis == 0:
                            wx[j, i] = inv_h2
                        else:
                            wy[j, i] = inv_h2
                elif b == WATER:
                    pa = phi[j, i]
                    theta = max(pa / (pa - phi[j + dj, i + di]), THETA_MIN)
                    diag[j, i] += inv_h2 / theta
                elif b == LAND:
                    u = ux[j - 1, i - 1] if axis == 0 else uy[j - 1, i - 1]
                    rhs[j, i] += sign * u / h


@njit(cache=True, parallel=PARALLEL)
def gradient(kind, act, singular, p, phi, ux, uy, dx, dy, gx, gy):
    """Write ``grad p`` on the mat points: per axis the mean of the two face gradients.

    ``(p_b - p_a) / h`` to a mat point, ``(0 - p_a) / (theta h)`` across the free front,
    ``U`` on a land face of a point with ``p > 0`` (the Neumann ghost), 0 on a land face
    of a freed point; a singular mat (no free front) gets ``U`` itself. 0 off the mat.
    ``ux``, ``uy`` are :func:`assemble`'s.
    """
    ny, nx = kind.shape
    gx[0] = gy[0] = gx[ny - 1] = gy[ny - 1] = 0.0
    for j in prange(1, ny - 1):
        kn, kc, ks = kind[j + 1], kind[j], kind[j - 1]
        pn, pc, ps = p[j + 1], p[j], p[j - 1]
        for i in range(nx):
            gx[j, i] = 0.0
            gy[j, i] = 0.0
            if kc[i] != MAT:
                continue
            if (0 < i < nx - 1 and kc[i - 1] == MAT and kc[i + 1] == MAT and kn[i] == MAT
                    and ks[i] == MAT and not singular[j, i]):
                # inside the mat (the common case): central differences
                gx[j, i] = (pc[i + 1] - pc[i - 1]) / (2.0 * dx)
                gy[j, i] = (pn[i] - ps[i]) / (2.0 * dy)
                continue
            if singular[j, i]:
                gx[j, i] = ux[j - 1, i - 1]
                gy[j, i] = uy[j - 1, i - 1]
                continue
            for dj, di, h, sign, axis in _links(dx, dy):
                b = kind[j + dj, i + di]
                face = 0.0
                if b == MAT:
                    face = sign * (p[j + dj, i + di] - p[j, i]) / h
                elif b == WATER:
                    pa = phi[j, i]
                    theta = max(pa / (pa - phi[j + dj, i + di]), THETA_MIN)
                    face = -sign * p[j, i] / (theta * h)
                elif b == LAND and act[j, i]:
                    face = ux[j - 1, i - 1] if axis == 0 else uy[j - 1, i - 1]
                if axis == 0:
                    gx[j, i] += 0.5 * face
                else:
                    gy[j, i] += 0.5 * face


@njit(cache=True, parallel=PARALLEL)
def extend_into_water(gx, gy, kind, layers):
    """Extend gx, gy from the mat points into uncovered water, layer by layer.

    A water point with 4-neighbours of earlier layers (the mat is layer 0) takes their
    mean; ``layers`` times. Other points are left as they are. A layer's rows run in
    parallel: a point reads only its neighbours of earlier layers, which no one writes.
    """
    ny, nx = kind.shape
    level = np.empty((ny, nx), dtype=np.int8)
    for j in prange(ny):
        for i in range(nx):
            level[j, i] = 0 if kind[j, i] == MAT else -1
    for layer in range(1, layers + 1):
        added = 0
        for j in prange(1, ny - 1):
            kc, lc, ln, ls = kind[j], level[j], level[j + 1], level[j - 1]
            for i in range(1, nx - 1):
                if kc[i] != WATER or lc[i] >= 0:
                    continue
                count = 0
                sx = 0.0
                sy = 0.0
                for dj, di, lv in ((0, 1, lc[i + 1]), (0, -1, lc[i - 1]), (1, 0, ln[i]),
                                   (-1, 0, ls[i])):
                    if 0 <= lv < layer:
                        count += 1
                        sx += gx[j + dj, i + di]
                        sy += gy[j + dj, i + di]
                if count:
                    gx[j, i] = sx / count
                    gy[j, i] = sy / count
                    lc[i] = layer
                    added += 1
        if added == 0:
            break


@njit(cache=True, parallel=PARALLEL)
def on_unknowns(p, act):
    """Set ``p`` to 0 off the unknowns ``act``; return their number."""
    ny, nx = p.shape
    count = 0
    for j in prange(ny):
        for i in range(nx):
            if act[j, i]:
                count += 1
            else:
                p[j, i] = 0.0
    return count


@njit(cache=True, parallel=PARALLEL)
def free_negative(p, act):
    """Free the unknowns where ``p < 0`` (``act`` False, ``p`` 0 there).

    Returns the number freed, and the smallest and the largest ``p`` on the unknowns
    before (0 and 0 when there are none).
    """
    ny, nx = p.shape
    low = 0.0
    high = 0.0
    for j in prange(ny):
        for i in range(nx):
            if act[j, i]:
                low = min(low, p[j, i])
                high = max(high, p[j, i])
    freed = 0
    if low < 0.0:
        for j in prange(ny):
            for i in range(nx):
                if act[j, i] and p[j, i] < 0.0:
                    act[j, i] = False
                    p[j, i] = 0.0
                    freed += 1
    return freed, low, high

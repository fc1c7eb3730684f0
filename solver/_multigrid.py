"""Multigrid-preconditioned CG for a five-point SPD operator on a masked grid.

The operator is stored on the grid itself: ``A x`` at an active point a is

    diag[a] x[a] - sum over its 4-neighbours b of w(a, b) x[b],

with ``wx[j, i]`` the weight of the link from (j, i) to (j, i + 1) and ``wy[j, i]`` that
to (j + 1, i). A link to an inactive point has weight 0 (the point is a Dirichlet 0 or
nothing), and the arrays carry a ring of inactive points so no stencil leaves them. The
congestion projection (:mod:`solver._congestion`) assembles its pressure equation this
way on the box around a mat.

The preconditioner is a V-cycle of *aggregation* multigrid on 2 x 2 blocks of points
(Braess 1995; Notay 2010): the prolongation is piecewise constant, so the Galerkin coarse
operator ``P^T A P`` is again a five-point operator on a grid of half the size, with
exact coefficients on any mask (sums of the fine links between two blocks; a block's
diagonal is its points' diagonals less twice its inner links). That is what lets a
hierarchy be built in a fraction of a millisecond for every new mat, where an algebraic
setup (pyamg's Ruge-Stuben took 55 ms on a 70,000-point mat, and its Python V-cycle 5 ms)
costs more than the whole step. The smoother is red-black Gauss-Seidel, red then black
before the coarse correction and black then red after it, so the cycle is symmetric and
CG may use it; the coarse correction is scaled by :data:`OVERCORRECT`, the usual remedy
for the energy a piecewise-constant prolongation misses (Braess 1995). The coarsest level
(at most :data:`COARSEST` points) is solved exactly by its Cholesky factor.

The V-cycle is one compiled call; CG's loop is Python over compiled kernels (its dot
products included: BLAS's own threads, spinning after each ``np.vdot``, fought numba's for
the two cores and made a CG iteration 30 times longer).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ._kernels import PARALLEL
from ._workspace import Workspace

__all__ = ["Hierarchy"]

#: Points of the coarsest level, solved directly.
COARSEST = 64
#: Scale of the coarse-grid correction (piecewise-constant prolongation under-corrects
#: smooth errors; 1 would be the plain correction).
OVERCORRECT = 1.8
#: Levels with fewer grid points run their loops on one thread (a parallel region costs
#: more than the work there).
SERIAL_BELOW = 16384


# The row kernels index rows through views (``x[row:row + nx]``): with flat indices
# such as ``p - nx`` numba cannot rule out a negative index, and its wraparound test on
# every access made them four times slower.


@njit(cache=True)
def _sweep_row(o, nx, j, x, b, inv, wx, wy, tmp, colour):
    """Gauss-Seidel on row j's points of one colour (``inv``: 1 / diag, 0 if inactive).

    The whole row is computed into ``tmp`` (a loop the compiler vectorises), then its
    points of the colour are copied: a stride-2 loop of the update ran 1.7 times longer.
    A point of one colour reads only the other colour, so the row's old values serve.
    """
    row = o + j * nx
    xc, xn, xs = x[row: row + nx], x[row + nx: row + 2 * nx], x[row - nx: row]
    bc, ic, tc = b[row: row + nx], inv[row: row + nx], tmp[row: row + nx]
    wxc, wyc, wys = wx[row: row + nx], wy[row: row + nx], wy[row - nx: row]
    for i in range(1, nx - 1):
        tc[i] = (
            bc[i] + wxc[i] * xc[i + 1] + wxc[i - 1] * xc[i - 1]
            + wyc[i] * xn[i] + wys[i] * xs[i]
        ) * ic[i]
    for i in range(1 + (j + 1 + colour) % 2, nx - 1, 2):
        xc[i] = tc[i]


@njit(cache=True)
def _apply_row(o, nx, j, x, diag, wx, wy, out):
    """``out = A x`` on row j (0 on inactive points: their diagonal and links are 0)."""
    row = o + j * nx
    xc, xn, xs = x[row: row + nx], x[row + nx: row + 2 * nx], x[row - nx: row]
    dc, oc = diag[row: row + nx], out[row: row + nx]
    wxc, wyc, wys = wx[row: row + nx], wy[row: row + nx], wy[row - nx: row]
    for i in range(1, nx - 1):
        oc[i] = (
            dc[i] * xc[i] - wxc[i] * xc[i + 1] - wxc[i - 1] * xc[i - 1]
            - wyc[i] * xn[i] - wys[i] * xs[i]
        )


@njit(cache=True)
def _residual_row(o, nx, j, x, b, diag, wx, wy, r):
    """``r = b - A x`` on row j (0 on inactive points, where ``b`` is 0)."""
    _apply_row(o, nx, j, x, diag, wx, wy, r)
    row = o + j * nx
    bc, rc = b[row: row + nx], r[row: row + nx]
    for i in range(1, nx - 1):
        rc[i] = bc[i] - rc[i]


@njit(cache=True)
def _restrict_row(o, nx, oc, cnx, jc, r, bc):
    """Coarse row jc: the sums of fine rows 2jc-1, 2jc over columns 2ic-1, 2ic."""
    f = o + (2 * jc - 1) * nx
    r0, r1 = r[f: f + nx], r[f + nx: f + 2 * nx]
    c = bc[oc + jc * cnx: oc + (jc + 1) * cnx]
    for ic in range(1, cnx - 1):
        i = 2 * ic - 1
        c[ic] = r0[i] + r0[i + 1] + r1[i] + r1[i + 1]


@njit(cache=True)
def _prolong_row(o, nx, oc, cnx, j, xc, inv, scale, x):
    """Add the scaled coarse values to row j's active points (``inv`` nonzero)."""
    row = o + j * nx
    crow = oc + ((j + 1) // 2) * cnx
    xr, ir, cr = x[row: row + nx], inv[row: row + nx], xc[crow: crow + cnx]
    for ic in range(1, cnx - 1):  # fine columns 2 ic - 1 and 2 ic (the latter may be
        v = scale * cr[ic]          # the ring, where inv is 0)
        i = 2 * ic - 1
        xr[i] += v * (ir[i] != 0.0)
        xr[i + 1] += v * (ir[i + 1] != 0.0)


@njit(cache=True, parallel=PARALLEL)
def _sweep_par(o, ny, nx, x, b, inv, wx, wy, tmp, colour):
    for j in prange(1, ny - 1):
        _sweep_row(o, nx, j, x, b, inv, wx, wy, tmp, colour)


@njit(cache=True, parallel=PARALLEL)
def _residual_par(o, ny, nx, x, b, diag, wx, wy, r):
    for j in prange(1, ny - 1):
        _residual_row(o, nx, j, x, b, diag, wx, wy, r)


@njit(cache=True, parallel=PARALLEL)
def _restrict_par(o, nx, oc, cny, cnx, r, bc):
    for jc in prange(1, cny - 1):
        _restrict_row(o, nx, oc, cnx, jc, r, bc)


@njit(cache=True, parallel=PARALLEL)
def _prolong_par(o, ny, nx, oc, cnx, xc, inv, scale, x):
    for j in prange(1, ny - 1):
        _prolong_row(o, nx, oc, cnx, j, xc, inv, scale, x)


@njit(cache=True)
def _start_row(o, nx, j, x, b, inv):
    """Row j of the first half-sweep from x = 0: colour 0 is ``b / diag``, colour 1 is 0.

    Its neighbours are all 0, so the sweep needs no stencil (nor the zeroing before it).
    """
    row = o + j * nx
    xc, bc, ic = x[row: row + nx], b[row: row + nx], inv[row: row + nx]
    xc[0] = xc[nx - 1] = 0.0
    for i in range(1, nx - 1):
        xc[i] = ((i + j + 1) & 1) * ic[i] * bc[i]


@njit(cache=True, parallel=PARALLEL)
def _start_par(o, ny, nx, x, b, inv):
    for j in prange(1, ny - 1):
        _start_row(o, nx, j, x, b, inv)


@njit(cache=True)
def _smooth(meta, k, x, b, inv, wx, wy, tmp, first, colours):
    """Red-black Gauss-Seidel on level k: ``colours`` half-sweeps from colour ``first``."""
    o, ny, nx = meta[k, 0], meta[k, 1], meta[k, 2]
    for c in range(colours):
        colour = (first + c) % 2
        if ny * nx >= SERIAL_BELOW:
            _sweep_par(o, ny, nx, x, b, inv, wx, wy, tmp, colour)
        else:
            for j in range(1, ny - 1):
                _sweep_row(o, nx, j, x, b, inv, wx, wy, tmp, colour)


@njit(cache=True)
def _vcycle(meta, diag, inv, wx, wy, x, b0, b, r, chol, points, scale):
    """One V-cycle from a zero guess: level 0's ``x`` from ``b0``.

    ``b`` holds the coarse levels' right-hand sides (its level 0 part is not read), ``r``
    is scratch.
    """
    levels = meta.shape[0]
    for k in range(levels - 1):
        bk = b0 if k == 0 else b
        o, ny, nx = meta[k, 0], meta[k, 1], meta[k, 2]
        oc, cny, cnx = meta[k + 1, 0], meta[k + 1, 1], meta[k + 1, 2]
        # Red from zero, then black.
        x[o: o + nx] = 0.0
        x[o + (ny - 1) * nx: o + ny * nx] = 0.0
        if ny * nx >= SERIAL_BELOW:
            _start_par(o, ny, nx, x, bk, inv)
        else:
            for j in range(1, ny - 1):
                _start_row(o, nx, j, x, bk, inv)
        _smooth(meta, k, x, bk, inv, wx, wy, r, 1, 1)
        if ny * nx >= SERIAL_BELOW:
            _residual_par(o, ny, nx, x, bk, diag, wx, wy, r)
            _restrict_par(o, nx, oc, cny, cnx, r, b)
        else:
            for j in range(1, ny - 1):
                _residual_row(o, nx, j, x, bk, diag, wx, wy, r)
            for jc in range(1, cny - 1):
                _restrict_row(o, nx, oc, cnx, jc, r, b)
    # The coarsest level, exactly: L L^T x = b.
    o, ny, nx = meta[levels - 1, 0], meta[levels - 1, 1], meta[levels - 1, 2]
    bk = b0 if levels == 1 else b
    x[o : o + ny * nx] = 0.0
    n = points.size
    y = np.empty(n)
    for a in range(n):
        s = bk[o + points[a]]
        for c in range(a):
            s -= chol[a, c] * y[c]
        y[a] = s / chol[a, a]
    for a in range(n - 1, -1, -1):
        s = y[a]
        for c in range(a + 1, n):
            s -= chol[c, a] * x[o + points[c]]
        x[o + points[a]] = s / chol[a, a]
    for k in range(levels - 2, -1, -1):
        bk = b0 if k == 0 else b
        o, ny, nx = meta[k, 0], meta[k, 1], meta[k, 2]
        oc, cnx = meta[k + 1, 0], meta[k + 1, 2]
        if ny * nx >= SERIAL_BELOW:
            _prolong_par(o, ny, nx, oc, cnx, x, inv, scale, x)
        else:
            for j in range(1, ny - 1):
                _prolong_row(o, nx, oc, cnx, j, x, inv, scale, x)
        _smooth(meta, k, x, bk, inv, wx, wy, r, 1, 2)


# CG's reductions may reassociate their sums: in order, each add waits on the last,
# and a dot product of 100,000 points took 50 microseconds.
@njit(cache=True, parallel=PARALLEL, fastmath={"reassoc"})
def _dot(a, b, n):
    total = 0.0
    for p in prange(n):
        total += a[p] * b[p]
    return total


@njit(cache=True, parallel=PARALLEL, fastmath={"reassoc"})
def _apply_dot(ny, nx, x, diag, wx, wy, out):
    """``out = A x``; returns ``x . out``."""
    total = 0.0
    for j in prange(1, ny - 1):
        _apply_row(0, nx, j, x, diag, wx, wy, out)
        row = j * nx
        xc, oc = x[row: row + nx], out[row: row + nx]
        part = 0.0
        for i in range(1, nx - 1):
            part += xc[i] * oc[i]
        total += part
    return total


@njit(cache=True, parallel=PARALLEL, fastmath={"reassoc"})
def _update(x, r, d, ad, alpha, rhs, n):
    """CG's step: ``x += alpha d``, ``r -= alpha A d``; returns the new ``x . rhs``."""
    total = 0.0
    for p in prange(n):
        x[p] += alpha * d[p]
        r[p] -= alpha * ad[p]
        total += x[p] * rhs[p]
    return total


@njit(cache=True, parallel=PARALLEL)
def _direction(d, z, beta, n):
    for p in prange(n):
        d[p] = z[p] + beta * d[p]


@njit(cache=True)
def _clear_ring(a, o, ny, nx):
    """Set the outer ring of the level (o, ny, nx) of the flat array ``a`` to 0."""
    a[o: o + nx] = 0.0
    a[o + (ny - 1) * nx: o + ny * nx] = 0.0
    for j in range(ny):
        a[o + j * nx] = a[o + j * nx + nx - 1] = 0.0


@njit(cache=True, parallel=PARALLEL)
def _load(diag, wx, wy, act, d, lx, ly, la, inv):
    """Copy level 0's operator into the hierarchy's arrays; return its unknowns' count.

    The diagonal is set to 0 off the unknowns (the residual then needs no mask) and
    ``inv`` to ``1 / diag`` on them (the smoother's factor), 0 elsewhere.
    """
    count = 0
    for p in prange(diag.size):
        on = act[p]
        la[p] = on
        lx[p] = wx[p]
        ly[p] = wy[p]
        d[p] = diag[p] if on else 0.0
        inv[p] = 1.0 / diag[p] if on else 0.0
        if on:
            count += 1
    return count


@njit(cache=True, parallel=PARALLEL)
def _coarsen(o, nx, oc, cny, cnx, diag, wx, wy, act, inv):
    """Write level (oc, cny, cnx), the Galerkin operator of level o's 2 x 2 aggregates.

    Coarse point (J, I) is fine rows 2J-1, 2J and columns 2I-1, 2I (fine indices reach
    the ring at most, whose weights are 0); ``inv`` as :func:`_load` writes it. Returns
    its number of active points.
    """
    for a in (diag, wx, wy, inv):
        _clear_ring(a, oc, cny, cnx)
    _clear_ring(act, oc, cny, cnx)
    count = 0
    for jc in prange(1, cny - 1):
        f = o + (2 * jc - 1) * nx
        for ic in range(1, cnx - 1):
            p = f + 2 * ic - 1
            q = oc + jc * cnx + ic
            d = diag[p] + diag[p + 1] + diag[p + nx] + diag[p + nx + 1]
            d -= 2.0 * (wx[p] + wx[p + nx] + wy[p] + wy[p + 1])
            diag[q] = d
            wx[q] = wx[p + 1] + wx[p + nx + 1]
            wy[q] = wy[p + nx] + wy[p + nx + 1]
            on = act[p] or act[p + 1] or act[p + nx] or act[p + nx + 1]
            act[q] = on
            inv[q] = 1.0 / d if on else 0.0
            if on:
                count += 1
    return count


@njit(cache=True)
def _cholesky(o, nx, diag, wx, wy, points):
    """Return the lower Cholesky factor of the operator on ``points`` (a small level)."""
    n = points.size
    where = np.full(diag.size, -1)
    for a in range(n):
        where[o + points[a]] = a
    m = np.zeros((n, n))
    for a in range(n):
        p = o + points[a]
        m[a, a] = diag[p]
        for q, w in ((p + 1, wx[p]), (p + nx, wy[p])):
            c = where[q]
            if c >= 0 and w != 0.0:
                m[a, c] -= w
                m[c, a] -= w
    for c in range(n):
        s = m[c, c]
        for k in range(c):
            s -= m[c, k] * m[c, k]
        m[c, c] = np.sqrt(s)
        for a in range(c + 1, n):
            s = m[a, c]
            for k in range(c):
                s -= m[a, k] * m[c, k]
            m[a, c] = s / m[c, c]
    return m


def _level_shapes(shape: tuple[int, int]) -> list[tuple[int, int]]:
    """Return the grids of the levels (each with its ring), down to 3 x 3."""
    shapes = [tuple(shape)]
    while shapes[-1][0] > 3 or shapes[-1][1] > 3:
        ny, nx = shapes[-1]
        shapes.append(((ny - 1) // 2 + 2, (nx - 1) // 2 + 2))
    return shapes


class Hierarchy:
    """The aggregation V-cycle of one operator, and CG preconditioned with it.

    Parameters
    ----------
    diag, wx, wy : numpy.ndarray
        The operator on the grid (ny, nx): the diagonal and the weights of the links to
        (j, i + 1) and (j + 1, i). Weights of links to inactive points and every value on
        the outer ring must be 0.
    act : numpy.ndarray
        Bool (ny, nx): the unknowns. ``diag`` must be positive on them, and each connected
        group of them must have a Dirichlet link (``diag`` above its links' sum) somewhere,
        so that ``A`` is positive definite.
    workspace : Workspace, optional
        Where the hierarchy's arrays live (a caller that builds one each step keeps one
        workspace); the hierarchy is valid until the workspace builds another.
    """

    def __init__(
        self, diag: np.ndarray, wx: np.ndarray, wy: np.ndarray, act: np.ndarray,
        workspace: Workspace | None = None,
    ) -> None:
        ws = Workspace() if workspace is None else workspace
        self._ws = ws
        shapes = _level_shapes(diag.shape)
        sizes = [ny * nx for ny, nx in shapes]
        offsets = np.concatenate([[0], np.cumsum(sizes)])
        total = int(offsets[-1])
        # Every value is written below (the coarse levels' rings by _coarsen) but those
        # of levels left unused: no array is cleared. Level 0 may be the caller's arrays
        # already (operator_arrays): copying them onto themselves costs little.
        self._diag, self._wx, self._wy, self._inv = (
            ws.empty(name, (total,)) for name in ("d", "wx", "wy", "inv"))
        self._act = ws.empty("act", (total,), np.bool_)
        count = _load(diag.ravel(), wx.ravel(), wy.ravel(), act.ravel(),
                      self._diag, self._wx, self._wy, self._act, self._inv)
        levels = 1
        while count > COARSEST and levels < len(shapes):
            (_, nx), (cny, cnx) = shapes[levels - 1], shapes[levels]
            count = _coarsen(
                offsets[levels - 1],
                nx,
                offsets[levels],
                cny,
                cnx,
                self._diag,
                self._wx,
                self._wy,
                self._act,
                self._inv,
            )
            levels += 1
        self.shape = diag.shape
        self.levels = levels
        self._meta = np.array([(offsets[k], *shapes[k]) for k in range(levels)], dtype=np.int64)
        o, (_, nx) = offsets[levels - 1], shapes[levels - 1]
        self._points = np.flatnonzero(self._act[o : o + sizes[levels - 1]])
        self._chol = _cholesky(o, nx, self._diag, self._wx, self._wy, self._points)
        # x is cleared level by level in each cycle, and b is read inside the rings only;
        # the restriction reads r's rings.
        self._x, self._b, self._r = (ws.empty(name, (total,)) for name in ("x", "b", "r"))
        for k in range(levels):
            _clear_ring(self._r, *self._meta[k])

    @staticmethod
    def operator_arrays(
        shape: tuple[int, int], workspace: Workspace
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``diag, wx, wy`` arrays of ``shape`` that are the hierarchy's own level 0.

        An operator assembled into them and given to a hierarchy built with the same
        ``workspace`` is not copied (three arrays fewer through the caches each step).
        """
        total = sum(ny * nx for ny, nx in _level_shapes(shape))
        n = shape[0] * shape[1]
        return tuple(  # type: ignore[return-value]
            workspace.empty(name, (total,))[:n].reshape(shape) for name in ("d", "wx", "wy"))

    def solve(
        self, rhs: np.ndarray, guess: np.ndarray, rtol: float, maxiter: int
    ) -> tuple[np.ndarray, int]:
        """Solve ``A p = rhs`` by preconditioned CG from ``guess``.

        Parameters
        ----------
        rhs, guess : numpy.ndarray
            Right-hand side and first guess on the grid (0 off the active points).
        rtol : float
            Stop when the error's energy, estimated as ``r . M r`` with ``M`` the V-cycle
            (``r`` the residual), is at most ``rtol**2`` times the solution's, ``p . rhs``.
            The residual's own norm would not do: the ghost-fluid coefficients at the
            free front (up to 100 times the others) make a guess that is 3 % off in
            energy (the last step's pressure) have a residual several times ``rhs``.
        maxiter : int
            Most iterations.

        Returns
        -------
        p : numpy.ndarray
            The solution on the grid (a new array).
        iterations : int
            CG iterations taken; negative (``-maxiter``) when it did not converge.
        """
        ny, nx = self.shape
        n = ny * nx
        op = (self._diag, self._wx, self._wy)
        sol = np.array(guess, dtype=float).ravel()
        rhs = np.ascontiguousarray(rhs, dtype=float).ravel()
        if not rhs.any():  # the energy test below needs a solution with some energy
            return np.zeros(self.shape), 0
        res, ad, d = (self._ws.empty(name, (n,)) for name in ("res", "ad", "dir"))
        _clear_ring(res, 0, ny, nx)  # A x and the residual are written inside it only
        _clear_ring(ad, 0, ny, nx)
        _residual_par(0, ny, nx, sol, rhs, *op, res)
        tol2 = rtol * rtol
        z = self._cycle(res)
        rz = _dot(res, z, n)
        if rz <= tol2 * abs(_dot(sol, rhs, n)):
            return sol.reshape(self.shape), 0
        d[...] = z
        for k in range(1, maxiter + 1):
            alpha = rz / _apply_dot(ny, nx, d, *op, ad)
            energy = _update(sol, res, d, ad, alpha, rhs, n)
            z = self._cycle(res)
            rz, rz_old = _dot(res, z, n), rz
            if rz <= tol2 * abs(energy):
                return sol.reshape(self.shape), k
            _direction(d, z, rz / rz_old, n)
        return sol.reshape(self.shape), -maxiter

    def _cycle(self, r: np.ndarray) -> np.ndarray:
        """Return one V-cycle from a zero guess applied to ``r`` (flat), a view."""
        n = r.size
        _vcycle(
            self._meta,
            self._diag,
            self._inv,
            self._wx,
            self._wy,
            self._x,
            np.ascontiguousarray(r, dtype=float),
            self._b,
            self._r,
            self._chol,
            self._points,
            OVERCORRECT,
        )
        return self._x[:n]

    def precondition(self, r: np.ndarray) -> np.ndarray:
        """Return one V-cycle from a zero guess applied to ``r`` (a new array)."""
        return self._cycle(np.ravel(r)).reshape(self.shape).copy()

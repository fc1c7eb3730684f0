"""Congestion: the drift of a mat pressed against land, projected so it cannot enter the land.

A patch (a 4-connected component of covered water points, ``phi <= 0``) that touches land
(one of its points has a solid 4-neighbour) is a *mat*: it cannot be pushed into the shore.
Following the crowd-motion congestion model (Maury, Roudneff-Chupin & Santambrogio 2010)
its velocity is the drift minus a pressure gradient,

    u = U - grad p,    p >= 0,

with, on the mat's points, ``Laplace(p) = 0``; ``p = 0`` on the free front (sub-cell,
ghost fluid, Gibou et al. 2002: a link from mat point a to uncovered water point b crosses
the front at ``theta = phi_a / (phi_a - phi_b)`` of its length and has coefficient
``1 / (max(theta, 1e-2) h**2)`` towards the value 0); ``dp/dn_out = U . n_out`` on each
face between a mat point and a land point (finite volume: the face adds ``U . n_out / h``
to the right-hand side), so no drift goes through the shore; zero flux at the grid's edges.
``p >= 0`` is kept by a primal active set: the points where ``p < 0`` are set free
(``p = 0``, a Dirichlet value for their neighbours) and the rest is solved again, until
no value is negative (at most ``max_rounds`` solves). A freed point exerts no push on the
land (its land faces carry no pressure gradient), so a mat drifted offshore keeps ``U``.

The linear system is the SPD matrix of ``-Laplace`` on the unknown points, assembled with
NumPy in a five-slot row layout (canonical CSR, no COO sort); it is solved by
``scipy.sparse.linalg.spsolve`` below ``direct_below`` unknowns and otherwise by CG
preconditioned with a pyamg Ruge-Stuben hierarchy (``rtol = 1e-6``). The
hierarchy is cached in :class:`Congestion`: a later call whose unknown set differs only a
little (the mat moved a fraction of a cell, the active set freed some points) reuses it as
the preconditioner, mapped point by point through the grid and rescaled by the change of
the diagonal (points it does not know get a Jacobi step), with the previous pressure as
the first guess; it is rebuilt when the sets differ by more than ``rebuild_fraction`` or
CG needed many more iterations than when it was built.

All the work is on the bounding box of the covered water points (plus ``extend + 1``
cells); the only whole-grid passes are the ``phi <= 0`` test and the output copies.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pyamg
import scipy.sparse as sp
from scipy import ndimage
from scipy.sparse.linalg import spsolve

from ._errors import SolverError

__all__ = ["Congestion", "CongestionStats", "covered_window", "mat_mask", "touching_land"]

_THETA_MIN = 1e-2
# Neighbour kinds, per link from a mat point.
_OUT, _MAT, _WATER, _LAND = 0, 1, 2, 3


@dataclass(frozen=True)
class CongestionStats:
    """What one :meth:`Congestion.project` call did.

    Attributes
    ----------
    mat_points : int
        Covered water points in patches that touch land.
    unknowns : int
        Points left with ``p > 0`` after the active set (the last system's size).
    rounds : int
        Linear solves of the active set (0 when there was nothing to solve).
    iterations : int
        CG iterations over all rounds (0 for direct or trivial solves).
    max_p : float
        Largest pressure, m**2/s (0 when no point pushes on land).
    amg_setups : int
        pyamg hierarchies built in this call (0 when the cached one was reused).
    setup_s : float
        Seconds to find the mat and assemble the systems, AMG setup excluded.
    amg_s : float
        Seconds building AMG hierarchies.
    solve_s : float
        Seconds in the linear solves (CG or direct).
    """

    mat_points: int = 0
    unknowns: int = 0
    rounds: int = 0
    iterations: int = 0
    max_p: float = 0.0
    amg_setups: int = 0
    setup_s: float = 0.0
    amg_s: float = 0.0
    solve_s: float = 0.0


def _check(
    phi: object, solid: object, ux: object, uy: object, dx: object, dy: object, extend: object
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float, float, int]:
    phi = np.asarray(phi, dtype=float)
    if phi.ndim != 2 or 0 in phi.shape:
        raise SolverError(f"phi must be a non-empty 2-D array (ny, nx), got shape {phi.shape}")
    arrays = []
    for name, value, dtype in (("solid", solid, bool), ("ux", ux, float), ("uy", uy, float)):
        arr = np.asarray(value, dtype=dtype)
        if arr.shape != phi.shape:
            raise SolverError(
                f"{name} must have phi's shape {phi.shape}, got {arr.shape}"
                + ("; broadcast a uniform drift to full arrays" if name != "solid" else "")
            )
        arrays.append(arr)
    steps = []
    for name, value in (("dx", dx), ("dy", dy)):
        try:
            h = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise SolverError(
                f"{name} must be a positive number of metres, got {value!r}"
            ) from None
        if not (np.isfinite(h) and h > 0.0):
            raise SolverError(f"{name} must be a positive number of metres, got {value!r}")
        steps.append(h)
    if isinstance(extend, bool) or not isinstance(extend, int | np.integer) or extend < 0:
        raise SolverError(f"extend must be a non-negative int (cells), got {extend!r}")
    return phi, arrays[0], arrays[1], arrays[2], steps[0], steps[1], int(extend)


def covered_window(covered: np.ndarray, pad: int) -> tuple[slice, slice] | None:
    """Return the rows and columns holding ``covered`` points, widened by ``pad``.

    None when nothing is covered.
    """
    rows = np.flatnonzero(covered.any(axis=1))
    if rows.size == 0:
        return None
    cols = np.flatnonzero(covered[rows[0]: rows[-1] + 1].any(axis=0))
    ny, nx = covered.shape
    return (slice(max(rows[0] - pad, 0), min(rows[-1] + pad + 1, ny)),
            slice(max(cols[0] - pad, 0), min(cols[-1] + pad + 1, nx)))


def touching_land(labels: np.ndarray, count: int, solid: np.ndarray) -> np.ndarray:
    """Return, per label 0..count, whether that patch has a point with a land 4-neighbour.

    Those patches are the mats. Label 0 (no patch) is False; beyond the arrays' edge
    there is no land.
    """
    near = np.zeros_like(solid)
    near[:, :-1] |= solid[:, 1:]
    near[:, 1:] |= solid[:, :-1]
    near[:-1] |= solid[1:]
    near[1:] |= solid[:-1]
    out = np.zeros(count + 1, dtype=bool)
    out[labels[near & (labels > 0)]] = True
    out[0] = False
    return out


class _Box:
    """The covered points' bounding box (padded), its patches and its mat."""

    def __init__(self, phi: np.ndarray, solid: np.ndarray, pad: int) -> None:
        covered = phi <= 0.0
        covered &= ~solid
        window = covered_window(covered, pad)
        self.empty = window is None
        if window is None:
            return
        (self.j0, self.j1), (self.i0, self.i1) = ((s.start, s.stop) for s in window)
        # One ring more, outside everything: a link to it is a zero-flux grid edge.
        cov = np.pad(covered[window], 1)
        sol = np.pad(solid[window], 1)
        self.shape = cov.shape
        self.width = cov.shape[1]
        out = np.ones(cov.shape, dtype=bool)
        out[1:-1, 1:-1] = False
        self.cov, self.sol = cov, sol
        self.water = ~(cov | sol | out)
        labels, count = ndimage.label(cov)
        self.mat = touching_land(labels, count, sol)[labels]
        self.labels = labels
        self.count = count

    def window(self) -> tuple[slice, slice]:
        return slice(self.j0, self.j1), slice(self.i0, self.i1)


def mat_mask(phi: np.ndarray, solid: np.ndarray) -> np.ndarray:
    """Return the mat points: covered water points of patches that touch land.

    Parameters
    ----------
    phi : numpy.ndarray
        Level set (ny, nx); the patches are ``phi <= 0`` on water.
    solid : numpy.ndarray
        Land mask (ny, nx), True on land.

    Returns
    -------
    numpy.ndarray
        Bool (ny, nx): True on the points of every 4-connected patch that has a point
        with a land 4-neighbour.

    Raises
    ------
    SolverError
        A ValueError when the shapes disagree.
    """
    zeros = np.zeros(np.shape(phi))
    phi, solid, *_ = _check(phi, solid, zeros, zeros, 1.0, 1.0, 0)
    result = np.zeros(phi.shape, dtype=bool)
    box = _Box(phi, solid, 1)
    if not box.empty:
        result[box.window()] = box.mat[1:-1, 1:-1]
    return result


class Congestion:
    """The congestion projection, with a cache kept between calls.

    Parameters
    ----------
    rtol : float
        Relative residual of the iterative solves.
    direct_below : int
        Systems with fewer unknowns are solved directly (``spsolve``).
    max_rounds : int
        Most solves of the active set per call.
    rebuild_fraction : float
        The cached AMG hierarchy is rebuilt when the unknown set differs from the one it
        was built on by more than this fraction of its points.

    Notes
    -----
    Keep one instance per simulation and call :meth:`project` each step: the AMG
    hierarchy and the last pressure carry over. :attr:`pressure` is the last pressure.
    """

    def __init__(
        self,
        rtol: float = 1e-6,
        direct_below: int = 2000,
        max_rounds: int = 10,
        rebuild_fraction: float = 0.05,
    ) -> None:
        self.rtol = float(rtol)
        self.direct_below = int(direct_below)
        self.max_rounds = int(max_rounds)
        self.rebuild_fraction = float(rebuild_fraction)
        self._key: tuple | None = None
        self._ml_cols: np.ndarray | None = None  # global flat indices of the hierarchy
        self._ml_prec = None
        self._ml_diag: np.ndarray | None = None
        self._ml_iters = 0
        self._stale = False
        self._last_cols: np.ndarray | None = None  # the last solution's points...
        self._last_p: np.ndarray | None = None  # ...and values
        self._pressure: tuple[tuple[int, int], tuple[slice, slice], np.ndarray] | None = None

    @property
    def pressure(self) -> np.ndarray | None:
        """The last call's pressure p (ny, nx), m**2/s: 0 off the mat; None before a call."""
        if self._pressure is None:
            return None
        shape, window, values = self._pressure
        full = np.zeros(shape)
        full[window] = values
        return full

    def project(
        self,
        phi: np.ndarray,
        solid: np.ndarray,
        ux: np.ndarray,
        uy: np.ndarray,
        dx: float,
        dy: float,
        extend: int = 3,
    ) -> tuple[np.ndarray, np.ndarray, CongestionStats]:
        """Return the drift corrected for congestion against land.

        Parameters
        ----------
        phi : numpy.ndarray
            Level set (ny, nx), indexed [j, i]; the patches are ``phi <= 0`` on water.
        solid : numpy.ndarray
            Land mask (ny, nx), True on land.
        ux, uy : numpy.ndarray
            The drift U (ny, nx), m/s (broadcast a uniform drift to full arrays).
        dx, dy : float
            Grid spacing along x (i) and y (j), metres.
        extend : int
            Cells into uncovered water over which ``grad p`` is extended (layered averages
            of known 4-neighbours), so the free front moves with the mat.

        Returns
        -------
        ux_new, uy_new : numpy.ndarray
            New arrays: ``U - grad p`` on the mat and in its extension, ``U`` unchanged
            elsewhere (bit for bit). ``grad p`` at a point is the mean of its two face
            gradients per axis: ``(p_b - p_a) / h`` to a mat point, ``(0 - p_a) /
            (theta h)`` across the free front, ``U`` on a land face of a point with
            ``p > 0`` (the Neumann ghost), 0 on a land face of a freed point and at the
            grid's edge. A mat with no free-front link at all (a whole basin covered) has
            no unique pressure: it gets ``u = 0`` (and ``p = 0`` in :attr:`pressure`).
        stats : CongestionStats
            Sizes, rounds, iterations, the largest pressure and timings.

        Raises
        ------
        SolverError
            A ValueError naming the argument when a shape, spacing or ``extend`` is bad,
            or when phi is not finite next to a patch.
        """
        t_start = time.perf_counter()
        phi, solid, ux, uy, dx, dy, extend = _check(phi, solid, ux, uy, dx, dy, extend)
        ux_new = ux.copy()
        uy_new = uy.copy()
        box = _Box(phi, solid, extend + 1)
        if box.empty or not box.mat.any():
            self._pressure = (phi.shape, (slice(0, 0), slice(0, 0)), np.zeros((0, 0)))
            return ux_new, uy_new, CongestionStats()
        window = box.window()
        W = box.width
        phib = np.pad(phi[window], 1, constant_values=1.0).ravel()
        uxb = np.pad(ux[window], 1).ravel()
        uyb = np.pad(uy[window], 1).ravel()
        midx = np.flatnonzero(box.mat)
        m = midx.size
        mloc = np.full(box.shape[0] * W, -1, dtype=np.int64)
        mloc[midx] = np.arange(m)
        water = box.water.ravel()
        sol = box.sol.ravel()
        phia = phib[midx]
        if not np.isfinite(phia).all():
            raise SolverError("phi must be finite on and next to the patches")

        # Per direction: slot in the row, flat offset, sign, spacing, drift component.
        dirs = ((0, -W, -1.0, dy, uyb), (1, -1, -1.0, dx, uxb),
                (3, 1, 1.0, dx, uxb), (4, W, 1.0, dy, uyb))
        links = []
        front = np.zeros(m, dtype=bool)
        for slot, off, sign, h, comp in dirs:
            nb = midx + off
            kind = np.zeros(m, dtype=np.int8)
            kind[mloc[nb] >= 0] = _MAT
            is_w = water[nb]
            kind[is_w] = _WATER
            kind[sol[nb]] = _LAND
            inv_theta = np.zeros(m)
            pb = phib[nb[is_w]]
            if not np.isfinite(pb).all():
                raise SolverError("phi must be finite on and next to the patches")
            pa = phia[is_w]
            inv_theta[is_w] = 1.0 / np.maximum(pa / (pa - pb), _THETA_MIN)
            neumann = np.where(kind == _LAND, sign * comp[midx] / h, 0.0)
            front |= is_w
            links.append((slot, sign, h, kind, mloc[nb], inv_theta, neumann, comp[midx]))

        # Mats with no free-front link: singular, u = 0 there.
        lab = box.labels.ravel()[midx]
        has_front = np.zeros(box.count + 1, dtype=bool)
        has_front[lab[front]] = True
        singular = ~has_front[lab]
        # Global flat index of each mat point (for the cache's point-by-point mapping).
        ny, nx = phi.shape
        jj, ii = np.divmod(midx, W)
        gcols = (jj - 1 + box.j0) * nx + (ii - 1 + box.i0)
        key = (phi.shape, dx, dy)
        if key != self._key:
            self._key = key
            self._ml_cols = self._ml_prec = self._last_cols = self._last_p = None
            self._stale = False

        act = ~singular
        pm = np.zeros(m)
        rounds = iters = setups = 0
        t_setup = time.perf_counter() - t_start
        t_amg = t_solve = 0.0
        while act.any() and rounds < self.max_rounds:
            t0 = time.perf_counter()
            A, rhs = _assemble(act, links)
            t_setup += time.perf_counter() - t0
            rounds += 1
            sel = np.flatnonzero(act)
            if not rhs.any():
                p = np.zeros(sel.size)
            elif sel.size < self.direct_below:
                t0 = time.perf_counter()
                p = spsolve(A.tocsc(), rhs)
                t_solve += time.perf_counter() - t0
            else:
                p, n_it, built, dt_amg, dt_solve = self._solve_amg(A, rhs, gcols[sel])
                iters += n_it
                setups += built
                t_amg += dt_amg
                t_solve += dt_solve
            pm[:] = 0.0
            pm[sel] = p
            negative = p < 0.0
            if not negative.any():
                break
            act[sel[negative]] = False
            pm[sel[negative]] = 0.0

        # grad p on the mat: mean of the two face gradients per axis.
        gx = np.zeros(m)
        gy = np.zeros(m)
        for slot, sign, h, kind, nbm, inv_theta, _neumann, comp in links:
            face = np.zeros(m)
            k = kind == _MAT
            face[k] = sign * (pm[nbm[k]] - pm[k]) / h
            k = kind == _WATER
            face[k] = -sign * pm[k] * inv_theta[k] / h
            k = (kind == _LAND) & act
            face[k] = comp[k]
            if slot in (1, 3):
                gx += 0.5 * face
            else:
                gy += 0.5 * face
        gx[singular] = uxb[midx[singular]]
        gy[singular] = uyb[midx[singular]]
        pm[~act] = 0.0

        # Extension into uncovered water, on the mat's own bounding box.
        jm0, jm1 = max(jj.min() - extend, 1), min(jj.max() + extend + 1, box.shape[0] - 1)
        im0, im1 = max(ii.min() - extend, 1), min(ii.max() + extend + 1, W - 1)
        sub = (slice(jm0 - 1, jm1 + 1), slice(im0 - 1, im1 + 1))
        shape2 = box.shape
        gx2 = np.zeros(shape2)
        gy2 = np.zeros(shape2)
        known = np.zeros(shape2, dtype=bool)
        gx2.ravel()[midx] = gx
        gy2.ravel()[midx] = gy
        known.ravel()[midx] = True
        _extend(gx2[sub], gy2[sub], known[sub], box.water[sub], extend)

        inner = (slice(1, -1), slice(1, -1))
        kn = known[inner]
        view = ux_new[window]
        view[kn] -= gx2[inner][kn]
        view = uy_new[window]
        view[kn] -= gy2[inner][kn]
        p2 = np.zeros(shape2)
        p2.ravel()[midx] = pm
        self._pressure = (phi.shape, window, p2[inner])
        stats = CongestionStats(
            mat_points=m,
            unknowns=int(act.sum()),
            rounds=rounds,
            iterations=iters,
            max_p=float(pm.max(initial=0.0)),
            amg_setups=setups,
            setup_s=t_setup,
            amg_s=t_amg,
            solve_s=t_solve,
        )
        return ux_new, uy_new, stats

    def _solve_amg(
        self, A: sp.csr_matrix, rhs: np.ndarray, cols: np.ndarray
    ) -> tuple[np.ndarray, int, int, float, float]:
        """Solve ``A p = rhs`` by AMG-preconditioned CG, reusing the cached hierarchy."""
        n = cols.size
        diag = A.diagonal()
        built = 0
        t_amg = 0.0
        prec = None
        if self._ml_cols is not None and not self._stale:
            old = self._ml_cols
            pos = np.minimum(np.searchsorted(old, cols), old.size - 1)
            found = old[pos] == cols
            n_found = int(found.sum())
            mismatch = (n - n_found) + (old.size - n_found)
            if mismatch <= self.rebuild_fraction * max(n, old.size):
                prec = _mapped(self._ml_prec, old.size, found, pos[found],
                               self._ml_diag, diag)
        if prec is None:
            t0 = time.perf_counter()
            prec = self._build(A, cols, diag)
            t_amg = time.perf_counter() - t0
            built = 1
        x0 = np.zeros(n)
        if self._last_cols is not None and self._last_cols.size:
            last = self._last_cols
            lpos = np.minimum(np.searchsorted(last, cols), last.size - 1)
            hit = last[lpos] == cols
            x0[hit] = self._last_p[lpos[hit]]
        t0 = time.perf_counter()
        p, count = _pcg(A, rhs, x0, prec, self.rtol, 200)
        if count < 0:  # the cached hierarchy did not fit this system: build one, go on
            t1 = time.perf_counter()
            prec = self._build(A, cols, diag)
            retry = time.perf_counter() - t1
            t_amg += retry
            built += 1
            p, more = _pcg(A, rhs, p, prec, self.rtol, 500)
            count = -count + abs(more)
            t0 += retry
        t_solve = time.perf_counter() - t0
        if built:
            self._ml_iters = count
        elif count > max(2 * self._ml_iters, self._ml_iters + 6):
            self._stale = True
        self._last_cols = cols.copy()
        self._last_p = p.copy()
        return p, count, built, t_amg, t_solve

    def _build(self, A: sp.csr_matrix, cols: np.ndarray, diag: np.ndarray):
        """Build and cache a Ruge-Stuben hierarchy for ``A``; return its V-cycle."""
        ml = pyamg.ruge_stuben_solver(
            A,
            max_coarse=500,
            coarse_solver="splu",  # the default pinv is a dense SVD of the coarse level
            presmoother=("gauss_seidel", {"sweep": "forward"}),
            postsmoother=("gauss_seidel", {"sweep": "backward"}),
        )
        self._ml_prec = _vcycle(ml)
        self._ml_cols = cols.copy()
        self._ml_diag = diag.copy()
        self._stale = False
        return self._ml_prec


def _vcycle(ml: pyamg.multilevel.MultilevelSolver):
    """Return one V-cycle of ``ml`` from a zero guess, as a function (symmetric, SPD)."""
    levels = ml.levels

    def apply(r: np.ndarray) -> np.ndarray:
        rs = [r]
        xs = []
        for level in levels[:-1]:
            x = np.zeros_like(rs[-1])
            level.presmoother(level.A, x, rs[-1])
            xs.append(x)
            rs.append(level.R @ (rs[-1] - level.A @ x))
        xc = ml.coarse_solver(levels[-1].A, rs[-1])
        for k in range(len(levels) - 2, -1, -1):
            x = xs[k]
            x += levels[k].P @ xc
            levels[k].postsmoother(levels[k].A, x, rs[k])
            xc = x
        return xc

    return apply


def _pcg(A: sp.csr_matrix, b: np.ndarray, x: np.ndarray, prec, rtol: float, maxiter: int):
    """Preconditioned CG from ``x``; return (x, iterations), iterations < 0 if not converged."""
    r = b - A @ x
    tol = rtol * np.linalg.norm(b)
    if np.linalg.norm(r) <= tol:
        return x, 0
    z = prec(r)
    d = z.copy()
    rz = r @ z
    for k in range(1, maxiter + 1):
        Ad = A @ d
        alpha = rz / (d @ Ad)
        x += alpha * d
        r -= alpha * Ad
        if np.linalg.norm(r) <= tol:
            return x, k
        z = prec(r)
        rz, rz_old = r @ z, rz
        d *= rz / rz_old
        d += z
    return x, -maxiter


def _assemble(act: np.ndarray, links: list) -> tuple[sp.csr_matrix, np.ndarray]:
    """Assemble the matrix of -Laplace on the active mat points and its right-hand side."""
    sel = np.flatnonzero(act)
    n = sel.size
    num = np.cumsum(act) - 1
    data = np.zeros((n, 5))
    cols = np.zeros((n, 5), dtype=np.int32)
    valid = np.zeros((n, 5), dtype=bool)
    diag = np.zeros(n)
    rhs = np.zeros(n)
    for slot, _sign, h, kind, nbm, inv_theta, neumann, _comp in links:
        k = kind[sel]
        inv_h2 = 1.0 / (h * h)
        is_mat = k == _MAT
        nbs = nbm[sel]
        linked = np.zeros(n, dtype=bool)
        linked[is_mat] = act[nbs[is_mat]]
        valid[:, slot] = linked
        cols[linked, slot] = num[nbs[linked]]
        data[linked, slot] = -inv_h2
        diag += np.where(is_mat, inv_h2, 0.0)
        diag += inv_theta[sel] * inv_h2
        rhs += neumann[sel]
    data[:, 2] = diag
    cols[:, 2] = np.arange(n)
    valid[:, 2] = True
    indptr = np.zeros(n + 1, dtype=np.int32)
    np.cumsum(valid.sum(axis=1), out=indptr[1:])
    A = sp.csr_matrix((data[valid], cols[valid], indptr), shape=(n, n))
    A.has_sorted_indices = True
    return A, rhs


def _mapped(prec, n_old: int, found: np.ndarray, pos: np.ndarray, diag_old: np.ndarray,
            diag: np.ndarray):
    """Move a cached preconditioner onto a new unknown set.

    It is ``S B S`` on the points the cached hierarchy ``B`` knows, with ``S`` the diagonal
    scaling ``sqrt(d_old / d_new)`` (the front's ghost-fluid coefficients move with the
    front), and Jacobi on the other points: symmetric positive definite, so CG may use it.
    """
    scale = np.sqrt(diag_old[pos] / diag[found])
    inv_d = 1.0 / diag

    def apply(r: np.ndarray) -> np.ndarray:
        r_old = np.zeros(n_old)
        r_old[pos] = r[found] * scale
        z = r * inv_d
        z[found] = prec(r_old)[pos] * scale
        return z

    return apply


def _extend(
    gx: np.ndarray, gy: np.ndarray, known: np.ndarray, water: np.ndarray, layers: int
) -> None:
    """Extend gx, gy from the known points into water by ``layers`` layered averages.

    The arrays are views with a ring of points that is never known or water.
    """
    inner = (slice(1, -1), slice(1, -1))
    shifts = ((slice(1, -1), slice(2, None)), (slice(1, -1), slice(None, -2)),
              (slice(2, None), slice(1, -1)), (slice(None, -2), slice(1, -1)))
    for _ in range(layers):
        k = known.astype(float)
        count = sum(k[s] for s in shifts)
        new = (count > 0) & water[inner] & ~known[inner]
        if not new.any():
            break
        c = count[new]
        for g in (gx, gy):
            gk = g * k
            total = sum(gk[s] for s in shifts)
            g[inner][new] = total[new] / c
        known[inner] |= new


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
no value is negative (at most ``max_rounds`` solves); values negative by less than the
solve's own tolerance (``rtol`` of the largest pressure: a few points by the free front)
are freed without solving again, which would change their neighbours by less. A freed
point exerts no push on the land (its land faces carry no pressure gradient), so a mat
drifted offshore keeps ``U``.

The linear system is the SPD operator of ``-Laplace`` on the unknown points, assembled
on the box's grid as a five-point stencil and solved by CG preconditioned with an
aggregation multigrid V-cycle built for it (:mod:`solver._multigrid`), from the last
call's pressure as the first guess: a mat moves a fraction of a cell a step, so its
pressure changes little and one iteration suffices. The tolerance (:data:`RTOL`) is set
by the discrete pressure's own jitter: as the free front crosses grid points its
ghost-fluid coefficients jump, and the exact discrete pressures of two consecutive steps
of a held mat differ by about 4 % in energy where the front moved a quarter of a cell,
some thirty times what the continuous pressure moves. An algebraic error a quarter of
that leaves the areas where a tolerance of 1e-3 puts them, to within their own scatter
(docs/model.md), for one CG iteration a step instead of three.

All the work is on the bounding box of the covered water points (plus ``extend + 1``
cells), found within the rows and columns the caller says hold them (a simulation's
band); :meth:`Congestion.correction` returns the pressure gradient on that box only.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import cv2
import numpy as np
from numba import njit, prange

from ._errors import SolverError
from ._kernels import PARALLEL
from ._multigrid import Hierarchy
from ._pressure import (
    MAT,
    assemble,
    classify,
    extend_into_water,
    free_negative,
    gradient,
    on_unknowns,
)
from ._workspace import Workspace

__all__ = [
    "Congestion", "CongestionStats", "covered_window", "label_patches", "mat_mask", "part_of"
]

#: The pressure's tolerance: the error's energy at most RTOL**2 of the solution's.
RTOL = 1e-2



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
        CG iterations over all rounds (0 for trivial solves).
    max_p : float
        Largest pressure, m**2/s (0 when no point pushes on land).
    setup_s : float
        Seconds to find the mat and assemble the systems.
    solve_s : float
        Seconds in the linear solves (multigrid hierarchies and CG).
    """

    mat_points: int = 0
    unknowns: int = 0
    rounds: int = 0
    iterations: int = 0
    max_p: float = 0.0
    setup_s: float = 0.0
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


def part_of(within: tuple[slice, slice] | None, shape: tuple[int, int]) -> tuple[slice, slice]:
    """Return ``within`` (rows, columns) with plain bounds; the whole grid when None."""
    if within is None:
        return slice(0, shape[0]), slice(0, shape[1])
    return (slice(*within[0].indices(shape[0])[:2]), slice(*within[1].indices(shape[1])[:2]))


def covered_window(
    phi: np.ndarray, solid: np.ndarray, pad: int, within: tuple[slice, slice] | None = None
) -> tuple[slice, slice] | None:
    """Return the rows and columns holding covered water points, widened by ``pad``.

    Covered water is ``phi <= 0`` off ``solid``; only the part ``within`` (rows,
    columns; default the whole grid) is searched. The window is clipped to the grid;
    None when nothing is covered.
    """
    rows, cols = part_of(within, phi.shape)
    j0, j1, i0, i1 = _covered_bounds(phi, solid, rows.start, rows.stop, cols.start, cols.stop)
    if j0 > j1:
        return None
    ny, nx = phi.shape
    return (slice(max(j0 - pad, 0), min(j1 + pad + 1, ny)),
            slice(max(i0 - pad, 0), min(i1 + pad + 1, nx)))


@njit(cache=True, parallel=PARALLEL)
def _covered_bounds(phi, solid, r0, r1, c0, c1):
    """First and last row and column of covered water in rows r0:r1, columns c0:c1."""
    j0, j1, i0, i1 = r1, r0 - 1, c1, c0 - 1
    for j in prange(r0, r1):
        pr, sr = phi[j], solid[j]
        first, last = c1, c0 - 1
        for i in range(c0, c1):
            if pr[i] <= 0.0 and not sr[i]:
                first = i
                break
        if first < c1:
            for i in range(c1 - 1, first - 1, -1):
                if pr[i] <= 0.0 and not sr[i]:
                    last = i
                    break
            j0 = min(j0, j)
            j1 = max(j1, j)
            i0 = min(i0, first)
            i1 = max(i1, last)
    return j0, j1, i0, i1


def label_patches(covered: np.ndarray, out: np.ndarray | None = None) -> tuple[np.ndarray, int]:
    """Return the 4-connected patches of ``covered`` (int32 labels 1..n, 0 off them) and n.

    OpenCV's connected components (four times as fast as scipy.ndimage.label on a mat's
    box, and a step labels twice); ``out`` is an int32 array of ``covered``'s shape to
    write into.
    """
    image = np.ascontiguousarray(covered, dtype=np.bool_).view(np.uint8)
    if out is None:
        out = np.empty(image.shape, dtype=np.int32)
    count, labels = cv2.connectedComponents(image, out, 4, cv2.CV_32S)
    return labels, int(count) - 1


class _Box:
    """The covered points' bounding box (padded, and a ring more), its points' kinds.

    ``kind`` and ``act`` are :func:`solver._pressure.classify`'s; ``phi`` is phi on the
    box (1 on the ring). The arrays are ``workspace``'s.
    """

    def __init__(
        self, phi: np.ndarray, solid: np.ndarray, pad: int,
        within: tuple[slice, slice] | None = None, workspace: Workspace | None = None,
    ) -> None:
        ws = Workspace() if workspace is None else workspace
        window = covered_window(phi, solid, pad, within)
        self.mats = self.unknowns = 0
        if window is None:
            return
        self.window = window
        ny, nx = phi[window].shape
        self.shape = (ny + 2, nx + 2)
        # One ring more, outside everything: a link to it is a zero-flux grid edge.
        self.phi = _framed(ws.empty("phi", self.shape), phi[window], 1.0)
        sol = _framed(ws.empty("solid", self.shape, np.bool_), solid[window], False)
        cov = ws.empty("covered", self.shape, np.bool_)
        np.less_equal(self.phi, 0.0, out=cov)
        np.greater(cov, sol, out=cov)  # and not land
        labels, count = label_patches(cov, ws.empty("labels", self.shape, np.int32))
        self.kind = ws.empty("kind", self.shape, np.int8)
        self.act = ws.empty("act", self.shape, np.bool_)
        self.mats, self.unknowns, self.finite = classify(cov, sol, labels, count, self.phi,
                                                         self.kind, self.act)


def _framed(out: np.ndarray, inner: np.ndarray, ring: object) -> np.ndarray:
    """Write ``inner`` inside ``out`` and ``ring`` on its outer ring; return ``out``."""
    out[0] = out[-1] = ring
    out[:, 0] = out[:, -1] = ring
    out[1:-1, 1:-1] = inner
    return out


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
    if box.mats:
        result[box.window] = box.kind[1:-1, 1:-1] == MAT
    return result


class Congestion:
    """The congestion projection, with a cache kept between calls.

    Parameters
    ----------
    rtol : float
        CG stops when the error's energy (estimated through the V-cycle) is at most
        ``rtol**2`` of the solution's (:meth:`solver._multigrid.Hierarchy.solve`).
    max_rounds : int
        Most solves of the active set per call.
    max_iterations : int
        Most CG iterations of one solve (a solve that needs more is an error).

    Notes
    -----
    Keep one instance per simulation and call :meth:`project` each step: the last
    pressure is the next call's first guess. :attr:`pressure` is the last pressure.
    """

    def __init__(self, rtol: float = RTOL, max_rounds: int = 10,
                 max_iterations: int = 200) -> None:
        self.rtol = float(rtol)
        self.max_rounds = int(max_rounds)
        self.max_iterations = int(max_iterations)
        self._key: tuple | None = None
        # Scratch of the box and of the multigrid hierarchy, kept between calls.
        self._workspace, self._levels = Workspace(), Workspace()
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
        within: tuple[slice, slice] | None = None,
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
        within : (slice, slice), optional
            Rows and columns that hold every covered point, so that only they are
            searched for patches (a simulation's band widened to the covered points on
            the grid's open edges: ``solver._simulation._tiles_window``).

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
        window, gx, gy, stats = self.correction(phi, solid, ux, uy, dx, dy, extend, within)
        ux_new = np.array(ux, dtype=float)
        uy_new = np.array(uy, dtype=float)
        if window is not None:
            ux_new[window] -= gx
            uy_new[window] -= gy
        return ux_new, uy_new, stats

    def correction(
        self,
        phi: np.ndarray,
        solid: np.ndarray,
        ux: np.ndarray,
        uy: np.ndarray,
        dx: float,
        dy: float,
        extend: int = 3,
        within: tuple[slice, slice] | None = None,
    ) -> tuple[tuple[slice, slice] | None, np.ndarray, np.ndarray, CongestionStats]:
        """Return the pressure gradient that :meth:`project` takes off the drift.

        The arguments are :meth:`project`'s; only the box around the covered points is
        worked on, and only it is returned.

        Returns
        -------
        window : (slice, slice) or None
            The rows and columns of the box; None when no patch touches land.
        gx, gy : numpy.ndarray
            ``grad p`` on the window (0 off the mats and their extension), so that the
            projected drift is ``U[window] - (gx, gy)`` there and ``U`` elsewhere. They
            are scratch arrays of this instance, valid until its next call.
        stats : CongestionStats
            Sizes, rounds, iterations, the largest pressure and timings.
        """
        t_start = time.perf_counter()
        phi, solid, ux, uy, dx, dy, extend_cells = _check(phi, solid, ux, uy, dx, dy, extend)
        ws = self._workspace
        box = _Box(phi, solid, extend_cells + 1, within, ws)
        if not box.mats:
            self._pressure = (phi.shape, (slice(0, 0), slice(0, 0)), np.zeros((0, 0)))
            return None, np.zeros((0, 0)), np.zeros((0, 0)), CongestionStats()
        if not box.finite:
            raise SolverError("phi must be finite on and next to the patches")
        window, kind, act = box.window, box.kind, box.act
        uxb, uyb = ux[window], uy[window]
        # Mats with no free-front link: singular, u = 0 there.
        singular = ws.zeros("singular", box.shape, np.bool_)
        unknowns = box.unknowns
        if unknowns < box.mats:
            np.equal(kind, MAT, out=singular)
            np.greater(singular, act, out=singular)  # and not act
        if (phi.shape, dx, dy) != self._key:
            self._key = (phi.shape, dx, dy)
            self._pressure = None
        p = self._first_guess(window, box.shape)

        diag, wx, wy = Hierarchy.operator_arrays(box.shape, self._levels)
        rhs = ws.empty("rhs", box.shape)
        rounds = iters = 0
        t_setup = time.perf_counter() - t_start
        t_solve = 0.0
        while unknowns and rounds < self.max_rounds:
            t0 = time.perf_counter()
            assemble(kind, act, box.phi, uxb, uyb, dx, dy, diag, wx, wy, rhs)
            t_setup += time.perf_counter() - t0
            rounds += 1
            on_unknowns(p, act)
            if not rhs.any():
                p[...] = 0.0
                break
            t0 = time.perf_counter()
            hierarchy = Hierarchy(diag, wx, wy, act, self._levels)
            p, count = hierarchy.solve(rhs, p, self.rtol, self.max_iterations)
            t_solve += time.perf_counter() - t0
            if count < 0:
                raise SolverError(
                    f"the congestion pressure did not converge in {self.max_iterations} "
                    "CG iterations; report this case"
                )
            iters += count
            freed, low, high = free_negative(p, act)
            unknowns -= freed
            if low >= -self.rtol * high:
                break  # none negative, or within the solve's error: freed, not solved again
        unknowns = on_unknowns(p, act)
        gx, gy = ws.empty("gx", box.shape), ws.empty("gy", box.shape)
        gradient(kind, act, singular, p, box.phi, uxb, uyb, dx, dy, gx, gy)
        extend_into_water(gx, gy, kind, extend_cells)
        inner = (slice(1, -1), slice(1, -1))
        # p is this call's own array (the solve's, or the first guess): kept, not copied.
        self._pressure = (phi.shape, window, p[inner])
        stats = CongestionStats(
            mat_points=box.mats,
            unknowns=unknowns,
            rounds=rounds,
            iterations=iters,
            max_p=float(p.max(initial=0.0)),
            setup_s=t_setup,
            solve_s=t_solve,
        )
        return window, gx[inner], gy[inner], stats

    def _first_guess(self, window: tuple[slice, slice], shape: tuple[int, int]) -> np.ndarray:
        """Return the last pressure on this call's box (0 where it had none)."""
        guess = np.zeros(shape)
        if self._pressure is None:
            return guess
        _, (ys, xs), values = self._pressure
        j0, j1 = max(ys.start, window[0].start), min(ys.stop, window[0].stop)
        i0, i1 = max(xs.start, window[1].start), min(xs.stop, window[1].stop)
        if j0 < j1 and i0 < i1:
            guess[1 + j0 - window[0].start: 1 + j1 - window[0].start,
                  1 + i0 - window[1].start: 1 + i1 - window[1].start] = values[
                j0 - ys.start: j1 - ys.start, i0 - xs.start: i1 - xs.start]
        return guess

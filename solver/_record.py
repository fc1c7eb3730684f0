"""The area record of mats: a bounded safeguard against the slow loss of a pressed patch.

A drift step moves a mat (a patch touching land) with a velocity that the congestion
projection keeps out of the land, so only growth and the drift's divergence should change
its area. The discrete steps still lose a little where a mat is a few cells thick or meets
a staircase shore. :class:`AreaRecord` keeps, for each patch, the area it should have:
growth adds what it grew (measured on the step's growth pass), the drift's divergence its
share; a patch inherits the record of the patches it overlaps after a step (merges add up,
a split shares by area). A mat off its record has its free front moved out (or in) by the
difference, at most ``cap`` metres a step. Free patches (not touching land) are left alone,
and so are points held at the shore.

Areas are measured as :meth:`Simulation.covered_area` measures them (each grid quad clipped
by its marching-squares interface, given to the patch of its covered corners), on a box
around the patches.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange
from scipy import ndimage

from ._congestion import covered_window, label_patches
from ._kernels import PARALLEL
from ._reinit import label_areas

__all__ = ["AreaRecord"]


class AreaRecord:
    """The area each patch should have, carried from step to step.

    Parameters
    ----------
    solid : ndarray of bool (ny, nx)
        Land.
    water_distance : ndarray (ny, nx)
        The solver's clamp (signed distance to the shore): points held at it stay.
    spacing : (float, float)
        (dx, dy) in metres.
    reach : int
        Cells a step may move a front (the box around the patches is widened by it).
    cap : float
        Most metres a front is moved in one step.
    width : float
        The band's clamp.
    grows : bool, optional
        Whether the simulation grows anything; without growth there is none to measure.
    """

    def __init__(
        self,
        solid: np.ndarray,
        water_distance: np.ndarray,
        spacing: tuple[float, float],
        reach: int,
        cap: float,
        width: float,
        grows: bool = True,
    ) -> None:
        self.grows = bool(grows)
        self.solid = solid
        self.water_distance = water_distance
        self.spacing = spacing
        self.reach = int(reach)
        self.cap = float(cap)
        self.width = float(width)
        self.restored = 0.0
        self._window: tuple[slice, slice] | None = None
        self._labels: np.ndarray | None = None
        self._count = 0
        self._expected: np.ndarray | None = None
        self._near: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the record (it starts again from the areas at the next step)."""
        self._labels = None
        self._near = None

    @property
    def measuring(self) -> bool:
        """Whether a growth measurement is open (since :meth:`before_growth`)."""
        return self._near is not None

    def _label(self, phi: np.ndarray, within: tuple[slice, slice] | None) -> bool:
        window = covered_window(phi, self.solid, 2 * self.reach, within)
        if window is None:
            self._labels = None
            return False
        covered = (phi[window] <= 0.0) & ~self.solid[window]
        labels, n = label_patches(covered)
        self._window, self._labels, self._count = window, labels, n
        return n > 0

    def _areas(self, phi: np.ndarray, labels: np.ndarray) -> np.ndarray:
        dx, dy = self.spacing
        return label_areas(phi[self._window], labels, self._count, dx, dy)

    def before_growth(self, phi: np.ndarray, within: tuple[slice, slice] | None = None) -> None:
        """Open a growth measurement: label the patches (when no record is carried yet).

        ``within`` (rows, columns) holds every covered point, when the caller knows.
        """
        if self._labels is None:
            if not self._label(phi, within):
                return
            self._expected = self._areas(phi, self._labels)
        if not self.grows:
            self._near, self._start = self._labels, None
            return
        # Growth moves a front at most half a cell: a point next to a patch is its own.
        self._near = ndimage.maximum_filter(self._labels, size=3)
        self._start = self._areas(phi, self._near)

    def after_growth(
        self, phi: np.ndarray, drift: tuple[np.ndarray, np.ndarray] | None, dt: float
    ) -> None:
        """Close the growth measurement and add it to each patch's record.

        What growth gave each patch since :meth:`before_growth`, and the drift's
        divergence over the next ``dt``.
        """
        if self._labels is None or self._near is None:
            return
        assert self._expected is not None
        if self._start is not None:
            self._expected += self._areas(phi, self._near) - self._start
        self._near = None
        if drift is not None:
            dx, dy = self.spacing
            w = self._window
            div = np.gradient(drift[0][w], dx, axis=1) + np.gradient(drift[1][w], dy, axis=0)
            self._expected += dt * np.bincount(
                self._labels.ravel(), weights=(div * dx * dy).ravel(),
                minlength=self._expected.size)

    def after_drift(self, phi: np.ndarray, within: tuple[slice, slice] | None = None) -> float:
        """End a step: carry the record to the new patches and bring mats back to it.

        Parameters
        ----------
        phi : ndarray (ny, nx)
            The level set after the step, changed in place where a mat is moved.
        within : (slice, slice), optional
            Rows and columns that hold every covered point.

        Returns
        -------
        float
            The area given back (negative: taken) in m^2.
        """
        if self._labels is None:
            return 0.0
        assert self._expected is not None
        old_labels, old_window, old_expected = self._labels, self._window, self._expected
        if not self._label(phi, within):
            return 0.0
        labels, window = self._labels, self._window
        n = self._count
        area = self._areas(phi, labels)
        # The (parent, child) pairs of patches that overlap, and the children on land.
        keys, mat = _overlaps(labels, n, old_labels, window[0].start - old_window[0].start,
                              window[1].start - old_window[1].start, self.solid[window])
        key = np.unique(keys)
        parent, child = np.divmod(key, n + 1)
        # A parent's record is shared by its children in proportion to their areas; a
        # child of several parents (a merge) adds their shares.
        total = np.bincount(parent, weights=area[child], minlength=old_expected.size)
        share = area[child] / np.maximum(total[parent], 1e-300)
        expected = area.copy()  # a patch from nowhere starts its record now
        inherited = np.bincount(child, weights=old_expected[parent] * share, minlength=n + 1)
        has_parent = np.bincount(child, minlength=n + 1) > 0
        expected[has_parent] = inherited[has_parent]
        self._expected = expected
        miss = np.where(mat, expected - area, 0.0)
        miss[np.abs(miss) <= 1e-6 * expected] = 0.0  # rounding, not a loss or a gain
        if not miss.any():
            return 0.0
        dx, dy = self.spacing
        given = _move_fronts(phi[window], labels, self.solid[window],
                             self.water_distance[window], miss, np.sqrt(dx * dy), dx * dy,
                             self.cap, self.width, min(numba.get_num_threads(), labels.shape[0]))
        self.restored += given
        return given


@njit(cache=True)
def _overlaps(labels, n, old, dj, di, solid):
    """Return the keys ``parent * (n + 1) + child`` of overlapping patches, and the mats.

    ``old`` are the last labels, on a window whose (0, 0) is this one's (dj, di); a pair
    is kept once per run of points along a row (the caller makes them unique). The
    mats are the labels 1..n with a land 4-neighbour in the window.
    """
    ny, nx = labels.shape
    oy, ox = old.shape
    keys = np.empty(ny * nx, dtype=np.int64)  # untouched beyond the few runs it holds
    m = 0
    mat = np.zeros(n + 1, dtype=np.bool_)
    for j in range(ny):
        last = -1
        for i in range(nx):
            child = labels[j, i]
            if child == 0:
                continue
            if not mat[child] and (
                (i > 0 and solid[j, i - 1]) or (i < nx - 1 and solid[j, i + 1])
                or (j > 0 and solid[j - 1, i]) or (j < ny - 1 and solid[j + 1, i])
            ):
                mat[child] = True
            jj, ii = j + dj, i + di
            if 0 <= jj < oy and 0 <= ii < ox and old[jj, ii] > 0:
                key = old[jj, ii] * (n + 1) + child
                if key != last:
                    keys[m] = key
                    m += 1
                    last = key
    return keys[:m], mat


@njit(cache=True)
def _largest_label(labels, j, i):
    """Return the largest label among (j, i) and its 8 neighbours (a 3 x 3 maximum)."""
    ny, nx = labels.shape
    best = 0
    for jj in range(max(j - 1, 0), min(j + 2, ny)):
        for ii in range(max(i - 1, 0), min(i + 2, nx)):
            best = max(best, labels[jj, ii])
    return best


@njit(cache=True, parallel=PARALLEL)
def _move_fronts(phi, labels, solid, water_distance, miss, h, cell, cap, width, chunks):
    """Move each labelled patch's free front out by what it misses; return the area given.

    A point moves the front when it is free (water above its shore clamp) and in the
    ramp ``|phi| < h/2``; a patch gains ``cell / h`` per such point and metre of shift
    (the slope of its area), so its shift is ``miss / slope`` within ``cap``. Every free
    point of the patch (its 3 x 3 neighbourhood's largest label) below ``h/2 + cap`` is
    lowered by the shift, within the band's clamp ``width``. The first pass runs in
    ``chunks`` of rows, each counting on its own.
    """
    ny, nx = phi.shape
    n = miss.size
    counts = np.zeros((chunks, n))
    for c in prange(chunks):
        for j in range(c * ny // chunks, (c + 1) * ny // chunks):
            for i in range(nx):
                p = phi[j, i]
                if abs(p) < 0.5 * h and not solid[j, i] and p > water_distance[j, i] + 1e-6 * h:
                    counts[c, _largest_label(labels, j, i)] += 1.0
    shift = np.zeros(n)
    given = 0.0
    for k in range(1, n):
        slope = counts[:, k].sum() * cell / h
        if slope > 0.0:
            shift[k] = min(max(miss[k] / slope, -cap), cap)
            given += shift[k] * slope
    for j in prange(ny):
        for i in range(nx):
            p = phi[j, i]
            if p < 0.5 * h + cap and not solid[j, i] and p > water_distance[j, i] + 1e-6 * h:
                s = shift[_largest_label(labels, j, i)]
                if s != 0.0:
                    phi[j, i] = min(max(p - s, -width), width)
    return given

"""Signed distances: from a mask, from circular seeds, and reinitialisation of a level set."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
from scipy import ndimage

from . import _band
from ._checks import as_float_array, check_number, check_spacing, float_dtype
from ._domain import Domain
from ._errors import SolverError
from ._reinit import reinit_tiles

__all__ = ["signed_distance", "seeds_to_phi", "reinitialize"]


def signed_distance(inside: np.ndarray, spacing: float | Sequence[float]) -> np.ndarray:
    """Signed distance in metres to the edge of a mask, negative where ``inside`` is True.

    The edge is taken half-way between inside and outside points, so a mask's boundary is
    resolved to half a cell; the distance itself is exact Euclidean (scipy's EDT).

    Parameters
    ----------
    inside : ndarray of bool, shape (ny, nx)
        The region.
    spacing : float or (float, float)
        Grid spacing (dx, dy) in metres.

    Returns
    -------
    ndarray of float64, shape (ny, nx)
        The signed distance; where the mask is all inside or all outside, -inf or +inf.

    Raises
    ------
    SolverError
        When ``inside`` is not a 2D bool array or ``spacing`` is not > 0.
    """
    arr = np.asarray(inside)
    if arr.ndim != 2 or arr.dtype != np.bool_:
        raise SolverError(f"inside must be a 2D bool array, got ndim={arr.ndim} dtype={arr.dtype}")
    dx, dy = check_spacing(spacing)
    sampling = (dy, dx)
    if arr.all():
        return np.full(arr.shape, -np.inf)
    if not arr.any():
        return np.full(arr.shape, np.inf)
    out_d = ndimage.distance_transform_edt(~arr, sampling=sampling)
    in_d = ndimage.distance_transform_edt(arr, sampling=sampling)
    # Far away: the distance to the nearest point across the edge, less half a cell.
    half = 0.5 * min(dx, dy)
    far = np.where(arr, -(in_d - half), out_d - half)
    # Near the edge (6 cells): the exact distance to the half-way edge, as reinitialize
    # measures it on the +/-1 field.
    width = 6.0 * max(dx, dy)
    near = np.where(arr, -1.0, 1.0)
    _reinit_all(near, dx, dy, width)
    return np.where(np.abs(near) < width * (1 - 1e-9), near, far)


def seeds_to_phi(
    domain: Domain, seeds: Iterable[Sequence[float]], dtype: type = np.float64
) -> np.ndarray:
    """Level set of circular patches: the analytic signed distance to their union.

    Parameters
    ----------
    domain : Domain
        The grid.
    seeds : iterable of (x, y, radius)
        Patch centres and radii in metres; each centre inside the grid and on water, each
        radius > 0.
    dtype : numpy dtype, optional
        float64 (default) or float32.

    Returns
    -------
    ndarray, shape (ny, nx)
        ``min_k(|p - c_k| - r_k)``: negative inside the patches.

    Raises
    ------
    SolverError
        When ``domain`` is not a Domain, there are no seeds, a seed is not (x, y, radius), a
        radius is not > 0, or a centre is outside the grid or on land.
    """
    if not isinstance(domain, Domain):
        raise SolverError(f"domain must be a solver.Domain, got {type(domain).__name__}")
    try:
        arr = np.asarray(list(seeds), dtype=float)
    except (TypeError, ValueError):
        raise SolverError(
            f"seeds must be a non-empty list of (x, y, radius) in metres, got {seeds!r}"
        ) from None
    if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] == 0:
        raise SolverError(
            f"seeds must be a non-empty list of (x, y, radius) in metres, got shape {arr.shape}"
        )
    if not np.isfinite(arr).all():
        raise SolverError(f"seeds must be finite, got {arr.tolist()}")
    x, y = domain.coordinates()
    for sx, sy, r in arr:
        if r <= 0:
            raise SolverError(f"seed radius must be > 0 metres, got {r} at ({sx}, {sy})")
        point = domain.nearest_point(sx, sy)
        if point is None:
            raise SolverError(
                f"seed ({sx}, {sy}) is outside the domain: x in [{x[0]}, {x[-1]}], "
                f"y in [{y[0]}, {y[-1]}] metres"
            )
        if domain.solid[point]:
            raise SolverError(f"seed ({sx}, {sy}) is on land: move it onto the water")
    try:
        dt = np.dtype(dtype)
    except TypeError:
        raise SolverError(f"dtype must be float32 or float64, got {dtype!r}") from None
    if dt not in (np.dtype(np.float32), np.dtype(np.float64)):
        raise SolverError(f"dtype must be float32 or float64, got {dt}")
    phi = np.full(domain.shape, np.inf)
    for sx, sy, r in arr:
        d = np.hypot(x[None, :] - sx, y[:, None] - sy) - r
        np.minimum(phi, d, out=phi)
    return phi.astype(dt)


def reinitialize(
    phi: np.ndarray, spacing: float | Sequence[float], width: float = 6.0
) -> np.ndarray:
    """Reset a level set to the signed distance to its own zero contour.

    The contour's sub-cell position is kept: each point takes its exact distance to the
    marching-squares segments of the cells the contour crosses (linear crossings on the
    edges), with its own sign. Points farther than ``width`` cells get +/- ``width`` cells.

    Parameters
    ----------
    phi : ndarray, shape (ny, nx)
        Level set, negative inside.
    spacing : float or (float, float)
        Grid spacing (dx, dy) in metres.
    width : float, optional
        Band half-width in cells (of the smaller spacing).

    Returns
    -------
    ndarray, shape (ny, nx)
        The new level set (float32 for float32 input, float64 otherwise).

    Raises
    ------
    SolverError
        When ``phi`` is not 2D, holds NaN, or ``spacing`` / ``width`` are not > 0.
    """
    dx, dy = check_spacing(spacing)
    arr = np.asarray(phi)
    if arr.ndim != 2:
        raise SolverError(f"phi must be a 2D array (ny, nx), got ndim={arr.ndim}")
    if arr.dtype.kind not in "biuf":
        raise SolverError(f"phi must be a real array, got dtype {arr.dtype}")
    if np.isnan(arr).any() if arr.dtype.kind == "f" else False:
        raise SolverError("phi must not hold NaN")
    width = check_number(width, "width", 0.0, what="number of cells")
    dt = float_dtype(arr)
    w = float(width) * min(dx, dy)
    out = np.clip(arr.astype(dt), -w, w)
    out = as_float_array(out, "phi", dt)
    _reinit_all(out, dx, dy, w)
    return out


def _reinit_all(phi: np.ndarray, dx: float, dy: float, width: float) -> None:
    """Reinitialise ``phi`` in place on the whole grid, clamped to +/- ``width`` metres."""
    work = np.empty_like(phi)
    tiles = _band.all_tiles(phi.shape)
    mask = np.ones(_band.tile_shape(phi.shape), dtype=np.uint8)
    reinit_tiles(phi, work, tiles, mask, dx, dy, width, 0.0)

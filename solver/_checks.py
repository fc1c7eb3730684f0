"""Input validation and the one dtype policy of the solver."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ._errors import SolverError

__all__ = ["as_float_array", "float_dtype", "check_spacing", "check_pair", "check_field"]


def float_dtype(a: object) -> np.dtype:
    """Return the working dtype for ``a``: float32 stays float32, anything else is float64."""
    dt = getattr(a, "dtype", None)
    if dt is not None and np.dtype(dt) == np.float32:
        return np.dtype(np.float32)
    return np.dtype(np.float64)


def as_float_array(a: object, name: str, dtype: np.dtype | None = None) -> np.ndarray:
    """Convert ``a`` to a C-contiguous float array, checking that every value is finite."""
    try:
        arr = np.asarray(a)
    except (TypeError, ValueError) as exc:
        raise SolverError(f"{name} must be numeric, got {a!r}") from exc
    if arr.dtype.kind not in "biuf":
        raise SolverError(f"{name} must be numeric, got dtype {arr.dtype}")
    arr = np.ascontiguousarray(arr, dtype=float_dtype(arr) if dtype is None else dtype)
    if not np.isfinite(arr).all():
        bad = arr[~np.isfinite(arr)].ravel()[0]
        raise SolverError(f"{name} must be finite everywhere, found {bad}")
    return arr


def check_spacing(spacing: float | Sequence[float]) -> tuple[float, float]:
    """Return ``(dx, dy)`` from a float or a pair, each finite and > 0."""
    values = np.atleast_1d(np.asarray(spacing, dtype=float)).ravel()
    if values.size == 1:
        values = np.repeat(values, 2)
    if values.size != 2:
        raise SolverError(f"spacing must be a float or a pair (dx, dy), got {spacing!r}")
    if not (np.isfinite(values).all() and (values > 0).all()):
        raise SolverError(f"spacing must be finite and > 0 (metres), got {spacing!r}")
    return float(values[0]), float(values[1])


def check_pair(value: object, name: str) -> tuple[float, float]:
    """Return a finite pair of floats."""
    try:
        arr = np.asarray(value, dtype=float).ravel()
    except (TypeError, ValueError) as exc:
        raise SolverError(f"{name} must be a pair of numbers, got {value!r}") from exc
    if arr.size != 2:
        raise SolverError(f"{name} must be a pair of numbers, got {value!r}")
    if not np.isfinite(arr).all():
        raise SolverError(f"{name} must be finite, got {value!r}")
    return float(arr[0]), float(arr[1])


def check_field(
    value: object, name: str, shape: tuple[int, int], dtype: np.dtype
) -> tuple[np.ndarray, bool]:
    """Return ``(array, uniform)``: a scalar as a (1, 1) array, or a finite array of ``shape``.

    Parameters
    ----------
    value : float or array_like
        A scalar or an array shaped ``shape``.
    name : str
        The argument's name, for error messages.
    shape : tuple of int
        The grid shape (ny, nx).
    dtype : numpy.dtype
        The working dtype.

    Returns
    -------
    array : numpy.ndarray
        Shaped (1, 1) when ``value`` is a scalar, else ``shape``.
    uniform : bool
        True for a scalar.
    """
    arr = as_float_array(value, name, dtype)
    if arr.ndim == 0 or arr.size == 1 and arr.ndim <= 1:
        return arr.reshape(1, 1), True
    if arr.shape != shape:
        raise SolverError(
            f"{name} must be a float or an array of the grid's shape {shape}, got shape "
            f"{arr.shape}"
        )
    return arr, False

"""Input validation and the one dtype policy of the solver."""

from __future__ import annotations

import inspect
import numbers
from collections.abc import Callable, Sequence

import numpy as np

from ._errors import SolverError

__all__ = [
    "MAX_SPEED",
    "MAX_STEPS",
    "as_float_array",
    "check_callable",
    "check_drift_callable",
    "check_field",
    "check_level_set",
    "check_number",
    "check_pair",
    "check_spacing",
    "check_steps",
    "float_dtype",
]

#: Fastest growth or drift the solver takes, in m/s: no current, wind drift or bloom front
#: comes near it, while a fill value (1e30, 9999) or a unit slip does.
MAX_SPEED = 1000.0
#: Most steps one :meth:`Simulation.advance` call may take (the CFL step sets how many a
#: duration needs): beyond it a run would not end in any useful time.
MAX_STEPS = 1_000_000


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
    try:
        values = np.atleast_1d(np.asarray(spacing, dtype=float)).ravel()
    except (TypeError, ValueError):
        raise SolverError(
            f"spacing must be a float or a pair (dx, dy) in metres, got {spacing!r}"
        ) from None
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
    """Return ``(array, uniform)``: a speed as a (1, 1) array, or a finite array of ``shape``.

    Every value must be at most :data:`MAX_SPEED` m/s in magnitude.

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
        arr, uniform = arr.reshape(1, 1), True
    elif arr.shape != shape:
        raise SolverError(
            f"{name} must be a float or an array of the grid's shape {shape}, got shape "
            f"{arr.shape}"
        )
    else:
        uniform = False
    top = float(np.max(np.abs(arr), initial=0.0))
    if top > MAX_SPEED:
        raise SolverError(
            f"{name} reaches {top:g} m/s, beyond the {MAX_SPEED:g} m/s that any drift or "
            "front can move (a fill value or a unit mistake?); give speeds in m/s"
        )
    return arr, uniform


def check_level_set(phi0: np.ndarray, solid: np.ndarray) -> None:
    """Raise for a start that cannot be one: a bool mask for phi0, or a grid with no water.

    Parameters
    ----------
    phi0 : numpy.ndarray
        The initial level set, already of the grid's shape.
    solid : numpy.ndarray of bool
        The domain's land mask.
    """
    if phi0.dtype == np.bool_:
        raise SolverError(
            "phi0 is a bool array (a mask?); pass a level set, negative inside the patches, "
            "such as solver.signed_distance(mask, spacing)"
        )
    if solid.all():
        raise SolverError(
            "the domain has no water: solid is True everywhere; nothing can be simulated on "
            "it (check the land mask)"
        )


def check_number(
    value: object,
    name: str,
    lo: float,
    hi: float = np.inf,
    *,
    lo_open: bool = True,
    what: str = "number",
) -> float:
    """Return ``value`` as a float, checking that it is a real number in its range.

    Python and numpy numbers are accepted alike; bools and text are not.

    Parameters
    ----------
    value : object
        The argument.
    name : str
        Its name, for messages.
    lo, hi : float
        The range: ``lo < value <= hi`` (``lo <= value`` when not ``lo_open``).
    lo_open : bool, optional
        Whether ``lo`` itself is refused.
    what : str, optional
        What the number is, for messages ("number of seconds").

    Returns
    -------
    float
        The value.

    Raises
    ------
    SolverError
        When it is not a finite real number in the range.
    """
    real = isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)
    number = float(value) if real else np.nan
    low_ok = number > lo if lo_open else number >= lo
    if not (np.isfinite(number) and low_ok and number <= hi):
        bound = f"{'>' if lo_open else '>='} {lo:g}" + (
            f" and <= {hi:g}" if np.isfinite(hi) else ""
        )
        raise SolverError(f"{name} must be a finite {what} {bound}, got {value!r}")
    return number


def check_callable(value: object, name: str) -> None:
    """Raise unless ``value`` is None or callable (checked before anything is done)."""
    if value is not None and not callable(value):
        raise SolverError(f"{name} must be a callable or None, got {type(value).__name__}")


def check_drift_callable(fn: Callable) -> None:
    """Raise unless ``fn`` can be called as ``fn(t)`` with one argument."""
    try:
        signature = inspect.signature(fn)
    except (TypeError, ValueError):  # builtins without a signature: trust them
        return
    try:
        signature.bind(0.0)
    except TypeError:
        raise SolverError(
            f"a drift callable is called as drift(t) -> (ux, uy) with the time in seconds; "
            f"{getattr(fn, '__name__', fn)!r} takes {signature}"
        ) from None


def check_steps(left: float, dt: float, time: float) -> None:
    """Raise when the ``left`` seconds from ``time`` need more than :data:`MAX_STEPS` steps.

    Parameters
    ----------
    left : float
        Seconds still to simulate.
    dt : float
        The CFL-limited step from ``time``.
    time : float
        The simulation's time.
    """
    steps = left / dt if dt > 0 else np.inf
    if steps > MAX_STEPS:
        raise SolverError(
            f"at t = {time:g} s the CFL step is {dt:.3g} s, so the {left:g} s left would take "
            f"{steps:.3g} steps, more than the {MAX_STEPS:,} one advance() may take; advance "
            "by less, or check the growth, drift and max_dt"
        )

"""Readable quantities ("2 m/h", "0.5 km/day", "3 days") converted to SI at the edge.

Inside the library everything is metres and seconds. Scenario files and the command line
write quantities the way people do; :func:`parse` turns them into floats in SI units:

>>> parse("0.5 km/day", "speed")
0.005787037037037037
>>> parse("90 min", "time")
5400.0

A bare number (a TOML integer or float, or a string such as ``"12"``) is taken to be in SI
units already (metres, seconds, metres per second), unless its table gives a unit key for it
(``[growth] unit``, ``[drift] speed_unit``).

The physical limits below bound every speed read from a scenario or a forcing file: beyond
them a value is a fill value (-9999, 9999, 1e30) or a unit mistake, and would make the CFL
step microseconds.
"""

from __future__ import annotations

import math
import re
from typing import Literal

from app.errors import ScenarioError

__all__ = [
    "LENGTHS",
    "MAX_DRIFT_SPEED",
    "MAX_GROWTH_SPEED",
    "MAX_WIND_SPEED",
    "SPEEDS",
    "TIMES",
    "Dimension",
    "format_duration",
    "format_length",
    "is_bare_number",
    "parse",
    "unit_factor",
]

Dimension = Literal["length", "time", "speed"]

#: Fastest surface drift or current, m/s: the fastest tidal races run about 8 m/s, lake
#: currents well under 1 m/s.
MAX_DRIFT_SPEED = 10.0
#: Fastest wind, m/s: about the strongest sustained tropical-cyclone winds.
MAX_WIND_SPEED = 75.0
#: Fastest growth (or die-off) of a patch edge, m/s (3.6 km/h; blooms spread km per day).
MAX_GROWTH_SPEED = 1.0

#: Length units, in metres.
LENGTHS: dict[str, float] = {
    "mm": 1e-3,
    "cm": 1e-2,
    "m": 1.0,
    "metre": 1.0,
    "metres": 1.0,
    "meter": 1.0,
    "meters": 1.0,
    "km": 1e3,
    "kilometre": 1e3,
    "kilometres": 1e3,
    "kilometer": 1e3,
    "kilometers": 1e3,
}

#: Time units, in seconds.
TIMES: dict[str, float] = {
    "s": 1.0,
    "sec": 1.0,
    "second": 1.0,
    "seconds": 1.0,
    "min": 60.0,
    "mins": 60.0,
    "minute": 60.0,
    "minutes": 60.0,
    "h": 3600.0,
    "hr": 3600.0,
    "hrs": 3600.0,
    "hour": 3600.0,
    "hours": 3600.0,
    "d": 86400.0,
    "day": 86400.0,
    "days": 86400.0,
    "week": 604800.0,
    "weeks": 604800.0,
}

#: Speed units written as one word, in metres per second (others are "length/time").
SPEEDS: dict[str, float] = {
    "m/s": 1.0,
    "mps": 1.0,
    "km/h": 1e3 / 3600.0,
    "kmh": 1e3 / 3600.0,
    "kph": 1e3 / 3600.0,
    "knot": 1852.0 / 3600.0,
    "knots": 1852.0 / 3600.0,
    "kn": 1852.0 / 3600.0,
    "kt": 1852.0 / 3600.0,
}

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_QUANTITY = re.compile(rf"^\s*({_NUMBER})\s*([^\d\s].*?)?\s*$")

_SHORT = {
    "length": "mm, cm, m, km",
    "time": "s, min, h, day(s), week(s)",
    "speed": "m/s, km/h, knots or any length/time such as m/h, km/day, cm/s",
}


def _factor(unit: str, dimension: Dimension) -> float | None:
    """Return the SI factor of ``unit`` for ``dimension``, or None when it is not one."""
    unit = unit.strip().lower()
    if dimension == "length":
        return LENGTHS.get(unit)
    if dimension == "time":
        return TIMES.get(unit)
    if unit in SPEEDS:
        return SPEEDS[unit]
    if "/" in unit:
        top, _, bottom = unit.partition("/")
        length, time = LENGTHS.get(top.strip()), TIMES.get(bottom.strip())
        if length is not None and time is not None:
            return length / time
    return None


def is_bare_number(value: object) -> bool:
    """Return whether ``value`` is a number without a unit (``12``, ``2.5``, ``"12"``)."""
    if isinstance(value, bool):
        return False
    if isinstance(value, int | float):
        return True
    match = _QUANTITY.match(value) if isinstance(value, str) else None
    return match is not None and match.group(2) is None


def unit_factor(unit: object, dimension: Dimension, *, name: str = "unit") -> float:
    """Return the SI factor of a unit written alone ("m/h", "km", "days").

    Parameters
    ----------
    unit : str
        The unit.
    dimension : {"length", "time", "speed"}
        What it measures.
    name : str, optional
        The key it was given as (for example ``"growth.unit"``), for messages.

    Returns
    -------
    float
        Metres, seconds or metres per second in one ``unit``.

    Raises
    ------
    ScenarioError
        When it is not a unit of ``dimension``.
    """
    factor = _factor(unit, dimension) if isinstance(unit, str) else None
    if factor is None:
        raise ScenarioError(
            f"{name} = {unit!r} is not a {dimension} unit (accepted units: {_SHORT[dimension]})"
        )
    return factor


def parse(value: str | float | int, dimension: Dimension, *, name: str = "value") -> float:
    """Convert a readable quantity to SI units.

    Parameters
    ----------
    value : str, float or int
        A number followed by a unit ("2 m/h", "-0.3 m/h", "3 days", "5 km"), or a bare
        number, taken to be in SI units already.
    dimension : {"length", "time", "speed"}
        What the value measures: metres, seconds or metres per second.
    name : str, optional
        What the value is (for example ``"growth.speed"``), used in the error message.

    Returns
    -------
    float
        The value in metres, seconds or metres per second.

    Raises
    ------
    ScenarioError
        When the text is not a number and a unit of ``dimension``; the message names the
        value and lists the accepted units.
    """
    if dimension not in _SHORT:
        raise ValueError(f"dimension must be one of {sorted(_SHORT)}, not {dimension!r}")
    if isinstance(value, bool):
        raise ScenarioError(f"{name} = {value!r} is not a {dimension}; use {_SHORT[dimension]}")
    if isinstance(value, int | float):
        return _finite(float(value), value, name)
    if not isinstance(value, str):
        raise ScenarioError(
            f"{name} = {value!r} is not a {dimension}; write a number and a unit "
            f"({_SHORT[dimension]})"
        )
    match = _QUANTITY.match(value)
    if match is None:
        raise ScenarioError(
            f"{name} = {value!r} is not a {dimension}; write a number and a unit, "
            f"such as {_example(dimension)} (accepted units: {_SHORT[dimension]})"
        )
    number, unit = _finite(float(match.group(1)), value, name), match.group(2)
    if unit is None:
        return number
    factor = _factor(unit, dimension)
    if factor is None:
        raise ScenarioError(
            f"{name} = {value!r}: unknown {dimension} unit {unit.strip()!r} "
            f"(accepted units: {_SHORT[dimension]})"
        )
    return _finite(number * factor, value, name)


def _finite(number: float, value: object, name: str) -> float:
    if not math.isfinite(number):
        raise ScenarioError(f"{name} = {value!r} is not a number here; give a finite number")
    return number


def _example(dimension: Dimension) -> str:
    return {"length": '"5 km"', "time": '"3 days"', "speed": '"2 m/h"'}[dimension]


def format_duration(seconds: float) -> str:
    """Write a duration in seconds the way people read it.

    Parameters
    ----------
    seconds : float
        The duration.

    Returns
    -------
    str
        For example ``"2 days"``, ``"1 day 6 h"``, ``"45 min"``, ``"12.5 s"``.
    """
    if seconds < 60:
        return f"{seconds:g} s"
    minutes = round(seconds / 60)
    days, rest = divmod(minutes, 1440)
    hours, mins = divmod(rest, 60)
    parts = []
    if days:
        parts.append(f"{days} day" + ("s" if days != 1 else ""))
    if hours:
        parts.append(f"{hours} h")
    if mins:
        parts.append(f"{mins} min")
    return " ".join(parts)


def format_length(metres: float) -> str:
    """Write a length the way people read it.

    Parameters
    ----------
    metres : float
        The length.

    Returns
    -------
    str
        For example ``"350 m"``, ``"2.4 km"``.
    """
    if abs(metres) < 1000:
        return f"{metres:.0f} m"
    return f"{metres / 1000:.3g} km"

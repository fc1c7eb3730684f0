"""Parameters declared once, with their unit and valid range, and read from a TOML table.

A section of a scenario file is a frozen dataclass whose fields are made with :func:`param`.
:func:`from_table` maps a TOML table onto it one to one: it rejects unknown keys (suggesting
the closest valid one), converts readable units to SI and lets the dataclass check ranges in
``__post_init__`` through :func:`check`.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypeVar

from app import units
from app.errors import ScenarioError

__all__ = ["check", "from_table", "param", "suggest", "unknown_key"]

T = TypeVar("T")


def param(
    default: Any = None,
    *,
    unit: units.Dimension | None = None,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    kind: str | None = None,
    unit_key: str | None = None,
    applies_to: tuple[str, ...] = (),
) -> Any:
    """Declare a scenario parameter.

    Parameters
    ----------
    default : object
        Default value (in SI units when ``unit`` is given).
    unit : {"length", "time", "speed"}, optional
        Dimension of a readable quantity ("5 km", "3 days", "2 m/h") converted to SI.
    lo, hi : float, optional
        Valid range (inclusive, unless ``lo_open``).
    lo_open : bool, optional
        Whether ``lo`` itself is excluded.
    kind : {"path", "outpath", "bool", "int", "float", "str", "pair", "list"}, optional
        How the TOML value is read when it is not a quantity: "path" is resolved against
        the scenario's folder, "outpath" is kept as written (relative to the output folder);
        a "list" with a ``unit`` is a list of quantities; a "unit" is the name of a unit
        of dimension ``unit`` ("m/h"), kept as written.
    unit_key : str, optional
        A "unit" key of the same table whose unit this quantity takes when written as a
        bare number (``[growth] speed = 2`` with ``unit = "m/h"`` is 2 m/h).
    applies_to : tuple of str, optional
        For a "unit" key: the file keys whose numbers it is the unit of (besides the bare
        numbers that name it as their ``unit_key``); given with none of them, it is an
        error.

    Returns
    -------
    dataclasses.Field
        A field carrying the declaration in its metadata.
    """
    meta = {
        "unit": unit,
        "lo": lo,
        "hi": hi,
        "lo_open": lo_open,
        "kind": kind,
        "unit_key": unit_key,
        "applies_to": applies_to,
    }
    if isinstance(default, list | dict):
        raise TypeError("use a tuple for list defaults")
    return dataclasses.field(default=default, metadata=meta)


def suggest(key: str, valid: list[str]) -> str:
    """Return ``"; did you mean 'x'?"`` for the closest valid key, or a list of valid keys."""
    close = difflib.get_close_matches(key, valid, n=1, cutoff=0.5)
    if close:
        return f"; did you mean {close[0]!r}?"
    return f"; valid keys are {', '.join(sorted(valid))}"


def unknown_key(key: str, valid: list[str], where: str) -> ScenarioError:
    """Return the error for an unknown key in table ``where`` (a file and section)."""
    return ScenarioError(f"{where}: unknown key {key!r}{suggest(key, valid)}")


def _number(value: Any, name: str, integer: bool) -> float | int:
    if isinstance(value, bool) or not isinstance(value, int | float):
        if isinstance(value, str):
            try:
                number = float(value) if not integer else int(value)
            except ValueError:
                pass
            else:
                return _number(number, name, integer)
        raise ScenarioError(f"{name} = {value!r} is not a {'whole ' if integer else ''}number")
    if not math.isfinite(value):
        raise ScenarioError(f"{name} = {value!r} is not a number here; give a finite number")
    if integer and (isinstance(value, float) and not value.is_integer()):
        raise ScenarioError(f"{name} = {value!r} is not a whole number")
    return int(value) if integer else float(value)


def _read(
    value: Any, f: dataclasses.Field, name: str, base: Path | None, factor: float = 1.0
) -> Any:
    """Read one TOML value; a bare number of a quantity is scaled by ``factor`` (its unit)."""
    unit, kind = f.metadata.get("unit"), f.metadata.get("kind")
    if kind == "unit":
        units.unit_factor(value, unit, name=name)  # a unit of its dimension
        return value
    if kind == "list":
        if not isinstance(value, list | tuple):
            raise ScenarioError(f"{name} = {value!r} is not a list")
        return tuple(value if unit is None else (units.parse(v, unit, name=name) for v in value))
    if unit is not None:
        scale = factor if units.is_bare_number(value) else 1.0
        return units.parse(value, unit, name=name) * scale
    if kind in ("path", "outpath"):
        if not isinstance(value, str) or not value:
            raise ScenarioError(f"{name} = {value!r} is not a file name")
        path = Path(value).expanduser()
        if kind == "outpath" or path.is_absolute() or base is None:
            return path
        return base / path
    if kind == "bool":
        if not isinstance(value, bool):
            raise ScenarioError(f"{name} = {value!r} is not true or false")
        return value
    if kind in ("int", "float"):
        return _number(value, name, kind == "int")
    if kind == "str":
        if not isinstance(value, str):
            raise ScenarioError(f"{name} = {value!r} is not text")
        return value
    if kind == "pair":
        if not isinstance(value, list | tuple) or len(value) != 2:
            raise ScenarioError(f"{name} = {value!r} is not a pair [a, b]")
        return tuple(_number(v, name, False) for v in value)
    return value


def from_table(
    cls: type[T],
    table: Any,
    *,
    section: str,
    where: str,
    base: Path | None = None,
) -> T:
    """Build the dataclass ``cls`` from a TOML table.

    Parameters
    ----------
    cls : type
        A dataclass whose fields were declared with :func:`param`.
    table : Mapping
        The TOML table.
    section : str
        The table's name in the file (for messages), for example ``"drift"``.
    where : str
        The file the table came from (for messages).
    base : pathlib.Path, optional
        Folder that relative paths are resolved against.

    Returns
    -------
    object
        An instance of ``cls``.

    Raises
    ------
    ScenarioError
        For a table that is not a table, an unknown key, a value of the wrong kind or unit, or
        a value out of range.
    """
    if not isinstance(table, Mapping):
        raise ScenarioError(f"{where}: [{section}] must be a table, not {table!r}")
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init and not f.name.startswith("_")}
    kwargs = {}
    for key in table:
        if key not in fields:
            raise unknown_key(key, list(fields), f"{where} [{section}]")
    try:
        factors = _unit_keys(table, fields, section)
        for key, value in table.items():
            factor = factors.get(fields[key].metadata.get("unit_key"), 1.0)
            kwargs[key] = _read(value, fields[key], f"{section}.{key}", base, factor)
        return cls(**kwargs)
    except ScenarioError as error:
        raise ScenarioError(f"{where}: {error}") from None


def _unit_keys(
    table: Mapping, fields: dict[str, dataclasses.Field], section: str
) -> dict[str, float]:
    """Return the SI factor of each unit key the table gives; refuse one that applies to nothing.

    A unit key applies to the bare numbers of the quantities that name it and to the files
    of its ``applies_to``.
    """
    factors = {}
    for key, f in fields.items():
        if f.metadata.get("kind") != "unit" or key not in table:
            continue
        name = f"{section}.{key}"
        factors[key] = units.unit_factor(table[key], f.metadata["unit"], name=name)
        numbers = [
            k
            for k, g in fields.items()
            if g.metadata.get("unit_key") == key and k in table and units.is_bare_number(table[k])
        ]
        files = [k for k in f.metadata.get("applies_to", ()) if k in table]
        if not numbers and not files:
            targets = [k for k, g in fields.items() if g.metadata.get("unit_key") == key]
            files = " or ".join(f.metadata.get("applies_to", ()))
            raise ScenarioError(
                f"{name} = {table[key]!r} applies to nothing here (it is the unit of "
                f"{' or '.join(targets)} written as a bare number, and of the {files} "
                "file's values); drop it"
            )
    return factors


def check(obj: Any, section: str) -> None:
    """Check every declared range of the dataclass instance ``obj``.

    Parameters
    ----------
    obj : dataclass instance
        Its fields' metadata carry ``lo``/``hi`` bounds.
    section : str
        Name used in messages, for example ``"grid"``.

    Raises
    ------
    ScenarioError
        Naming the first value that is not finite or is out of its range.
    """
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        lo, hi = f.metadata.get("lo"), f.metadata.get("hi")
        if value is None or (lo is None and hi is None):
            continue
        values = value if isinstance(value, tuple) else (value,)
        for v in values:
            if not isinstance(v, int | float) or isinstance(v, bool):
                continue
            shown = _shown(v, f.metadata.get("unit"))
            if not math.isfinite(v):
                raise ScenarioError(f"{section}.{f.name} = {shown} is not finite")
            low_bad = lo is not None and (v <= lo if f.metadata.get("lo_open") else v < lo)
            if low_bad or (hi is not None and v > hi):
                raise ScenarioError(
                    f"{section}.{f.name} = {shown} is out of range "
                    f"({_range(lo, hi, f.metadata.get('lo_open'), f.metadata.get('unit'))})"
                )


def _shown(v: float, unit: str | None) -> str:
    return f"{v:g}" + {"length": " m", "time": " s", "speed": " m/s"}.get(unit or "", "")


def _range(lo: float | None, hi: float | None, lo_open: bool, unit: str | None) -> str:
    parts = []
    if lo is not None:
        parts.append(f"{'>' if lo_open else '>='} {_shown(lo, unit)}")
    if hi is not None:
        parts.append(f"<= {_shown(hi, unit)}")
    return "must be " + " and ".join(parts)

"""Fit a scenario's growth and drift parameters to an observed bloom map.

``bloomfront calibrate SCENARIO --observed MAP --time ISO --fit growth.speed,drift.wind_factor``
runs the scenario from its start to the observed time with trial values of the named
parameters and scores each run against the map (:mod:`app.outputs.score`). The search is
scipy's bounded Nelder-Mead over the parameters' ranges (scaled to the unit square), on a
coarser grid than the scenario's (``--cells``); the corners of the ranges are run first and
reported, so that one sees whether the parameters can be told apart (growth and drift that
trade off give similar scores at opposite corners). The best values are then run once more
on the scenario's own grid (the confirmed score).

Ranges: ``--range KEY=LO:HI`` (in the key's unit, such as ``growth.speed=50 m/h:400 m/h``);
by default half to twice the scenario's value (a direction: 45 degrees either side), within
the range the parameter's declaration allows.

The best scenario is written as TOML: the scenario file's own text with each fitted key set
(its line replaced, in the unit it was written in, with a comment giving the old value; or
added to its table), and relative file names rewritten for the output folder. This keeps
the user's comments and layout; the text is read back to check that it gives the fitted
values.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import math
import os
import re
import tomllib
from dataclasses import dataclass
from datetime import datetime, timedelta
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

from app import units
from app._atomic import write_text
from app._params import suggest
from app.cli import _folder
from app.errors import AppError, ScenarioError
from app.outputs.score import (
    Skill,
    add_map_arguments,
    compare,
    map_spec,
    map_time,
    observed_phi,
    parse_time,
    seconds_after,
)
from app.scenario import _SECTIONS as SCENARIO_SECTIONS
from app.scenario import (
    GridSpec,
    Scenario,
    SeedMapSpec,
    TerrainSpec,
    load_scenario,
    parse_scenario,
)
from app.setup import build_case, lake_grid, start_time

__all__ = [
    "CALIBRATION_FILE",
    "Calibration",
    "add_arguments",
    "calibrate",
    "calibration_json",
    "command",
    "default_range",
    "fit_keys",
    "scenario_text_with",
]

#: What ``bloomfront calibrate`` writes into the output folder (and the best scenario).
CALIBRATION_FILE = "calibration.json"
#: The sections whose numbers can be fitted.
_SECTIONS = ("growth", "drift")
#: Keys that act only with some forms of their section (else fitting them does nothing).
_ONLY_WITH = {
    "drift.wind_factor": ("wind", "station", "wind_field"),
    "drift.field_factor": ("field",),
}
#: Directions in degrees: ranged by an angle either side, not by a factor.
_ANGLES = ("drift.towards", "drift.wind_from")
_ANGLE_SPAN = 45.0
_FACTOR = 2.0
_MAX_KEYS = 4
#: Score that a run with no front gets when the mean displacement is minimised (km).
_NO_FRONT_KM = 1e6


def _fields(section: str) -> dict[str, dataclasses.Field]:
    return {
        f.name: f
        for f in dataclasses.fields(SCENARIO_SECTIONS[section])
        if f.metadata.get("unit") is not None or f.metadata.get("kind") == "float"
    }


def _valid_keys() -> list[str]:
    return [f"{s}.{name}" for s in _SECTIONS for name in _fields(s)]


def fit_keys(scenario: Scenario, text: str) -> list[str]:
    """Return the parameters named in ``--fit`` (``"growth.speed,drift.wind_factor"``).

    Parameters
    ----------
    scenario : Scenario
        The scenario they are fitted in.
    text : str
        The keys, separated by commas.

    Returns
    -------
    list of str
        The keys, each once, in the order given.

    Raises
    ------
    ScenarioError
        For an unknown key (naming the closest one), a key the scenario's form does not
        use (a wind factor without a wind, a growth speed beside a raster), too many keys.
    """
    keys = [k.strip() for k in text.split(",") if k.strip()]
    if not keys:
        raise ScenarioError(
            "--fit names no parameter; give KEY,KEY such as growth.speed,drift.wind_factor"
        )
    valid = _valid_keys()
    for key in keys:
        if key not in valid:
            raise ScenarioError(
                f"--fit: {key!r} is not a parameter calibrate fits{suggest(key, valid)}"
            )
        section, name = key.split(".")
        value = getattr(getattr(scenario, section), name)
        kinds = scenario.drift.kinds
        kind = scenario.drift.kind
        if value is None or (key in _ONLY_WITH and not set(kinds) & set(_ONLY_WITH[key])):
            raise ScenarioError(
                f"--fit: {scenario.source} has no {key} to fit (its drift is "
                f"{'none' if kind == 'none' else 'of the ' + kind + ' form'}); give it in "
                "the scenario, or fit another parameter"
            )
        if key == "growth.speed" and scenario.growth.raster is not None:
            raise ScenarioError(
                f"--fit: {scenario.source} gives growth as a raster; "
                "growth.speed has no effect there"
            )
    if len(set(keys)) != len(keys):
        raise ScenarioError(f"--fit names a parameter twice: {text!r}")
    if len(keys) > _MAX_KEYS:
        raise ScenarioError(f"--fit names {len(keys)} parameters; fit at most {_MAX_KEYS} at once")
    return keys


def _value_of(scenario: Scenario, key: str) -> float:
    section, name = key.split(".")
    return float(getattr(getattr(scenario, section), name))


def _with_values(scenario: Scenario, values: dict[str, float], **changes) -> Scenario:
    """Return the scenario with ``values`` set (validated as a scenario file's would be)."""
    sections: dict[str, object] = {}
    for key, value in values.items():
        section, name = key.split(".")
        current = sections.get(section, getattr(scenario, section))
        sections[section] = dataclasses.replace(current, **{name: float(value)})
    return scenario.replace(**sections, **changes)


def _declared(key: str) -> tuple[float, float]:
    section, name = key.split(".")
    meta = _fields(section)[name].metadata
    lo, hi = meta.get("lo"), meta.get("hi")
    return (-math.inf if lo is None else lo), (math.inf if hi is None else hi)


def default_range(scenario: Scenario, key: str) -> tuple[float, float]:
    """Return the search range of ``key`` when ``--range`` gives none.

    Half to twice the scenario's value (a direction: 45 degrees either side), within the
    range the parameter's declaration allows.

    Raises
    ------
    ScenarioError
        When the scenario's value is 0 (no factor of it is a range).
    """
    value = _value_of(scenario, key)
    if key in _ANGLES:
        lo, hi = value - _ANGLE_SPAN, value + _ANGLE_SPAN
    elif value == 0:
        raise ScenarioError(
            f"{scenario.source}: {key} is 0, so there is no default range "
            f"around it; give --range {key}=LO:HI"
        )
    else:
        lo, hi = sorted((value / _FACTOR, value * _FACTOR))
    low, high = _declared(key)
    return max(lo, low), min(hi, high)


def _dimension(key: str) -> str | None:
    section, name = key.split(".")
    return _fields(section)[name].metadata.get("unit")


def _parse_range(scenario: Scenario, keys: list[str], text: str) -> tuple[str, float, float]:
    key, eq, span = text.partition("=")
    key = key.strip()
    lo_text, colon, hi_text = span.partition(":")
    if not eq or not colon:
        raise ScenarioError(
            f"--range {text!r} is not KEY=LO:HI, such as drift.wind_factor=0.01:0.05"
        )
    if key not in keys:
        raise ScenarioError(f"--range {text!r}: {key!r} is not one of --fit ({', '.join(keys)})")
    dimension = _dimension(key)
    bounds = []
    for part in (lo_text, hi_text):
        if dimension is None:
            try:
                bounds.append(float(part))
            except ValueError:
                raise ScenarioError(
                    f"--range {text!r}: {part.strip()!r} is not a number"
                ) from None
        else:
            bounds.append(units.parse(part.strip(), dimension, name=f"--range {key}"))
    lo, hi = bounds
    if not lo < hi:
        raise ScenarioError(f"--range {text!r}: LO must be less than HI")
    for bound in (lo, hi):
        try:
            _with_values(scenario, {key: bound})
        except ScenarioError as error:
            raise ScenarioError(f"--range {text!r}: {error}") from None
    return key, lo, hi


def _shown(key: str, value: float) -> str:
    """Write a value as people read it (speeds in m/h)."""
    dimension = _dimension(key)
    if dimension == "speed":
        return f"{value * 3600:.4g} m/h"
    if dimension == "length":
        return units.format_length(value)
    if dimension == "time":
        return units.format_duration(value)
    return f"{value:.4g}"


@dataclass
class Calibration:
    """What a calibration found.

    Attributes
    ----------
    keys : list of str
        The fitted parameters.
    ranges : dict
        ``key -> (lo, hi)`` searched, SI units.
    metric : {"iou", "displacement"}
        What was optimised.
    best : dict
        ``key -> value`` of the best run on the search grid.
    search_skill : Skill
        Its scores on the search grid.
    confirmed_skill : Skill
        Its scores on the scenario's own grid.
    corners : list of (dict, Skill)
        The values and scores at the corners of the ranges (search grid).
    evaluations : list of (dict, Skill)
        Every run of the search, in order (corners first).
    search_grid, full_grid : dict
        ``shape`` and ``spacing`` of the two grids.
    time : datetime
        The observed time.
    """

    keys: list[str]
    ranges: dict[str, tuple[float, float]]
    metric: str
    best: dict[str, float]
    search_skill: Skill
    confirmed_skill: Skill
    corners: list[tuple[dict[str, float], Skill]]
    evaluations: list[tuple[dict[str, float], Skill]]
    search_grid: dict
    full_grid: dict
    time: datetime

    def score(self, skill: Skill) -> float | None:
        """Return the optimised number of ``skill`` (IoU, or mean displacement in km)."""
        return skill.iou if self.metric == "iou" else skill.displacement_mean_km


def _objective(metric: str, skill: Skill) -> float:
    """Return the number to minimise."""
    if metric == "iou":
        return 1.0 - skill.iou
    d = skill.displacement_mean_km
    return _NO_FRONT_KM if d is None else d


class _Runs:
    """Runs the scenario to the observed time with trial values and scores each."""

    def __init__(self, scenario: Scenario, spec: SeedMapSpec, t_obs: float) -> None:
        self.scenario = scenario
        self.spec = spec
        self.t_obs = t_obs
        self._observed: dict[tuple, np.ndarray] = {}

    def skill(self, values: dict[str, float], grid: GridSpec) -> tuple[Skill, dict]:
        """Return the scores of a run with ``values`` on ``grid``, and the grid's size."""
        case = build_case(
            _with_values(self.scenario, values, grid=grid, terrain=TerrainSpec(show=False))
        )
        domain = case.domain
        key = (domain.shape, domain.spacing, domain.origin)
        if key not in self._observed:
            self._observed[key] = observed_phi(
                self.spec,
                case.projection,
                domain.shape,
                domain.spacing,
                domain.origin,
                domain.solid,
            )
        case.simulation.advance(self.t_obs)
        skill = compare(
            case.simulation.phi, self._observed[key], domain.solid, domain.spacing, domain.origin
        )
        return skill, {"shape": list(domain.shape), "spacing": list(domain.spacing)}


def _full_cells(scenario: Scenario) -> int:
    """Cells along the longer side of the scenario's own grid."""
    if scenario.grid.spacing is None:
        return scenario.grid.cells
    domain, _, _ = lake_grid(scenario)
    return max(domain.shape) - 2 * scenario.grid.margin


def calibrate(
    scenario: Scenario,
    spec: SeedMapSpec,
    keys: list[str],
    *,
    when: datetime,
    ranges: dict[str, tuple[float, float]] | None = None,
    metric: str = "iou",
    cells: int | None = None,
    evaluations: int = 40,
    on_run=None,
) -> Calibration:
    """Search the parameters ``keys`` of ``scenario`` that best match an observed map.

    Parameters
    ----------
    scenario : Scenario
        The scenario; it is run from its start to ``when`` (whatever its duration).
    spec : app.scenario.SeedMapSpec
        The observed map and how to read it.
    keys : list of str
        The parameters, as from :func:`fit_keys`.
    when : datetime
        The observed time (without a zone: in the zone of the scenario's start).
    ranges : dict, optional
        ``key -> (lo, hi)`` in SI units; :func:`default_range` for keys not given.
    metric : {"iou", "displacement"}
        Maximise the IoU, or minimise the mean front displacement.
    cells : int, optional
        Cells of the search grid (default: half the scenario's, at least 40).
    evaluations : int
        Runs on the search grid, corners included.
    on_run : callable, optional
        Called as ``on_run(kind, values, skill)`` after each run (kind ``"corner"``,
        ``"search"`` or ``"confirm"``).

    Returns
    -------
    Calibration
        The best values, their scores, the corners and every run.

    Raises
    ------
    ScenarioError, AppError, gis.GISError, solver.SolverError
        On a time not after the start, too few evaluations, a map that covers no water,
        or a scenario that cannot be built.
    """
    if metric not in ("iou", "displacement"):
        raise ScenarioError(f"--metric {metric!r}; use iou or displacement")
    start = start_time(scenario)
    t_obs = seconds_after(start, when)
    if t_obs <= 0:
        raise ScenarioError(
            f"the observed time {when.isoformat()} is not after the "
            f"scenario's start ({start.isoformat()}); give a later --time"
        )
    ranges = {k: (ranges or {}).get(k) or default_range(scenario, k) for k in keys}
    corners = list(itertools.product((0.0, 1.0), repeat=len(keys)))
    if evaluations < len(corners) + len(keys) + 2:
        raise ScenarioError(
            f"--evaluations {evaluations} is too few to fit {len(keys)} "
            f"parameters; give at least {len(corners) + len(keys) + 2}"
        )
    full = _full_cells(scenario)
    search = GridSpec(
        cells=min(full, max(40, full // 2)) if cells is None else cells,
        margin=scenario.grid.margin,
    )
    lo = np.array([ranges[k][0] for k in keys])
    span = np.array([ranges[k][1] for k in keys]) - lo
    runs = _Runs(scenario, spec, t_obs)
    done: list[tuple[dict[str, float], Skill]] = []
    seen: dict[tuple, float] = {}
    grids = {}

    def run(u, kind: str) -> float:
        u = np.clip(np.asarray(u, float), 0.0, 1.0)
        token = tuple(np.round(u, 9))
        if token not in seen:
            values = dict(zip(keys, (lo + u * span).tolist(), strict=True))
            skill, grids["search"] = runs.skill(values, search)
            done.append((values, skill))
            seen[token] = _objective(metric, skill)
            if on_run is not None:
                on_run(kind, values, skill)
        return seen[token]

    for corner in corners:
        run(corner, "corner")
    centre = np.full(len(keys), 0.5)
    simplex = np.vstack([centre, centre + 0.25 * np.eye(len(keys))])
    minimize(
        run,
        centre,
        args=("search",),
        method="Nelder-Mead",
        bounds=[(0.0, 1.0)] * len(keys),
        options={
            "maxfev": evaluations - len(corners),
            "xatol": 2e-3,
            "fatol": 1e-4,
            "initial_simplex": simplex,
        },
    )
    best, best_skill = min(done, key=lambda item: _objective(metric, item[1]))
    confirmed, grids["full"] = runs.skill(best, scenario.grid)
    if on_run is not None:
        on_run("confirm", best, confirmed)
    return Calibration(
        keys=keys,
        ranges=ranges,
        metric=metric,
        best=best,
        search_skill=best_skill,
        confirmed_skill=confirmed,
        corners=done[: len(corners)],
        evaluations=done,
        search_grid=grids["search"],
        full_grid=grids["full"],
        time=start + timedelta(seconds=t_obs),
    )


_HEADER = re.compile(r"^\s*\[\s*([A-Za-z0-9_-]+)\s*\]\s*(?:#.*)?$")
_ANY_HEADER = re.compile(r"^\s*\[")


def _set_key(lines: list[str], section: str, key: str, value: str, comment: str) -> None:
    """Set ``key = value`` in ``[section]`` of a TOML file's lines (added when missing)."""
    line = f"{key} = {value}" + (f"  # {comment}" if comment else "")
    heads = [
        k
        for k, text in enumerate(lines)
        if (match := _HEADER.match(text)) and match.group(1) == section
    ]
    if not heads:
        lines.extend(["", f"[{section}]", line])
        return
    head = heads[0]
    end = next((k for k in range(head + 1, len(lines)) if _ANY_HEADER.match(lines[k])), len(lines))
    pattern = re.compile(rf"^\s*{re.escape(key)}\s*=")
    for k in range(head + 1, end):
        if pattern.match(lines[k]):
            lines[k] = line
            return
    lines.insert(head + 1, line)


def _toml_value(key: str, value: float, written: object) -> str:
    """``value`` for the TOML file: in the unit ``written`` used, else a bare SI number."""
    dimension = _dimension(key)
    if dimension is not None and isinstance(written, str):
        match = re.fullmatch(r"\s*[-+0-9.eE]+\s*(.+?)\s*", written)
        if match:
            unit = match.group(1)
            try:
                factor = units.parse(f"1 {unit}", dimension)
            except ScenarioError:
                factor = None
            if factor:
                return json.dumps(f"{value / factor:.6g} {unit}")
    return f"{value:.6g}"


def scenario_text_with(
    text: str,
    values: dict[str, float],
    *,
    source: str,
    base: Path,
    out_dir: Path,
) -> str:
    """Return a scenario file's text with ``values`` set and its file names kept valid.

    Parameters
    ----------
    text : str
        The scenario file's text.
    values : dict
        ``"section.key" -> value`` in SI units.
    source : str
        The file's name, for messages.
    base : pathlib.Path
        The folder the file's relative names are relative to.
    out_dir : pathlib.Path
        Where the new text will be written: relative file names are rewritten to be
        relative to it.

    Returns
    -------
    str
        The new text; each set key's line says the value it replaced.

    Raises
    ------
    AppError
        When the new text does not read back with the fitted values (a key written as a
        dotted key or an inline table, which this line editor does not change).
    """
    data = tomllib.loads(text)
    lines = text.splitlines()
    for key, value in values.items():
        section, name = key.split(".")
        written = data.get(section, {}).get(name) if isinstance(data.get(section), dict) else None
        old = "" if written is None else f"was {json.dumps(written)}; "
        _set_key(
            lines,
            section,
            name,
            _toml_value(key, value, written),
            f"{old}fitted by bloomfront calibrate",
        )
    if base.resolve() != out_dir.resolve():
        for section, cls in SCENARIO_SECTIONS.items():
            table = data.get(section)
            if not isinstance(table, dict):
                continue
            for f in dataclasses.fields(cls):
                raw = table.get(f.name)
                if f.metadata.get("kind") != "path" or not isinstance(raw, str):
                    continue
                if Path(raw).expanduser().is_absolute():
                    continue
                moved = os.path.relpath((base / raw).resolve(), out_dir.resolve())
                _set_key(lines, section, f.name, json.dumps(Path(moved).as_posix()), "")
    new = "\n".join(lines) + "\n"
    try:
        check = parse_scenario(tomllib.loads(new), source=source, base=out_dir)
    except (tomllib.TOMLDecodeError, ScenarioError):
        check = None
    for key, value in values.items():
        got = None if check is None else _value_of(check, key)
        if got is None or not math.isclose(got, value, rel_tol=1e-5, abs_tol=1e-12):
            raise AppError(
                f"{source}: cannot set {key} in its text (written as a dotted key "
                f"or an inline table?); set it to {value:.6g} by hand"
            )
    return new


def _skill_json(skill: Skill) -> dict:
    return dataclasses.asdict(skill)


def calibration_json(result: Calibration, scenario: Path, observed: Path, best: Path) -> dict:
    """Return what ``calibration.json`` holds (values in SI units)."""
    return {
        "format": "bloomfront-calibration",
        "version": 1,
        "scenario": str(scenario),
        "observed": str(observed),
        "time": result.time.isoformat(),
        "metric": result.metric,
        "fit": result.keys,
        "units": {
            k: {"speed": "m/s", "length": "m", "time": "s"}.get(_dimension(k) or "", "1")
            for k in result.keys
        },
        "ranges": {k: list(v) for k, v in result.ranges.items()},
        "best": result.best,
        "search": {
            **result.search_grid,
            "score": result.score(result.search_skill),
            "skill": _skill_json(result.search_skill),
            "evaluations": len(result.evaluations),
        },
        "confirmed": {
            **result.full_grid,
            "score": result.score(result.confirmed_skill),
            "skill": _skill_json(result.confirmed_skill),
        },
        "corners": [{"values": v, "score": result.score(s)} for v, s in result.corners],
        "runs": [{"values": v, "skill": _skill_json(s)} for v, s in result.evaluations],
        "best_scenario": best.name,
    }


def _values_text(values: dict[str, float]) -> str:
    return ", ".join(f"{k} = {_shown(k, v)}" for k, v in values.items())


def _score_text(metric: str, skill: Skill) -> str:
    if metric == "iou":
        return f"IoU {skill.iou:.3f}"
    d = skill.displacement_mean_km
    return "no front" if d is None else f"front displacement {d:.3f} km"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the arguments of ``bloomfront calibrate`` to its parser."""
    p.add_argument("scenario", type=Path, metavar="SCENARIO.toml", help="scenario file")
    p.add_argument(
        "--observed",
        type=Path,
        required=True,
        metavar="MAP",
        help="observed bloom map: georeferenced picture, GeoJSON or Shapefile",
    )
    p.add_argument(
        "--fit",
        required=True,
        metavar="KEY,KEY",
        help="parameters to fit, such as growth.speed,drift.wind_factor",
    )
    p.add_argument(
        "--range",
        action="append",
        default=[],
        metavar="KEY=LO:HI",
        help="search range of a parameter, in its unit (default: half to twice "
        "the scenario's value); may be repeated",
    )
    p.add_argument(
        "--metric",
        choices=("iou", "displacement"),
        default="iou",
        help="maximise the IoU (default) or minimise the mean front displacement",
    )
    p.add_argument(
        "--cells",
        type=int,
        metavar="N",
        help="grid cells while searching (default: half the scenario's, >= 40)",
    )
    p.add_argument(
        "--evaluations",
        type=int,
        default=40,
        metavar="N",
        help="runs while searching, corners included (default 40)",
    )
    p.add_argument(
        "--out",
        type=_folder,
        default=Path("bloomfront-out"),
        metavar="DIR",
        help="where calibration.json and the best scenario go (default ./bloomfront-out/)",
    )
    p.add_argument("--quiet", action="store_true", help="no line per run")
    add_map_arguments(p)
    p.set_defaults(handler=command)


def command(args: argparse.Namespace) -> int:
    """Run ``bloomfront calibrate``: search, print, write the results; return 0."""
    scenario = load_scenario(args.scenario)
    keys = fit_keys(scenario, args.fit)
    ranges = {}
    for text in args.range:
        key, lo, hi = _parse_range(scenario, keys, text)
        ranges[key] = (lo, hi)
    if args.cells is not None and not 16 <= args.cells <= 4000:
        raise ScenarioError(f"--cells {args.cells} must be 16 to 4000")
    spec = map_spec(args.observed, args)
    when = parse_time(args.time) if args.time is not None else map_time(args.observed)
    if when is None:
        raise AppError(
            f"{args.observed}: the observed map has no time; give it with --time, "
            "such as --time 2021-05-30T20:00:00+08:00"
        )
    text = args.scenario.read_text(encoding="utf-8")
    best_path = args.out / f"{args.scenario.stem}_calibrated.toml"

    def report(kind: str, values: dict[str, float], skill: Skill) -> None:
        if not args.quiet and kind != "confirm":
            print(
                f"bloomfront: {kind:<6} {_values_text(values)}: {_score_text(args.metric, skill)}",
                flush=True,
            )

    result = calibrate(
        scenario,
        spec,
        keys,
        when=when,
        ranges=ranges,
        metric=args.metric,
        cells=args.cells,
        evaluations=args.evaluations,
        on_run=report,
    )
    best_text = scenario_text_with(
        text,
        result.best,
        source=str(args.scenario),
        base=args.scenario.resolve().parent,
        out_dir=args.out,
    )
    doc = calibration_json(result, args.scenario, args.observed, best_path)
    try:
        args.out.mkdir(parents=True, exist_ok=True)
        write_text(args.out / CALIBRATION_FILE, json.dumps(doc, indent=1) + "\n")
        write_text(best_path, best_text)
    except OSError as error:
        where = error.filename or args.out
        raise AppError(
            f"cannot write {str(where)!r}: {error.strerror or error}; choose a "
            "folder you can write to with --out"
        ) from None
    print(
        f"bloomfront: corners of the ranges ({result.search_grid['shape'][1]} x "
        f"{result.search_grid['shape'][0]} grid):"
    )
    for values, skill in result.corners:
        print(f"  {_values_text(values)}: {_score_text(args.metric, skill)}")
    print(
        f"bloomfront: best {_values_text(result.best)}: "
        f"{_score_text(args.metric, result.search_skill)} on the search grid, "
        f"{_score_text(args.metric, result.confirmed_skill)} on the scenario's "
        f"{result.full_grid['shape'][1]} x {result.full_grid['shape'][0]} grid "
        f"({len(result.evaluations)} runs)"
    )
    print(f"bloomfront: wrote {args.out / CALIBRATION_FILE} and {best_path}")
    return 0

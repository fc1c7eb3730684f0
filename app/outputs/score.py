"""Skill of a run against an observed bloom map: overlap scores and front displacement.

``bloomfront score RUN_DIR OBSERVED`` reads a run folder (its ``run.json`` and
``phi/phi_NNNN.vti``), takes the run's state at the observed map's time (phi linear in time
between the two output times around it) and compares it, over the water of the run's grid,
with the observed map read as ``[seed_map]`` reads one (:func:`gis.bloom.read_bloom_phi`:
a georeferenced picture, a GeoJSON or a Shapefile of the bloom). The same scores for
persistence (the run's starting state held unchanged) are given beside them.

The scores (M: the modelled region phi <= 0, O: the observed one, |.| an area):

- IoU, the Figure of Merit in Space: |M and O| / |M or O|;
- POD, probability of detection: |M and O| / |O|;
- FAR, false-alarm ratio: |M not O| / |M|;
- bias: |M| / |O|;
- front displacement: the mean and the 90th percentile of the distance from the observed
  front to the modelled front, in km.

Areas are measured with sub-cell accuracy, as the run's ``area.csv`` measures them (the
phi = 0 contour, :func:`app.export.covered_polygons`); M and O is the region
max(phi_M, phi_O) <= 0 and M or O the region min(phi_M, phi_O) <= 0. The observed front is
sampled every half cell along the observed map's phi = 0 contour, on water only: where a
bloom reaches the shore, the shore is its edge, not a front, so both fields are continued
into the land (each land point takes its nearest water point's value) before contouring,
and observed front points on land are dropped. The distance of each observed front point
to the modelled front is the model's signed distance to its own phi = 0 contour there, in
magnitude, measured exactly to the contour's segments: the solver's phi is a distance only
within a band a few cells wide, and a forecast can be farther off than that.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import asdict, dataclass
from datetime import datetime, timedelta
from pathlib import Path

import contourpy
import numpy as np
import pyvista as pv
from scipy import ndimage

import gis
from app import units
from app._atomic import add_to_manifest, write_text
from app.cli import _folder
from app.errors import AppError, ScenarioError
from app.export import covered_polygons, ring_area
from app.outputs.points import front_distance
from app.outputs.results import RUN_JSON
from app.scenario import SeedMapSpec
from gis.bloom import read_bloom_phi

__all__ = [
    "SCORE_FILE",
    "RunFolder",
    "Skill",
    "add_arguments",
    "add_map_arguments",
    "command",
    "compare",
    "front_lines",
    "map_spec",
    "map_time",
    "observed_phi",
    "parse_time",
    "read_run",
    "score_run",
    "score_table",
    "seconds_after",
]

#: What ``bloomfront score`` writes into the run folder.
SCORE_FILE = "score.json"
#: Observed front points per cell along the front.
_POINTS_PER_CELL = 2
#: Point-segment pairs measured at once (bounds the memory to some 100 MB).
_PAIRS = 4_000_000


@dataclass(frozen=True)
class RunFolder:
    """A run folder as ``bloomfront run`` writes it (see ``run.json``).

    Attributes
    ----------
    path : pathlib.Path
        The folder.
    name : str
        The run's name.
    start : datetime
        The simulated clock at time 0.
    projection : gis.Projection
        The grid's metres to lon/lat.
    shape : tuple of int
        ``(ny, nx)`` of the grid.
    spacing : tuple of float
        ``(dx, dy)`` in metres.
    origin : tuple of float
        ``(x, y)`` of point ``[0, 0]`` in metres.
    times_s : numpy.ndarray
        The output times in seconds.
    phi_files : tuple of pathlib.Path
        The phi file of each output time.
    solid : numpy.ndarray
        bool (ny, nx), True on land.
    """

    path: Path
    name: str
    start: datetime
    projection: gis.Projection
    shape: tuple[int, int]
    spacing: tuple[float, float]
    origin: tuple[float, float]
    times_s: np.ndarray
    phi_files: tuple[Path, ...]
    solid: np.ndarray

    def seconds_at(self, when: datetime) -> float:
        """Return the run's time in seconds at the clock time ``when``.

        A time without a zone is taken in the zone of the run's start.

        Raises
        ------
        AppError
            When ``when`` is before the start or after the end of the run.
        """
        t = seconds_after(self.start, when)
        end = float(self.times_s[-1])
        if not -1e-6 <= t <= end + 1e-6:
            last = self.start + timedelta(seconds=end)
            raise AppError(
                f"{when.isoformat()} is outside the run {self.path} (from "
                f"{self.start.isoformat()} to {last.isoformat()}); give a --time within it"
            )
        return min(max(t, 0.0), end)

    def phi(self, index: int) -> np.ndarray:
        """Return phi (float64, (ny, nx)) of output ``index``."""
        return _read_vti(self.phi_files[index], self.shape)[0]

    def phi_at(self, t: float) -> np.ndarray:
        """Return phi at ``t`` seconds: linear in time between the output times around it."""
        times = self.times_s
        k = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, max(len(times) - 2, 0)))
        if len(times) == 1 or t <= times[k]:
            return self.phi(k)
        w = (t - times[k]) / (times[k + 1] - times[k])
        if w >= 1.0:
            return self.phi(k + 1)
        return (1.0 - w) * self.phi(k) + w * self.phi(k + 1)


def _not_a_run(path: Path, why: str) -> AppError:
    return AppError(
        f"{path}: {why}; give the output folder of 'bloomfront run' (it holds run.json)"
    )


def _read_vti(path: Path, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(phi, solid)`` of a run's phi file, checked against the grid's shape."""
    if not path.is_file():
        raise AppError(f"{path}: the run's phi file is missing; run the case again")
    try:
        grid = pv.read(path)
        phi = np.asarray(grid.point_data["phi"], dtype=float)
        solid = np.asarray(grid.point_data["solid"]).astype(bool)
    except (KeyError, ValueError, OSError):
        raise AppError(f"{path}: not a phi file of bloomfront (no phi and solid)") from None
    if phi.size != shape[0] * shape[1] or tuple(grid.dimensions[:2]) != shape[::-1]:
        raise AppError(f"{path}: its grid is not the {shape[1]} x {shape[0]} of run.json")
    return phi.reshape(shape), solid.reshape(shape)


def read_run(path: str | Path) -> RunFolder:
    """Read a run folder's ``run.json`` and its land mask.

    Parameters
    ----------
    path : str or pathlib.Path
        The folder ``bloomfront run`` wrote.

    Returns
    -------
    RunFolder
        The run's grid, clock, projection and phi files.

    Raises
    ------
    AppError
        When the folder is not a run folder, ``run.json`` is malformed or a phi file is
        missing or of another grid.
    """
    path = Path(path)
    if not path.is_dir():
        raise _not_a_run(path, "no such folder")
    try:
        doc = json.loads((path / RUN_JSON).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise _not_a_run(path, "no run.json") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise _not_a_run(path, f"cannot read run.json ({error})") from None
    if not isinstance(doc, dict) or doc.get("format") != "bloomfront-run":
        raise _not_a_run(path, "run.json is not a bloomfront run description")
    if doc.get("version") != 1:
        raise AppError(
            f"{path}/run.json: version {doc.get('version')!r} is not one this "
            "bloomfront reads (1); score it with the bloomfront that wrote it"
        )
    try:
        grid = doc["grid"]
        ny, nx = (int(v) for v in grid["shape"])
        dx, dy = (float(v) for v in grid["spacing"])
        x0, y0 = (float(v) for v in grid["origin"])
        times = np.array([float(t) for t in doc["times_s"]])
        files = tuple(path / str(name) for name in doc["phi"])
        projection = gis.Projection(
            float(doc["projection"]["lon0"]), float(doc["projection"]["lat0"])
        )
        start = datetime.fromisoformat(doc["start"])
        name = str(doc.get("name", path.name))
    except (KeyError, TypeError, ValueError) as error:
        raise _not_a_run(path, f"run.json is malformed ({error})") from None
    if len(times) == 0 or len(files) != len(times) or np.any(np.diff(times) <= 0):
        raise _not_a_run(path, "run.json needs one phi file per increasing output time")
    _, solid = _read_vti(files[0], (ny, nx))
    return RunFolder(
        path, name, start, projection, (ny, nx), (dx, dy), (x0, y0), times, files, solid
    )


def seconds_after(start: datetime, when: datetime) -> float:
    """Return the seconds from ``start`` to ``when``; a time without a zone is in the other's."""
    if when.tzinfo is None and start.tzinfo is not None:
        when = when.replace(tzinfo=start.tzinfo)
    elif when.tzinfo is not None and start.tzinfo is None:
        start = start.replace(tzinfo=when.tzinfo)
    return (when - start).total_seconds()


def parse_time(text: str, name: str = "--time") -> datetime:
    """Read an ISO 8601 date and time, such as ``2021-05-30T20:00:00+08:00``.

    Raises
    ------
    ScenarioError
        Naming ``name`` and the text, when it is not one.
    """
    try:
        return datetime.fromisoformat(text.strip())
    except (AttributeError, ValueError):
        raise ScenarioError(
            f"{name} {text!r} is not an ISO 8601 date and time; write it such as "
            "2021-05-30T20:00:00+08:00"
        ) from None


def map_time(path: str | Path) -> datetime | None:
    """Return the time of an observed map, when the map says it.

    A GeoJSON map says it in its features' ``time`` property (ISO 8601), as a run's
    ``fronts.geojson`` writes it; pictures and Shapefiles do not.

    Raises
    ------
    AppError
        When the features carry more than one time (the map would mix several states).
    """
    path = Path(path)
    if path.suffix.lower() not in (".geojson", ".json"):
        return None
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None  # reading the map says what is wrong with it
    features = doc.get("features", []) if isinstance(doc, dict) else []
    if isinstance(doc, dict) and doc.get("type") == "Feature":
        features = [doc]
    found = set()
    for feature in features if isinstance(features, list) else []:
        props = feature.get("properties") if isinstance(feature, dict) else None
        if isinstance(props, dict) and isinstance(props.get("time"), str):
            found.add(props["time"])
    if len(found) > 1:
        raise AppError(
            f"{path}: its features are of {len(found)} different times; give a map of one "
            "time (the features of one time of fronts.geojson, say)"
        )
    return parse_time(found.pop(), f"{path}: time") if found else None


def observed_phi(
    spec: SeedMapSpec,
    projection: gis.Projection,
    shape: tuple[int, int],
    spacing: tuple[float, float],
    origin: tuple[float, float],
    solid: np.ndarray,
) -> np.ndarray:
    """Return the signed distance (metres, negative inside) of an observed map on a grid.

    The map is read and cleaned as a ``[seed_map]`` is (:func:`gis.bloom.read_bloom_phi`).

    Parameters
    ----------
    spec : app.scenario.SeedMapSpec
        The map file and how to read it (crs, world file, threshold, colormap, min_patch).
    projection, shape, spacing, origin, solid
        The grid.

    Returns
    -------
    numpy.ndarray
        float64 (ny, nx), positive on land.

    Raises
    ------
    AppError, gis.GISError
        When the file is missing or unreadable, or the map covers no water of the grid.
    """
    if not spec.file.is_file():
        raise AppError(f"observed bloom map {str(spec.file)!r} not found")
    start = read_bloom_phi(
        spec.file,
        projection,
        shape,
        spacing,
        origin,
        min_patch=spec.min_patch,
        threshold=spec.threshold,
        colormap=None if spec.colormap.lower() == "none" else spec.colormap,
        crs=spec.crs,
        world_file=spec.world_file,
        solid=solid,
    )
    if not (start.phi <= 0).any():
        raise AppError(
            f"{spec.file}: the observed map covers no water of the run's grid; check its "
            "world file and --crs, lower --threshold or give a smaller --min-patch"
        )
    return start.phi


@dataclass(frozen=True)
class Skill:
    """The scores of one forecast against an observed map.

    Attributes
    ----------
    iou : float
        Intersection over union (Figure of Merit in Space), 0 to 1.
    pod : float
        Probability of detection: the part of the observed bloom the forecast covers.
    far : float or None
        False-alarm ratio: the part of the forecast bloom not observed; None when the
        forecast has no bloom.
    bias : float
        Forecast area over observed area.
    area_km2 : float
        The forecast's covered area.
    displacement_mean_km, displacement_p90_km : float or None
        Mean and 90th percentile of the distance from the observed front to the forecast
        front; None when either has no front on the water.
    """

    iou: float
    pod: float
    far: float | None
    bias: float
    area_km2: float
    displacement_mean_km: float | None
    displacement_p90_km: float | None


def _area(phi: np.ndarray, solid: np.ndarray, spacing, origin) -> float:
    """Return the area of phi <= 0 on water in m^2, as area.csv measures it."""
    polygons = covered_polygons(phi, solid, spacing, origin)
    return sum(ring_area(ring) for polygon in polygons for ring in polygon)


def _finite(phi: np.ndarray, spacing, shape) -> np.ndarray:
    """Return phi with +/-inf (no bloom, or all bloom) held at the grid's extent."""
    extent = math.hypot(shape[1] * spacing[0], shape[0] * spacing[1])
    return np.clip(np.asarray(phi, dtype=float), -extent, extent)


def front_lines(phi: np.ndarray, solid: np.ndarray, spacing, origin) -> list[np.ndarray]:
    """Return the phi = 0 contour of a field continued into the land, as polylines.

    Each land point takes the value of its nearest water point, so that a patch reaching
    the shore has no contour along it.

    Parameters
    ----------
    phi : numpy.ndarray
        Level set (ny, nx), negative inside.
    solid : numpy.ndarray
        bool (ny, nx), True on land (not all of it).
    spacing, origin : tuple of float
        The grid's ``(dx, dy)`` and point ``[0, 0]`` in metres.

    Returns
    -------
    list of numpy.ndarray
        Polylines, each (n, 2) of x, y in metres.
    """
    solid = np.asarray(solid, dtype=bool)
    if solid.any():
        _, (jj, ii) = ndimage.distance_transform_edt(solid, return_indices=True)
        phi = phi[jj, ii]
    ny, nx = phi.shape
    x = origin[0] + spacing[0] * np.arange(nx)
    y = origin[1] + spacing[1] * np.arange(ny)
    lines = contourpy.contour_generator(x, y, phi, line_type="Separate").lines(0.0)
    return [line for line in lines if len(line) >= 2]


def _resample(lines: list[np.ndarray], step: float) -> np.ndarray:
    """Points every ``step`` metres along polylines (at the middles of equal pieces)."""
    points = [np.zeros((0, 2))]
    for line in lines:
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(line, axis=0).T))])
        if s[-1] <= 0:
            continue
        n = max(1, math.ceil(s[-1] / step))
        at = (np.arange(n) + 0.5) * (s[-1] / n)
        points.append(
            np.column_stack([np.interp(at, s, line[:, 0]), np.interp(at, s, line[:, 1])])
        )
    return np.concatenate(points)


def _on_water(points: np.ndarray, solid: np.ndarray, spacing, origin) -> np.ndarray:
    """Whether each point lies in a water cell (its nearest grid point is water)."""
    ny, nx = solid.shape
    i = np.clip(np.rint((points[:, 0] - origin[0]) / spacing[0]).astype(int), 0, nx - 1)
    j = np.clip(np.rint((points[:, 1] - origin[1]) / spacing[1]).astype(int), 0, ny - 1)
    return ~solid[j, i]


def _displacement(observed_points: np.ndarray, model_lines: list[np.ndarray]):
    """Mean and 90th percentile (km) of the distance from the points to the polylines."""
    if len(observed_points) == 0 or not model_lines:
        return None, None
    vertices = np.concatenate(model_lines)
    starts = np.cumsum([0] + [len(line) for line in model_lines[:-1]])
    segments = np.concatenate(
        [
            np.column_stack([k + np.arange(len(line) - 1), k + np.arange(1, len(line))])
            for k, line in zip(starts, model_lines, strict=True)
        ]
    )
    pieces = math.ceil(len(observed_points) * len(segments) / _PAIRS)
    distance = np.concatenate(
        [
            front_distance(vertices, segments, chunk[:, 0], chunk[:, 1])
            for chunk in np.array_split(observed_points, pieces)
        ]
    )
    return float(np.mean(distance)) / 1e3, float(np.percentile(distance, 90)) / 1e3


def compare(
    phi_model: np.ndarray,
    phi_observed: np.ndarray,
    solid: np.ndarray,
    spacing,
    origin,
) -> Skill:
    """Score a forecast's level set against an observed one on the same grid, over water.

    Parameters
    ----------
    phi_model, phi_observed : numpy.ndarray
        Level sets (ny, nx) in metres, negative inside; the observed one covers some water.
    solid : numpy.ndarray
        bool (ny, nx), True on land.
    spacing : float or tuple of float
        ``(dx, dy)`` in metres.
    origin : tuple of float
        ``(x, y)`` of point ``[0, 0]`` in metres.

    Returns
    -------
    Skill
        IoU, POD, FAR, bias, the forecast's area and the front displacement (see the
        module's notes for how each is measured).

    Raises
    ------
    AppError
        When the arrays do not match or the observed map covers no water.
    """
    solid = np.asarray(solid, dtype=bool)
    spacing = tuple(float(s) for s in np.broadcast_to(np.asarray(spacing, float), (2,)))
    if np.shape(phi_model) != solid.shape or np.shape(phi_observed) != solid.shape:
        raise AppError(
            f"compare: phi of shapes {np.shape(phi_model)} and "
            f"{np.shape(phi_observed)} on a grid of {solid.shape}"
        )
    model = _finite(phi_model, spacing, solid.shape)
    observed = _finite(phi_observed, spacing, solid.shape)
    a_model = _area(model, solid, spacing, origin)
    a_observed = _area(observed, solid, spacing, origin)
    if a_observed <= 0:
        raise AppError("compare: the observed map covers no water of the grid")
    both = _area(np.maximum(model, observed), solid, spacing, origin)
    either = _area(np.minimum(model, observed), solid, spacing, origin)
    step = min(spacing) / _POINTS_PER_CELL
    points = _resample(front_lines(observed, solid, spacing, origin), step)
    points = points[_on_water(points, solid, spacing, origin)]
    mean, p90 = _displacement(points, front_lines(model, solid, spacing, origin))
    return Skill(
        iou=both / either,
        pod=both / a_observed,
        far=1.0 - both / a_model if a_model > 0 else None,
        bias=a_model / a_observed,
        area_km2=a_model / 1e6,
        displacement_mean_km=mean,
        displacement_p90_km=p90,
    )


def score_run(run_dir: str | Path, spec: SeedMapSpec, when: datetime | None = None) -> dict:
    """Score a run and persistence against an observed map; write ``score.json``.

    Parameters
    ----------
    run_dir : str or pathlib.Path
        The run folder (with ``run.json``).
    spec : app.scenario.SeedMapSpec
        The observed map and how to read it.
    when : datetime, optional
        The observed time; by default the map's own (a GeoJSON's ``time`` property).

    Returns
    -------
    dict
        What ``score.json`` holds: the run, the map, the time, the observed area and the
        scores of the run (``"run"``) and of persistence (``"persistence"``).

    Raises
    ------
    AppError, gis.GISError
        When the folder is not a run, the map cannot be read or covers no water, the time
        is not given and not in the map, or it is outside the run, or ``score.json``
        cannot be written.
    """
    run = read_run(run_dir)
    if when is None:
        when = map_time(spec.file)
    if when is None:
        raise AppError(
            f"{spec.file}: the observed map has no time; give it with --time, "
            "such as --time 2021-05-30T20:00:00+08:00"
        )
    t = run.seconds_at(when)
    observed = observed_phi(spec, run.projection, run.shape, run.spacing, run.origin, run.solid)
    grid = (run.solid, run.spacing, run.origin)
    forecast = compare(run.phi_at(t), observed, *grid)
    persistence = compare(run.phi(0), observed, *grid)
    doc = {
        "format": "bloomfront-score",
        "version": 1,
        "run": run.name,
        "observed": str(spec.file),
        "time": (run.start + timedelta(seconds=t)).isoformat(),
        "time_s": t,
        "observed_area_km2": _area(_finite(observed, run.spacing, run.shape), *grid) / 1e6,
        "run_scores": asdict(forecast),
        "persistence_scores": asdict(persistence),
    }
    try:
        write_text(run.path / SCORE_FILE, json.dumps(doc, indent=1) + "\n")
        add_to_manifest(run.path, [SCORE_FILE])  # a rerun of the run removes it
    except OSError as error:
        raise AppError(
            f"cannot write {str(run.path / SCORE_FILE)!r}: "
            f"{error.strerror or error}; make the run folder writable"
        ) from None
    return doc


_ROWS = (
    ("IoU (FMS)", "iou"),
    ("POD", "pod"),
    ("FAR", "far"),
    ("bias", "bias"),
    ("area (km^2)", "area_km2"),
    ("front mean (km)", "displacement_mean_km"),
    ("front p90 (km)", "displacement_p90_km"),
)


def score_table(doc: dict) -> str:
    """Return the table that ``bloomfront score`` prints for a :func:`score_run` result."""
    hours = units.format_duration(doc["time_s"]) if doc["time_s"] > 0 else "0 s"
    lines = [
        f"bloomfront: {doc['run']} at {doc['time']} ({hours} after the start) against "
        f"{doc['observed']} ({doc['observed_area_km2']:.3g} km^2 observed)",
        f"  {'':<16} {'run':>10} {'persistence':>12}",
    ]
    for label, key in _ROWS:
        a, b = doc["run_scores"][key], doc["persistence_scores"][key]
        lines.append(f"  {label:<16} {_cell(a):>10} {_cell(b):>12}")
    return "\n".join(lines)


def _cell(value: float | None) -> str:
    return "-" if value is None else f"{value:.3f}"


def add_map_arguments(p: argparse.ArgumentParser) -> None:
    """Add the options that say how to read an observed map and when it was seen."""
    p.add_argument(
        "--time",
        metavar="ISO",
        help="observed time, such as 2021-05-30T20:00:00+08:00 (default: the "
        "map's own, a GeoJSON's time property)",
    )
    p.add_argument(
        "--crs", metavar="CRS", help="CRS of the map's world file or outline, such as EPSG:32651"
    )
    p.add_argument(
        "--world-file",
        type=Path,
        metavar="FILE",
        help="the picture's world file (default: beside it, .pgw)",
    )
    p.add_argument(
        "--threshold", type=float, metavar="X", help="bloom where the map's index is at least X"
    )
    p.add_argument(
        "--colormap",
        metavar="NAME",
        help='colormap of an index picture (default viridis; "none": a mask)',
    )
    p.add_argument(
        "--min-patch",
        metavar="LENGTH",
        help='clean the map at this length (default "500 m"; "0 m": not at all)',
    )


def map_spec(path: Path, args: argparse.Namespace) -> SeedMapSpec:
    """Return how to read the observed map ``path``, from :func:`add_map_arguments` options.

    Raises
    ------
    ScenarioError
        When ``--min-patch`` is not a length >= 0.
    """
    given = {
        "file": path,
        "crs": args.crs,
        "world_file": args.world_file,
        "threshold": args.threshold,
    }
    if args.colormap is not None:
        given["colormap"] = args.colormap
    if args.min_patch is not None:
        given["min_patch"] = units.parse(args.min_patch, "length", name="--min-patch")
        if not given["min_patch"] >= 0:
            raise ScenarioError(f"--min-patch {args.min_patch!r} must be a length >= 0 m")
    return SeedMapSpec(**given)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the arguments of ``bloomfront score`` to its parser."""
    p.add_argument(
        "run_dir", type=_folder, metavar="RUN_DIR", help="output folder of 'bloomfront run'"
    )
    p.add_argument(
        "observed",
        type=Path,
        metavar="OBSERVED",
        help="observed bloom map: georeferenced picture, GeoJSON or Shapefile",
    )
    add_map_arguments(p)
    p.set_defaults(handler=command)


def command(args: argparse.Namespace) -> int:
    """Run ``bloomfront score``: print the table, write ``score.json``; return 0."""
    spec = map_spec(args.observed, args)
    when = None if args.time is None else parse_time(args.time)
    doc = score_run(args.run_dir, spec, when)
    print(score_table(doc))
    print(f"bloomfront: wrote {args.run_dir / SCORE_FILE}")
    return 0

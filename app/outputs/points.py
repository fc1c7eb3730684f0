"""Watch points (water intakes, beaches): when the bloom reaches each, and for how long.

``--points FILE.csv`` (columns ``name,lon,lat``) or ``[[points]]`` tables name them; a run
writes ``points.csv``: ``name, lon, lat, first_arrival`` (ISO 8601, empty if never),
``first_arrival_h``, ``hours_covered``, ``covered_at_end`` and ``front_distance_km``, the
signed distance from the point to the nearest front at the end (negative inside a patch).
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import datetime, timedelta
from pathlib import Path

import numpy as np
from scipy import ndimage

import gis
import solver
from app.errors import ScenarioError
from app.outputs.cover import CoverTracker
from app.scenario import PointSpec

__all__ = ["POINTS_HEADER", "WatchPoints", "front_distance", "points_csv", "read_points"]

#: Columns of points.csv.
POINTS_HEADER = ("name", "lon", "lat", "first_arrival", "first_arrival_h", "hours_covered",
                 "covered_at_end", "front_distance_km")


def read_points(path: str | Path) -> tuple[PointSpec, ...]:
    """Read watch points from a CSV file with the columns ``name,lon,lat``.

    Parameters
    ----------
    path : str or pathlib.Path
        The file; a header row naming the columns is required, other columns are ignored.

    Returns
    -------
    tuple of PointSpec
        The points, in the file's order.

    Raises
    ------
    ScenarioError
        When the file cannot be read, lacks a column, or a row has no name or a lon/lat
        that is not a number in range; the message names the file and the row.
    """
    path = Path(path)
    try:
        with path.open(newline="", encoding="utf-8-sig") as handle:
            rows = list(csv.reader(handle))
    except FileNotFoundError:
        raise ScenarioError(f"watch points file {str(path)!r} not found") from None
    except (OSError, UnicodeDecodeError) as error:
        reason = getattr(error, "strerror", None) or str(error)
        raise ScenarioError(f"cannot read watch points file {str(path)!r}: {reason}; "
                            "save it as UTF-8 CSV with the columns name,lon,lat") from None
    rows = [r for r in rows if any(c.strip() for c in r)]
    header = [c.strip().lower() for c in rows[0]] if rows else []
    missing = [c for c in ("name", "lon", "lat") if c not in header]
    if missing:
        raise ScenarioError(f"{path}: no column {missing[0]!r}; the first row must name the "
                            "columns name,lon,lat")
    col = {c: header.index(c) for c in ("name", "lon", "lat")}
    points = []
    for number, row in enumerate(rows[1:], start=2):
        cells = {c: row[k].strip() if k < len(row) else "" for c, k in col.items()}
        try:
            lon, lat = float(cells["lon"]), float(cells["lat"])
        except ValueError:
            lon = lat = math.nan
        if not cells["name"] or not (math.isfinite(lon) and math.isfinite(lat)):
            raise ScenarioError(f"{path}, row {number}: needs a name and lon, lat in degrees "
                                f"(got {','.join(row)!r})")
        try:
            points.append(PointSpec(name=cells["name"], lon=lon, lat=lat))
        except ScenarioError as error:
            raise ScenarioError(f"{path}, row {number}: {error}") from None
    if not points:
        raise ScenarioError(f"{path}: no watch points below the header row")
    names = [p.name for p in points]
    twice = next((n for n in names if names.count(n) > 1), None)
    if twice is not None:
        raise ScenarioError(f"{path}: two rows are named {twice!r}; name each point once")
    return tuple(points)


def front_distance(front_points: np.ndarray, lines: np.ndarray, x, y) -> np.ndarray:
    """Return the unsigned distance from points to the nearest segment of a front.

    Parameters
    ----------
    front_points : ndarray (n, 2)
        The front's vertices in metres.
    lines : ndarray (m, 2)
        Vertex indices of its segments.
    x, y : array_like
        The points in metres.

    Returns
    -------
    ndarray
        Distances in metres (``inf`` when the front has no segment).
    """
    px, py = np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float))
    if len(lines) == 0:
        return np.full(px.shape, np.inf)
    a, b = front_points[lines[:, 0]], front_points[lines[:, 1]]
    ab = b - a
    length2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    rel = np.stack([px, py], axis=1)[:, None, :] - a[None, :, :]  # (points, segments, 2)
    s = np.clip(np.einsum("psk,sk->ps", rel, ab) / length2, 0.0, 1.0)
    gap = rel - s[..., None] * ab[None, :, :]
    return np.sqrt(np.min(np.einsum("psk,psk->ps", gap, gap), axis=1))


def _segments(front) -> tuple[np.ndarray, np.ndarray]:
    """Return the vertices (n, 2) and segments (m, 2) of a pyvista PolyData of lines."""
    points = np.asarray(front.points)[:, :2] if front.n_points else np.zeros((0, 2))
    cells = np.asarray(front.lines)
    pairs = []
    k = 0
    while k < len(cells):
        n = cells[k]
        ids = cells[k + 1 : k + 1 + n]
        pairs.extend(zip(ids[:-1], ids[1:], strict=True))
        k += n + 1
    return points, np.array(pairs, dtype=np.int64).reshape(-1, 2)


@dataclass
class WatchPoints:
    """Watch points placed on a simulation's grid, followed step by step.

    Build with :meth:`place`; call :meth:`update` after every solver step.

    Attributes
    ----------
    specs : tuple of PointSpec
        The points as given.
    x, y : ndarray
        Their positions in the grid's metres.
    tracker : CoverTracker
        Their first arrival and time covered.
    """

    specs: tuple[PointSpec, ...]
    x: np.ndarray
    y: np.ndarray
    tracker: CoverTracker

    @classmethod
    def place(cls, specs: Sequence[PointSpec], simulation: solver.Simulation,
              projection: gis.Projection, where: str = "watch point") -> WatchPoints:
        """Project the points onto the grid and start following them.

        Raises
        ------
        ScenarioError
            For a point outside the grid or on land, naming it.
        """
        specs = tuple(specs)
        lon = np.array([p.lon for p in specs], dtype=float)
        lat = np.array([p.lat for p in specs], dtype=float)
        x, y = projection.forward(lon, lat)
        domain = simulation.domain
        ny, nx = domain.shape
        dx, dy = domain.spacing
        ox, oy = domain.grid.origin[:2]
        i, j = (x - ox) / dx, (y - oy) / dy
        inside = (i >= 0) & (i <= nx - 1) & (j >= 0) & (j <= ny - 1)
        land = np.zeros(len(specs), dtype=bool)
        if inside.any():
            # on land where the shore's signed distance there is positive
            land[inside] = ndimage.map_coordinates(
                domain.water_distance, [j[inside], i[inside]], order=1) > 0.0
        for k, p in enumerate(specs):
            if not inside[k] or land[k]:
                what = "outside the lake's grid" if not inside[k] else "on land"
                raise ScenarioError(f"{where} {p.name!r} at {p.lon:g}, {p.lat:g} is {what}; "
                                    "move it onto the lake's water")
        return cls(specs, np.asarray(x), np.asarray(y), CoverTracker(simulation, x, y))

    def update(self, simulation: solver.Simulation) -> None:
        """Take in the step that brought ``simulation`` to its current time."""
        self.tracker.update(simulation)

    def end_distance(self, simulation: solver.Simulation) -> np.ndarray:
        """Return the signed distance (m) from each point to the nearest front (< 0 inside)."""
        points, lines = _segments(simulation.front())
        dist = front_distance(points, lines, self.x, self.y)
        return np.where(self.tracker.covered, -dist, dist)


def points_csv(points: WatchPoints, simulation: solver.Simulation, start: datetime) -> str:
    """Return the text of points.csv for the points at the simulation's current time."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(POINTS_HEADER)
    distance = points.end_distance(simulation)
    tracker = points.tracker
    for k, p in enumerate(points.specs):
        first = tracker.first[k]
        reached = np.isfinite(first)
        when = start + timedelta(seconds=float(first)) if reached else None
        writer.writerow([
            p.name, f"{p.lon:.6f}", f"{p.lat:.6f}",
            when.isoformat(timespec="seconds") if when else "",
            f"{first / 3600.0:.4f}" if reached else "",
            f"{tracker.covered_s[k] / 3600.0:.4f}",
            "true" if tracker.covered[k] else "false",
            f"{distance[k] / 1000.0:.4f}" if np.isfinite(distance[k]) else "",
        ])
    return out.getvalue()

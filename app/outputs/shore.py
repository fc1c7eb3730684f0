"""Shore impact: which stretches of shore the bloom reaches, when, and for how long.

The shore is the zero contour of the grid's signed distance to land
(:attr:`solver.Domain.water_distance`), cut into segments of about ``output.shore_segment``
length. It is sampled every half cell; each sample looks at the water half a cell off the
shore (the first row of water points), where a patch pressed onto the shore lies, and is
followed step by step (:class:`app.outputs.cover.CoverTracker`), so that first-reached times
and times covered do not depend on the output schedule.

- ``shore.csv``: one row per output time and segment: ``time_s, segment, lon, lat,
  covered_length_m`` (the length of the segment with bloom along it);
- ``shore.geojson``: the segments reached during the run, as LineStrings in lon/lat with
  ``first_reached`` (ISO 8601), ``first_reached_h``, ``hours_covered`` (the longest time
  any stretch of the segment was covered) and ``max_covered_length_m``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import datetime, timedelta

import contourpy
import numpy as np
from scipy import ndimage

import solver
from app.outputs.cover import CoverTracker

__all__ = ["SHORE_HEADER", "Shore", "shore_csv_rows", "shore_features"]

#: Columns of shore.csv.
SHORE_HEADER = ("time_s", "segment", "lon", "lat", "covered_length_m")


def _arc(line: np.ndarray) -> np.ndarray:
    """Arc length at each vertex of a polyline (k, 2)."""
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(line, axis=0).T))])


def _at(line: np.ndarray, arc: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Points of a polyline at arc lengths ``s``."""
    return np.column_stack([np.interp(s, arc, line[:, 0]), np.interp(s, arc, line[:, 1])])


def line_between(line: np.ndarray, s0: float, s1: float) -> np.ndarray:
    """Return the part of a polyline between arc lengths ``s0`` and ``s1``."""
    arc = _arc(line)
    inside = (arc > s0) & (arc < s1)
    return _at(line, arc, np.concatenate([[s0], arc[inside], [s1]]))


@dataclass
class Shore:
    """The lake's shore cut into segments, with samples followed through a run.

    Build with :meth:`follow`; call :meth:`update` after every solver step.

    Attributes
    ----------
    lines : list of ndarray
        Each segment's shore line (k, 2) in metres.
    midpoints : ndarray (m, 2)
        Each segment's middle point in metres.
    segment : ndarray (n,)
        The segment of each sample.
    length : ndarray (n,)
        Shore length each sample stands for, in metres.
    tracker : CoverTracker
        The samples' first cover and time covered.
    """

    lines: list[np.ndarray]
    midpoints: np.ndarray
    segment: np.ndarray
    length: np.ndarray
    tracker: CoverTracker

    @classmethod
    def follow(cls, simulation: solver.Simulation, segment_length: float) -> Shore:
        """Cut the simulation's shore into segments and start following them.

        Parameters
        ----------
        simulation : solver.Simulation
            The simulation at the start.
        segment_length : float
            Wanted length of a segment in metres; each closed or open shore line is cut
            into equal segments as near to it as a whole number allows.
        """
        domain = simulation.domain
        ny, nx = domain.shape
        dx, dy = domain.spacing
        ox, oy = domain.grid.origin[:2]
        h = min(dx, dy)
        wd = domain.water_distance
        gen = contourpy.contour_generator(ox + dx * np.arange(nx), oy + dy * np.arange(ny),
                                          wd, line_type="Separate")
        gy, gx = np.gradient(wd, dy, dx)
        lines, mids, where, seg, length = [], [], [], [], []
        for line in gen.lines(0.0) if domain.solid.any() else []:
            if len(line) < 2:
                continue
            arc = _arc(line)
            total = arc[-1]
            n = max(int(np.ceil(total / (0.5 * h))), 1)
            s = (np.arange(n) + 0.5) * total / n  # samples every half cell, about
            samples = _at(line, arc, s)
            pieces = max(int(round(total / segment_length)), 1)
            part = np.minimum((s / total * pieces).astype(int), pieces - 1)
            first = len(lines)
            for k in range(pieces):
                lines.append(line_between(line, k * total / pieces, (k + 1) * total / pieces))
            mids.append(_at(line, arc, (np.arange(pieces) + 0.5) * total / pieces))
            # half a cell into the water, against the gradient towards land
            coords = [(samples[:, 1] - oy) / dy, (samples[:, 0] - ox) / dx]
            nxv = ndimage.map_coordinates(gx, coords, order=1, mode="nearest")
            nyv = ndimage.map_coordinates(gy, coords, order=1, mode="nearest")
            norm = np.maximum(np.hypot(nxv, nyv), 1e-12)
            where.append(samples - 0.5 * h * np.column_stack([nxv, nyv]) / norm[:, None])
            seg.append(first + part)
            length.append(np.full(n, total / n))
        if where:
            points = np.concatenate(where)
            segment, length_m = np.concatenate(seg), np.concatenate(length)
        else:
            points, segment, length_m = np.zeros((0, 2)), np.zeros(0, int), np.zeros(0)
        tracker = CoverTracker(simulation, points[:, 0], points[:, 1])
        midpoints = np.concatenate(mids) if mids else np.zeros((0, 2))
        return cls(lines, midpoints, segment, length_m, tracker)

    def update(self, simulation: solver.Simulation) -> None:
        """Take in the step that brought ``simulation`` to its current time."""
        self.tracker.update(simulation)

    def covered_length(self) -> np.ndarray:
        """Return the length of each segment with bloom along it now, in metres."""
        return np.bincount(self.segment, weights=self.length * self.tracker.covered,
                           minlength=len(self.lines))

    def first_reached(self) -> np.ndarray:
        """Return the seconds at which each segment was first reached (``inf``: never)."""
        first = np.full(len(self.lines), np.inf)
        np.minimum.at(first, self.segment, self.tracker.first)
        return first

    def hours_covered(self) -> np.ndarray:
        """Return the longest time any stretch of each segment was covered, in hours."""
        most = np.zeros(len(self.lines))
        np.maximum.at(most, self.segment, self.tracker.covered_s)
        return most / 3600.0


def shore_csv_rows(shore: Shore, time_s: float, inverse: Callable) -> list[str]:
    """Return the rows of shore.csv for one output time (no header)."""
    lon, lat = inverse(shore.midpoints[:, 0], shore.midpoints[:, 1])
    covered = shore.covered_length()
    return [f"{time_s:.3f},{k},{lon[k]:.6f},{lat[k]:.6f},{covered[k]:.1f}"
            for k in range(len(shore.lines))]


def shore_features(shore: Shore, inverse: Callable, start: datetime,
                   max_covered: Sequence[float], digits: int = 7) -> list[dict]:
    """Return the segments reached during the run as GeoJSON LineString Features."""
    first = shore.first_reached()
    hours = shore.hours_covered()
    features = []
    for k in np.flatnonzero(np.isfinite(first)):
        lon, lat = inverse(shore.lines[k][:, 0], shore.lines[k][:, 1])
        coords = np.round(np.column_stack([lon, lat]), digits).tolist()
        features.append({
            "type": "Feature",
            "properties": {
                "segment": int(k),
                "first_reached": (start + timedelta(seconds=float(first[k]))).isoformat(
                    timespec="seconds"),
                "first_reached_h": round(float(first[k]) / 3600.0, 4),
                "hours_covered": round(float(hours[k]), 4),
                "max_covered_length_m": round(float(max_covered[k]), 1),
            },
            "geometry": {"type": "LineString", "coordinates": coords},
        })
    return features

"""What an ensemble writes: probabilities of cover and ranges of arrival times and areas.

In the output folder:

- ``probability/prob_0000.tif``, ...: P(covered), the share of members whose bloom covers
  each water point, per output time (float32 GeoTIFF, georeferenced as ``arrival.tif``);
- ``probability.nc``: the same series as CF-NetCDF (time, y, x, with lon/lat);
- ``arrival_p10.tif``, ``arrival_p50.tif``, ``arrival_p90.tif``: quantiles of the arrival
  time in hours, NaN where fewer than 10/50/90 % of the members arrive;
- ``points.csv`` (with watch points): ``name, lon, lat, p_reached, arrival_p10_h,
  arrival_p50_h, arrival_p90_h``;
- ``area.csv``: ``time_s, area_km2_mean, area_km2_p10, area_km2_p50, area_km2_p90``;
- ``ensemble.json``: members asked for and used, those left out and why, the seed and the
  perturbations, the output times;
- ``frames/frame_0000.png``, ...: the probability over the lake with its 10/50/90 %
  contours.

A quantile is the members' own value (numpy's ``inverted_cdf``): the p-quantile of the
arrival time is the earliest time by which at least a share p of the members arrive, so it
exists exactly where that share arrives, and it does not depend on the order of members.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from app._atomic import atomic_path, write_text
from app.case import Case
from app.ensemble.member import MemberBase, MemberResult
from app.outputs.arrival import ARRIVAL_DESCRIPTION, write_grid_tif
from app.outputs.netcdf import write_grid_series
from app.scenario import Scenario

__all__ = [
    "AREA_HEADER",
    "LAYER_LEVELS",
    "LAYER_TITLE",
    "POINTS_HEADER",
    "QUANTILES",
    "Statistics",
    "names",
    "quantiles",
    "show_probability",
    "statistics",
    "write",
]

#: The quantiles reported, as shares of the members.
QUANTILES = (0.1, 0.5, 0.9)
#: The drawn probability layer's title and contour levels.
LAYER_TITLE = "P(covered)"
LAYER_LEVELS = (0.1, 0.5, 0.9)
#: Columns of the ensemble's area.csv and points.csv.
AREA_HEADER = ("time_s", "area_km2_mean", "area_km2_p10", "area_km2_p50", "area_km2_p90")
POINTS_HEADER = (
    "name",
    "lon",
    "lat",
    "p_reached",
    "arrival_p10_h",
    "arrival_p50_h",
    "arrival_p90_h",
)
ENSEMBLE_JSON = "ensemble.json"


def names(count: int, points: bool, frames: bool) -> list[str]:
    """Return the files an ensemble of ``count`` output times writes (for the staging claim)."""
    out = [f"probability/prob_{k:04d}.tif" for k in range(count)]
    out += [f"arrival_p{round(100 * q)}.tif" for q in QUANTILES]
    out += ["probability.nc", "area.csv", ENSEMBLE_JSON] + (["points.csv"] if points else [])
    return out + ([f"frames/frame_{k:04d}.png" for k in range(count)] if frames else [])


def quantiles(values: np.ndarray, axis: int = 0) -> np.ndarray:
    """Return the :data:`QUANTILES` of ``values`` along ``axis``, NaN where not finite.

    ``values`` holds ``inf`` for a member that never arrives: a quantile that would be
    one of those is NaN (fewer than that share of the members arrive).
    """
    q = np.quantile(values, QUANTILES, axis=axis, method="inverted_cdf")
    return np.where(np.isfinite(q), q, np.nan)


@dataclass
class Statistics:
    """The ensemble's statistics.

    Attributes
    ----------
    members : list of int
        The members used.
    times : ndarray (nt,)
        Output times in seconds.
    probability : ndarray float32 (nt, ny, nx)
        P(covered) at each output time, NaN on land.
    arrival_h : ndarray float32 (3, ny, nx)
        The arrival time's :data:`QUANTILES` in hours, NaN where not reached by that share
        and on land.
    areas : ndarray (members, nt)
        Each member's covered area in m^2.
    area_mean : ndarray (nt,)
        Mean covered area in m^2.
    p_reached : ndarray (npoints,)
        Share of the members that reach each watch point.
    points_h : ndarray (3, npoints)
        The watch points' arrival quantiles in hours.
    """

    members: list[int]
    times: np.ndarray
    probability: np.ndarray
    arrival_h: np.ndarray
    areas: np.ndarray
    area_mean: np.ndarray
    p_reached: np.ndarray
    points_h: np.ndarray


def statistics(results: Sequence[MemberResult], base: MemberBase) -> Statistics:
    """Return the statistics of the members' results (in member order).

    Parameters
    ----------
    results : sequence of MemberResult
        At least one.
    base : MemberBase
        The shared set-up (grid, output times).

    Returns
    -------
    Statistics
        Probabilities and quantiles; the same results give the same numbers, in whatever
        order and wherever they were computed.
    """
    shape, solid = base.solid.shape, base.solid
    n = len(results)
    counts = np.zeros((len(base.times), *shape), dtype=np.int64)
    for r in results:
        for k in range(len(base.times)):
            counts[k] += r.covered_at(k, shape)
    probability = (counts / n).astype(np.float32)
    probability[:, solid] = np.nan
    arrival = np.stack([r.arrival for r in results]).astype(np.float64) / 3600.0
    arrival_h = quantiles(arrival).astype(np.float32)
    arrival_h[:, solid] = np.nan
    areas = np.stack([r.areas for r in results])
    first = np.stack([r.first for r in results])
    return Statistics(
        members=[r.member for r in results],
        times=np.asarray(base.times, dtype=float),
        probability=probability,
        arrival_h=arrival_h,
        areas=areas,
        area_mean=areas.mean(axis=0),
        p_reached=np.isfinite(first).mean(axis=0),
        points_h=quantiles(first / 3600.0),
    )


def _number(value: float, digits: int = 4) -> str:
    return f"{value:.{digits}f}" if np.isfinite(value) else ""


def _area_csv(stats: Statistics) -> str:
    km2 = stats.areas / 1e6
    q = quantiles(km2)
    rows = [",".join(AREA_HEADER)]
    for k, t in enumerate(stats.times):
        rows.append(
            ",".join(
                [
                    f"{t:g}",
                    _number(stats.area_mean[k] / 1e6, 6),
                    *(_number(q[i, k], 6) for i in range(len(QUANTILES))),
                ]
            )
        )
    return "\n".join(rows) + "\n"


def _points_csv(stats: Statistics, case: Case) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(POINTS_HEADER)
    for k, p in enumerate(case.points):
        writer.writerow(
            [
                p.name,
                f"{p.lon:.6f}",
                f"{p.lat:.6f}",
                f"{stats.p_reached[k]:.4f}",
                *(_number(stats.points_h[i, k]) for i in range(len(QUANTILES))),
            ]
        )
    return out.getvalue()


def _description(stats, case, scenario, failed, asked, prob_files) -> dict:
    spec = dataclasses.asdict(scenario.ensemble)
    spec["members"] = asked
    return {
        "format": "bloomfront-ensemble",
        "version": 1,
        "name": case.name,
        "start": case.start.isoformat(),
        "members": asked,
        "used": len(stats.members),
        "failed": [{"member": k, "error": text} for k, text in failed],
        "ensemble": {k: list(v) if isinstance(v, tuple) else v for k, v in spec.items()},
        "times_s": [float(t) for t in stats.times],
        "probability": prob_files,
        "projection": {"lon0": case.projection.lon0, "lat0": case.projection.lat0},
        "grid": {
            "shape": list(case.domain.shape),
            "spacing": [float(s) for s in case.domain.spacing],
            "origin": [float(o) for o in case.domain.origin],
        },
    }


def show_probability(scene, probability: np.ndarray) -> None:
    """Draw P(covered) over the lake as the ensemble's frames and viewer show it.

    Parameters
    ----------
    scene : app.scene.Scene
        Where to draw (its layer :data:`LAYER_TITLE`, updated in place).
    probability : ndarray (ny, nx)
        P(covered); points no member covers are left clear, and the contour lines
        follow the edge of those.
    """
    scene.show_layer(
        LAYER_TITLE,
        probability,
        clim=(0.0, 1.0),
        levels=LAYER_LEVELS,
        clear=~(probability > 0),
    )


def _frames(path: Callable[[str], Path], stats: Statistics, case: Case) -> None:
    """Render the probability at each output time over the lake."""
    import imageio.v3 as iio

    from app.scene import Scene

    clear = np.full(case.domain.shape, 2.0 * max(case.domain.spacing))  # no bloom texture
    with Scene(case, off_screen=True) as scene:
        for k, t in enumerate(stats.times):
            scene.update(phi=clear, time=float(t), area_m2=float(stats.area_mean[k]))
            show_probability(scene, stats.probability[k])
            target = path(f"frames/frame_{k:04d}.png")
            with atomic_path(target) as tmp:
                iio.imwrite(tmp, scene.screenshot(), extension=".png")


def write(
    path: Callable[[str], Path],
    stats: Statistics,
    case: Case,
    scenario: Scenario,
    failed: Sequence[tuple[int, str]],
    asked: int,
    *,
    frames: bool = True,
) -> None:
    """Write the ensemble's outputs.

    Parameters
    ----------
    path : callable
        Maps a name relative to the output folder to where to write it (the staging
        folder's :meth:`~app._atomic.Staging.path`).
    stats : Statistics
        What to write.
    case : Case
        The unperturbed case (grid, projection, start, watch points, drawing options).
    scenario : Scenario
        The scenario (its ``[ensemble]`` section goes into ensemble.json).
    failed : sequence of (int, str)
        Members left out and why.
    asked : int
        Members asked for.
    frames : bool, optional
        Render frames.
    """
    domain, projection = case.domain, case.projection
    grid = {"spacing": tuple(domain.spacing), "origin": tuple(domain.origin)}
    prob_files = [f"probability/prob_{k:04d}.tif" for k in range(len(stats.times))]
    for name, values in zip(prob_files, stats.probability, strict=True):
        write_grid_tif(
            path(name),
            values,
            crs=projection.crs,
            description="P(covered): share of the members covering the point",
            units="1",
            **grid,
        )
    for q, values in zip(QUANTILES, stats.arrival_h, strict=True):
        write_grid_tif(
            path(f"arrival_p{round(100 * q)}.tif"),
            values,
            crs=projection.crs,
            description=f"{ARRIVAL_DESCRIPTION}, {round(100 * q)} % of the members",
            units="h",
            **grid,
        )
    attrs = {"units": "1", "long_name": "probability of cover (share of the members)"}
    write_grid_series(
        path("probability.nc"),
        {"probability": (stats.probability, attrs)},
        projection=projection,
        times_s=stats.times,
        start=case.start,
        title=f"{case.name}: ensemble of {len(stats.members)} members",
        **grid,
    )
    write_text(path("area.csv"), _area_csv(stats))
    if case.points:
        write_text(path("points.csv"), _points_csv(stats, case))
    description = _description(stats, case, scenario, failed, asked, prob_files)
    write_text(path(ENSEMBLE_JSON), json.dumps(description, indent=1) + "\n")
    if frames:
        _frames(path, stats, case)

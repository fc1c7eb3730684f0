"""The run loop: advance a case to each output time, record results and render frames.

Everything is written into a hidden staging folder inside the output folder and moved into
place only when the whole run has succeeded, so a run that fails midway leaves nothing
half-written (and no mixture of old and new files). A run replaces only the files that
bloomfront wrote there (listed in the folder's hidden manifest, see :mod:`app._atomic`).

Outputs, in the output folder:

- ``frames/frame_0000.png``, ... one rendered frame per output time;
- ``area.csv``: ``time_s,time,area_m2,area_km2,percent_of_lake``, one row per output time;
- ``fronts.geojson``: a FeatureCollection, one Feature per output time (properties
  ``time_s``, ``time`` (ISO 8601), ``area_km2``, ``percent_of_lake``), the covered region
  phi <= 0 as a (Multi)Polygon in lon/lat with its holes;
- ``phi/phi_0000.vti``, ... and ``phi.pvd``: phi (and solid) at each output time, a series
  that ParaView opens; ``phi_final.vti``: phi at the end;
- the movie, when asked for;
- ``arrival.tif``, ``isochrones.geojson``, ``shore.csv``, ``shore.geojson``, ``points.csv``
  (with watch points) and ``run.json``: see :mod:`app.outputs.results`;
- ``bloomfront.log``: what the libraries said (warnings, VTK's messages), when anything.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import timedelta
from pathlib import Path

import numpy as np
import pyvista as pv
from tqdm import tqdm

from app import export
from app._atomic import Staging, write_text
from app.case import Case
from app.outputs.results import Results

__all__ = ["RunResult", "run_case", "snapshot"]

#: Seconds before the progress bar shows, so that a quick run prints nothing.
PROGRESS_DELAY_S = 0.5
#: The libraries' messages of a run (warnings, VTK's output), in the output folder.
LOG = "bloomfront.log"


def _planned(count: int, frames: bool) -> list[str]:
    """Return the files a run of ``count`` output times writes, checked before it starts."""
    names = [f"phi/phi_{k:04d}.vti" for k in range(count)]
    if frames:
        names += [f"frames/frame_{k:04d}.png" for k in range(count)]
    return names + ["area.csv", "fronts.geojson", "phi.pvd", "phi_final.vti", LOG]


@dataclass
class RunResult:
    """What a run wrote.

    Attributes
    ----------
    out_dir : pathlib.Path
        The output folder.
    times : numpy.ndarray
        Output times in seconds.
    areas : numpy.ndarray
        Covered area in m^2 at each output time.
    files : list of pathlib.Path
        Files and folders written (final paths).
    movie : pathlib.Path or None
        The movie, when one was written.
    reached : list of (str, float)
        Each watch point's name and the seconds at which the bloom first reached it
        (``inf`` when it never did).
    """

    out_dir: Path
    times: np.ndarray
    areas: np.ndarray
    files: list[Path] = field(default_factory=list)
    movie: Path | None = None
    reached: list[tuple[str, float]] = field(default_factory=list)


def snapshot(case: Case) -> pv.ImageData:
    """Return a copy of the case's grid at the current time.

    Parameters
    ----------
    case : Case
        The case; its simulation's ``phi`` and ``time`` are copied.

    Returns
    -------
    pyvista.ImageData
        Point data ``phi`` (float32) and ``solid`` (uint8); field data ``time_s`` and the
        georeference: ``crs_wkt`` (the grid's azimuthal equidistant CRS), ``centre_lonlat``
        (the projection's centre) and ``corners_lonlat`` (the grid's SW, SE, NE and NW
        corner points).
    """
    grid = pv.ImageData(
        dimensions=case.domain.grid.dimensions,
        spacing=case.domain.grid.spacing,
        origin=case.domain.grid.origin,
    )
    grid.point_data["phi"] = np.asarray(case.simulation.phi, dtype=np.float32).ravel()
    grid.point_data["solid"] = case.domain.solid.ravel().astype(np.uint8)
    grid.field_data["time_s"] = np.array([case.simulation.time])
    projection = case.projection
    if projection is not None:
        x0, x1, y0, y1 = grid.bounds[:4]
        lon, lat = projection.inverse(np.array([x0, x1, x1, x0]), np.array([y0, y0, y1, y1]))
        grid.field_data["crs_wkt"] = np.array([projection.crs.to_wkt()])
        grid.field_data["centre_lonlat"] = np.array([projection.lon0, projection.lat0])
        grid.field_data["corners_lonlat"] = np.column_stack([lon, lat])
    return grid


def _progress(total: float, quiet: bool):
    """Return a progress bar in simulated hours and the ``on_step`` callback that drives it."""
    bar = tqdm(
        total=total / 3600.0,
        desc="bloomfront",
        bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} h simulated "
        "[{elapsed}<{remaining}]",
        disable=quiet,
        leave=False,
        delay=PROGRESS_DELAY_S,
        dynamic_ncols=True,
    )

    def on_step(sim) -> None:
        bar.update(min(sim.time / 3600.0, bar.total) - bar.n)

    return bar, on_step


def run_case(
    case: Case,
    out_dir: str | Path,
    *,
    movie: str | Path | None = None,
    fps: float = 10,
    quiet: bool = False,
    frames: bool = True,
    on_output: Callable[[int, float], object] | None = None,
    overwrite: bool = False,
    log: Callable[[], str] | None = None,
) -> RunResult:
    """Advance ``case`` to each of its output times and write the results into ``out_dir``.

    Parameters
    ----------
    case : Case
        A case at time 0 (as from :func:`app.setup.build_case`).
    out_dir : str or pathlib.Path
        Output folder; created when missing. The files an earlier run wrote there are
        replaced (or removed, when this run does not write them again); no other file is.
    movie : str or pathlib.Path, optional
        Movie file (.mp4 or .gif) to write as well.
    fps : float, optional
        Frames per second of the movie.
    quiet : bool, optional
        No progress bar.
    frames : bool, optional
        Render PNG frames (and the movie); False writes only the results.
    on_output : callable, optional
        Called as ``on_output(index, time_s)`` after each output time is recorded.
    overwrite : bool, optional
        Replace files in the paths the run writes even when bloomfront did not write them
        (by default such files are refused before the run starts).
    log : callable, optional
        Returns the text of ``bloomfront.log`` (messages of the libraries), asked for when
        the run has finished; nothing is written when it is empty.

    Returns
    -------
    RunResult
        What was written.

    Raises
    ------
    OSError
        When the output folder cannot be created or written; the file named is the final
        one, never the hidden staging folder.
    AppError
        When the output folder holds files bloomfront did not write in the paths the run
        writes, and ``overwrite`` is not given.
    """
    out_dir = Path(out_dir)
    results = Results(case)  # places the watch points: refused before anything is written
    staging = Staging(out_dir, overwrite=overwrite)
    sim = case.simulation
    times = np.asarray(case.output_times, dtype=float)
    areas: list[float] = []
    features: list[dict] = []
    series: list[tuple[float, str]] = []
    bar, show = _progress(float(times[-1] - sim.time), quiet)

    def on_step(s) -> None:
        results.update(s)
        show(s)

    with contextlib.ExitStack() as stack:
        stack.callback(bar.close)
        stack.enter_context(staging.aborting())
        staging.claim(_planned(len(times), frames) + results.names())
        writer = None
        if frames:
            from app.frames import FrameWriter, check_movie_name
            from app.scene import Scene

            scene = stack.enter_context(Scene(case, off_screen=True))
            scene.watch = results.points
            # checked by its own name: the staged one is hidden and numbered
            target = None if movie is None else staging.elsewhere(check_movie_name(movie))
            writer = stack.enter_context(
                FrameWriter(scene, staging.path("frames"), movie=target, fps=fps)
            )
        for index, t in enumerate(times):
            if t > sim.time:
                sim.advance(float(t - sim.time), on_step=on_step)
            area = sim.covered_area()
            areas.append(area)
            results.record(float(t))
            polygons = export.covered_polygons(
                sim.phi, case.domain.solid, case.domain.spacing, case.domain.origin
            )
            features.append(
                export.front_feature(
                    polygons,
                    case.projection.inverse,
                    float(t),
                    when=case.start + timedelta(seconds=float(t)),
                    properties={
                        "area_km2": round(area / 1e6, 6),
                        "percent_of_lake": round(100 * area / case.lake_area_m2, 6),
                    },
                )
            )
            name = f"phi/phi_{index:04d}.vti"
            export.write_image(staging.path(name), snapshot(case))
            series.append((float(t), name))
            if writer is not None:
                writer.write(index)
            if on_output is not None:
                on_output(index, float(t))
        if writer is not None:
            writer.close()
        export.write_area_csv(
            staging.path("area.csv"), times, areas, case.lake_area_m2, case.start
        )
        export.write_geojson(staging.path("fronts.geojson"), features, name=case.name)
        export.write_pvd(staging.path("phi.pvd"), series)
        export.write_image(staging.path("phi_final.vti"), snapshot(case))
        results.write(staging.path, times, [name for _, name in series])
        if log is not None and (text := log()):
            write_text(staging.path(LOG), text)
        files = staging.commit()
    movie_path = None if movie is None else Path(movie)
    reached = [] if results.points is None else [
        (p.name, float(t)) for p, t in zip(results.points.specs, results.points.tracker.first,
                                           strict=True)
    ]
    return RunResult(out_dir, times, np.array(areas), files, movie_path, reached)

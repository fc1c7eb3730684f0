"""The run loop: advance a case to each output time, record results and render frames.

Everything is written into a hidden staging folder inside the output folder and moved into
place only when the whole run has succeeded, so a run that fails midway leaves nothing
half-written (and no mixture of old and new files).

Outputs, in the output folder:

- ``frames/frame_0000.png``, ... one rendered frame per output time;
- ``area.csv``: ``time_s,area_m2,area_km2,percent_of_lake``, one row per output time;
- ``fronts.geojson``: a FeatureCollection, one Feature per output time (properties
  ``time_s``, ``time`` (ISO 8601), ``area_km2``, ``percent_of_lake``), the covered region
  phi <= 0 as a (Multi)Polygon in lon/lat with its holes;
- ``phi/phi_0000.vti``, ... and ``phi.pvd``: phi (and solid) at each output time, a series
  that ParaView opens; ``phi_final.vti``: phi at the end;
- the movie, when asked for.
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
from app._atomic import Staging
from app.case import Case

__all__ = ["RunResult", "run_case", "snapshot"]

#: Seconds before the progress bar shows, so that a quick run prints nothing.
PROGRESS_DELAY_S = 0.5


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
    """

    out_dir: Path
    times: np.ndarray
    areas: np.ndarray
    files: list[Path] = field(default_factory=list)
    movie: Path | None = None


def snapshot(case: Case) -> pv.ImageData:
    """Return a copy of the case's grid at the current time.

    Parameters
    ----------
    case : Case
        The case; its simulation's ``phi`` and ``time`` are copied.

    Returns
    -------
    pyvista.ImageData
        Point data ``phi`` (float32) and ``solid`` (uint8), field data ``time_s``.
    """
    grid = pv.ImageData(
        dimensions=case.domain.grid.dimensions,
        spacing=case.domain.grid.spacing,
        origin=case.domain.grid.origin,
    )
    grid.point_data["phi"] = np.asarray(case.simulation.phi, dtype=np.float32).ravel()
    grid.point_data["solid"] = case.domain.solid.ravel().astype(np.uint8)
    grid.field_data["time_s"] = np.array([case.simulation.time])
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
) -> RunResult:
    """Advance ``case`` to each of its output times and write the results into ``out_dir``.

    Parameters
    ----------
    case : Case
        A case at time 0 (as from :func:`app.setup.build_case`).
    out_dir : str or pathlib.Path
        Output folder; created when missing. Files of an earlier run are replaced.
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

    Returns
    -------
    RunResult
        What was written.

    Raises
    ------
    OSError
        When the output folder cannot be created or written.
    """
    out_dir = Path(out_dir)
    created = not out_dir.exists()
    staging = Staging(out_dir)
    sim = case.simulation
    times = np.asarray(case.output_times, dtype=float)
    areas: list[float] = []
    features: list[dict] = []
    series: list[tuple[float, str]] = []
    bar, on_step = _progress(float(times[-1] - sim.time), quiet)
    with contextlib.ExitStack() as stack:
        stack.callback(bar.close)
        try:
            writer = None
            if frames:
                from app.frames import FrameWriter
                from app.scene import Scene

                scene = stack.enter_context(Scene(case, off_screen=True))
                target = None if movie is None else staging.elsewhere(movie)
                writer = stack.enter_context(
                    FrameWriter(scene, staging.path("frames"), movie=target, fps=fps)
                )
            for index, t in enumerate(times):
                if t > sim.time:
                    sim.advance(float(t - sim.time), on_step=on_step)
                area = sim.covered_area()
                areas.append(area)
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
            export.write_area_csv(staging.path("area.csv"), times, areas, case.lake_area_m2)
            export.write_geojson(staging.path("fronts.geojson"), features, name=case.name)
            export.write_pvd(staging.path("phi.pvd"), series)
            export.write_image(staging.path("phi_final.vti"), snapshot(case))
            files = staging.commit()
        except BaseException:
            staging.abort()
            if created:
                with contextlib.suppress(OSError):
                    out_dir.rmdir()
            raise
    movie_path = None if movie is None else Path(movie)
    return RunResult(out_dir, times, np.array(areas), files, movie_path)

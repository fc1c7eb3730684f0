"""Run an ensemble: members serially, on a LocalCluster, or on a remote dask scheduler.

The lake grid, the start and the forcing are built once, where the ensemble starts
(:func:`build_base`), and shipped once to each worker (``Client.scatter(broadcast=True)``);
every member is then one task, :func:`app.ensemble.member.run_member`, that returns small
arrays. Each worker loads the solver's compiled (numba-cached) kernels before the members
start; a LocalCluster has one worker of one thread per core, and each member runs on one
solver thread (:data:`~app.ensemble.member.MEMBER_THREADS`). A member that raises is run
once more; when it fails again it is left out and reported, and the ensemble goes on with
the others.
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

from app._atomic import Staging
from app.case import Case
from app.ensemble import outputs
from app.ensemble.member import MemberBase, MemberResult, Wind, run_member, warm_up
from app.ensemble.outputs import Statistics
from app.ensemble.perturb import Perturbation, draw_perturbations, wind_axis
from app.errors import AppError, ScenarioError
from app.outputs.points import WatchPoints
from app.scenario import Scenario, TerrainSpec
from app.setup import build_case, initial_phi, make_growth

__all__ = ["EnsembleResult", "build_base", "local_cluster", "run_ensemble", "run_members"]

#: Seconds before the progress bar shows, so that a quick ensemble prints nothing.
PROGRESS_DELAY_S = 0.5
#: Seconds to wait for a remote scheduler to answer.
CONNECT_TIMEOUT_S = 20


@dataclass
class EnsembleResult:
    """What an ensemble did and wrote.

    Attributes
    ----------
    out_dir : pathlib.Path
        The output folder.
    members : int
        Members asked for.
    used : list of int
        The members whose results went into the outputs.
    failed : list of (int, str)
        Each member left out and its error, after its retry.
    times : numpy.ndarray
        Output times in seconds.
    area_mean : numpy.ndarray
        Mean covered area (m^2) at each output time.
    files : list of pathlib.Path
        Files and folders written.
    results : list of MemberResult
        The used members' results, in member order.
    statistics : app.ensemble.outputs.Statistics or None
        What was written: probabilities, quantiles, the watch points' shares.
    """

    out_dir: Path
    members: int
    used: list[int]
    failed: list[tuple[int, str]]
    times: np.ndarray
    area_mean: np.ndarray
    files: list[Path] = field(default_factory=list)
    results: list[MemberResult] = field(default_factory=list)
    statistics: Statistics | None = None


def _wind(scenario: Scenario, drift: object) -> Wind | None:
    """Return the wind that perturbations change (None when the drift has no wind)."""
    spec = scenario.drift
    deflection = float(getattr(spec, "wind_deflection", 0.0))
    if spec.kind == "wind":
        return Wind(
            np.zeros(1),
            np.array([spec.wind_speed]),
            np.array([spec.wind_from]),
            spec.wind_factor,
            deflection,
        )
    if spec.kind == "station":
        return Wind(
            np.asarray(drift.t, dtype=float),
            np.asarray(drift.series.speed, float),
            np.asarray(drift.series.direction, float),
            spec.wind_factor,
            deflection,
        )
    return None


def build_base(scenario: Scenario, *, terrain: bool = True) -> tuple[Case, MemberBase]:
    """Build the lake, start and forcing of an ensemble once.

    Parameters
    ----------
    scenario : Scenario
        The scenario, with its ``[ensemble]`` section.
    terrain : bool, optional
        Build the land surface too (for frames).

    Returns
    -------
    case : Case
        The unperturbed case at time 0 (for frames and the outputs' grid).
    base : MemberBase
        What every member shares.

    Raises
    ------
    ScenarioError
        As :func:`app.setup.build_case`; and for wind perturbations of a drift without a
        wind (a current, a gridded field).
    """
    if not terrain:
        scenario = scenario.replace(terrain=TerrainSpec(show=False))
    case = build_case(scenario)
    sim, domain, projection = case.simulation, case.domain, case.projection
    drift = case.drift  # as build_case made it: the forcing is read once
    wind = _wind(scenario, drift)
    spec = scenario.ensemble
    perturbs_wind = spec.wind_speed_sd > 0 or spec.wind_direction_sd > 0 or spec.wind_factor
    if perturbs_wind and wind is None:
        raise ScenarioError(
            f"{scenario.source}: [ensemble] perturbs the wind (wind_speed_sd, "
            f"wind_direction_sd or wind_factor), but the drift is {scenario.drift.kind!r}; "
            "they perturb a [drift] wind_speed and wind_from, or a station, given alone"
        )
    points_xy = None
    if case.points:  # refused here, before any member runs, when on land or off the grid
        placed = WatchPoints.place(case.points, sim, projection)
        points_xy = np.column_stack([placed.x, placed.y])
    settings = {
        "cfl": sim.cfl,
        "reinit_every": sim.reinit_every,
        "scheme": sim.scheme,
        "walls": sim.walls,
        "max_dt": sim.max_dt if np.isfinite(sim.max_dt) else None,
    }
    base = MemberBase(
        solid=np.asarray(domain.solid, dtype=bool),
        spacing=tuple(float(s) for s in domain.spacing),
        origin=tuple(float(o) for o in domain.origin),
        phi0=initial_phi(scenario, domain, projection),
        growth=make_growth(scenario, domain, projection),
        drift=drift,
        settings=settings,
        times=np.asarray(case.output_times, dtype=float),
        points_xy=points_xy,
        wind=wind,
    )
    return case, base


def _error_text(error: BaseException) -> str:
    text = " ".join(str(error).split())
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


def _bar(total: int, quiet: bool) -> tqdm:
    return tqdm(
        total=total,
        desc="bloomfront ensemble",
        unit="member",
        disable=quiet,
        leave=False,
        delay=PROGRESS_DELAY_S,
        dynamic_ncols=True,
    )


def _serial(base, perturbations, bar) -> tuple[list[MemberResult], list[tuple[int, str]]]:
    results, failed = [], []
    for p in perturbations:
        for attempt in range(2):
            try:
                results.append(run_member(base, p))
                break
            except Exception as error:  # a member that raises is left out, not the ensemble
                if attempt == 1:
                    failed.append((p.member, _error_text(error)))
        bar.update(1)
    return results, failed


@contextlib.contextmanager
def _client(scheduler: str | None, workers: int | None):
    """Yield a dask Client: on ``scheduler``, else on a new LocalCluster of ``workers``."""
    try:
        from dask.distributed import Client
    except ImportError:
        raise AppError(
            "dask.distributed is not installed: pip install 'dask[distributed]', or run the "
            "members here with --workers 1"
        ) from None
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError, TypeError) as error:
            raise AppError(
                f"cannot reach the dask scheduler {scheduler!r}: {_error_text(error)}; check "
                "the address (such as tcp://host:8786) and that the scheduler is running"
            ) from None
        with client:
            yield client
        return
    with local_cluster(workers) as cluster, Client(cluster) as client:
        yield client


def local_cluster(workers: int | None = None):
    """Return a new dask LocalCluster on this machine for the members.

    Parameters
    ----------
    workers : int, optional
        Worker processes, of one thread each (default: one per core).

    Returns
    -------
    dask.distributed.LocalCluster
        Started; close it (``with``) when done.
    """
    import dask
    from dask.distributed import LocalCluster

    # dask starts its workers with MALLOC_TRIM_THRESHOLD_=65536, which stops glibc from
    # reusing freed arrays: every temporary of the solver is then new pages, and a member
    # took 25 % longer than here (benchmarks/ensemble.py); a worker that holds one member
    # at a time takes the next as it finishes, so that the last ones share out best; and
    # without a dashboard, no profiler or system monitor samples the workers (2 % of a member)
    with dask.config.set(
        {
            "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
            "distributed.scheduler.worker-saturation": 1.0,
            "distributed.worker.profile.enabled": False,
            "distributed.admin.system-monitor.interval": "5s",
        }
    ):
        return LocalCluster(
            n_workers=workers or os.cpu_count() or 1,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )


def _distributed(client, base, perturbations, bar):
    from dask.distributed import as_completed

    shared = client.scatter(base, broadcast=True)
    client.run(warm_up, base.settings)
    by_future = {client.submit(run_member, shared, p, pure=False): (p, 0) for p in perturbations}
    results, failed = [], []
    pending = as_completed(list(by_future))
    for future in pending:
        p, attempt = by_future.pop(future)
        if future.status == "finished":
            results.append(future.result())
            bar.update(1)
            continue
        text = _error_text(future.exception()) if future.status == "error" else future.status
        if attempt == 0:  # once more, anywhere
            retry = client.submit(run_member, shared, p, pure=False)
            by_future[retry] = (p, 1)
            pending.add(retry)
        else:
            failed.append((p.member, text))
            bar.update(1)
    return results, failed


def run_members(
    base: MemberBase,
    perturbations: Sequence[Perturbation],
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    quiet: bool = False,
) -> tuple[list[MemberResult], list[tuple[int, str]]]:
    """Run the members, each retried once when it raises.

    Parameters
    ----------
    base : MemberBase
        The shared set-up.
    perturbations : sequence of Perturbation
        One per member.
    scheduler : str, optional
        Address of a running dask scheduler (``tcp://host:8786``); by default a
        LocalCluster is started on this machine.
    workers : int, optional
        Workers of the LocalCluster (default: one per core); 1 runs the members here, one
        after the other, without dask.
    quiet : bool, optional
        No progress bar.

    Returns
    -------
    results : list of MemberResult
        The members that ran, in member order.
    failed : list of (int, str)
        The members that failed twice, with their error.

    Raises
    ------
    AppError
        When the scheduler cannot be reached.
    """
    with _bar(len(perturbations), quiet) as bar:
        if scheduler is None and workers == 1:
            results, failed = _serial(base, perturbations, bar)
        else:
            with _client(scheduler, workers) as client:
                results, failed = _distributed(client, base, perturbations, bar)
    return sorted(results, key=lambda r: r.member), sorted(failed)


def run_ensemble(
    scenario: Scenario,
    out_dir: str | Path,
    *,
    members: int | None = None,
    scheduler: str | None = None,
    workers: int | None = None,
    frames: bool = True,
    quiet: bool = False,
    overwrite: bool = False,
    perturbations: Sequence[Perturbation] | None = None,
    on_built: Callable[[Case], object] | None = None,
) -> EnsembleResult:
    """Run the scenario's ensemble and write its probabilities and quantiles into ``out_dir``.

    Parameters
    ----------
    scenario : Scenario
        What to simulate; its ``[ensemble]`` section says how.
    out_dir : str or pathlib.Path
        The output folder (see :mod:`app.ensemble.outputs` for what goes in); written
        through a staging folder, so that a failed ensemble leaves it as it was.
    members : int, optional
        Members, instead of ``[ensemble] members``.
    scheduler, workers, quiet
        As for :func:`run_members`.
    frames : bool, optional
        Render the probability at each output time into ``frames/``.
    overwrite : bool, optional
        Replace files bloomfront did not write in the paths the ensemble writes.
    perturbations : sequence of Perturbation, optional
        The members' perturbations, instead of drawing them from the scenario (a hook for
        tests and studies: members alternating between two winds, for instance).
    on_built : callable, optional
        Called with the unperturbed case once it is built, before the members run.

    Returns
    -------
    EnsembleResult
        What was run and written.

    Raises
    ------
    ScenarioError, AppError, OSError
        On bad input (before any member runs), when every member failed, or when the
        output folder cannot be written.
    """
    spec = scenario.ensemble
    if members is not None:
        spec = dataclasses.replace(spec, members=members)
        scenario = scenario.replace(ensemble=spec)
    case, base = build_base(scenario, terrain=frames)
    if on_built is not None:
        on_built(case)
    if perturbations is None:
        series_t = None
        if spec.wind_correlation is not None and base.wind is not None:
            series_t = (
                base.wind.t
                if len(base.wind.t) > 1
                else wind_axis(scenario.duration, spec.wind_correlation)
            )
        perturbations = draw_perturbations(spec, series_t=series_t)
    out_dir = Path(out_dir)
    with Staging(out_dir, overwrite=overwrite).aborting() as staging:
        staging.claim(outputs.names(len(base.times), bool(case.points), frames))
        results, failed = run_members(
            base, perturbations, scheduler=scheduler, workers=workers, quiet=quiet
        )
        if not results:
            first = failed[0]
            raise AppError(
                f"all {len(perturbations)} members failed; member {first[0]}: {first[1]}"
            )
        stats = outputs.statistics(results, base)
        outputs.write(
            staging.path, stats, case, scenario, failed, len(perturbations), frames=frames
        )
        files = staging.commit()
    return EnsembleResult(
        out_dir,
        len(perturbations),
        [r.member for r in results],
        failed,
        base.times,
        stats.area_mean,
        files,
        results,
        stats,
    )

"""Members per minute of an ensemble, serially and on a 2-worker LocalCluster.

Run from the repository root::

    .venv/bin/python benchmarks/ensemble.py            # the default scenario at 300 cells
    .venv/bin/python benchmarks/ensemble.py --cells 150 --duration "12 h" --members 4

From one run it prints: a plain ``run`` of the case without frames (build_case and
run_case(frames=False), its results and VTK files included), a whole serial ensemble
(set-up and outputs included), then the same members (the lake built once) one after the
other here and on a 2-worker LocalCluster (connecting, shipping the lake and warming the
workers included; the cluster's start timed apart): members per minute, the cluster's rate
over the serial one (target >= 1.7x) and a serial member's cost over the plain run (target
<= 1.2x). Every member perturbs the wind
and the growth ([ensemble] wind_speed_sd, wind_direction_sd, growth_sd), so that no two
members are the same run; the ensemble writes no frames.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import os
import sys
import tempfile
import time
from pathlib import Path

from dask.distributed import LocalCluster

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app import units  # noqa: E402
from app.ensemble import run_ensemble  # noqa: E402
from app.ensemble.member import warm_up  # noqa: E402
from app.ensemble.perturb import draw_perturbations  # noqa: E402
from app.ensemble.run import build_base, run_members  # noqa: E402
from app.run import run_case  # noqa: E402
from app.scenario import EnsembleSpec, TerrainSpec, default_scenario  # noqa: E402
from app.setup import build_case  # noqa: E402


def main() -> None:
    """Time the plain run, the serial ensemble and the 2-worker one; print the ratios."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=300)
    parser.add_argument("--duration", default=None, help="simulated time (default 2 days)")
    parser.add_argument("--members", type=int, default=16, help="members of each ensemble")
    args = parser.parse_args()
    scenario = default_scenario()
    changes = {
        "grid": dataclasses.replace(scenario.grid, cells=args.cells),
        "terrain": TerrainSpec(show=False),
        "ensemble": EnsembleSpec(
            members=args.members, wind_speed_sd=0.5, wind_direction_sd=20.0, growth_sd=20.0
        ),
    }
    if args.duration is not None:
        changes["duration"] = units.parse(args.duration, "time", name="--duration")
        changes["output"] = dataclasses.replace(scenario.output, frames=13)
    scenario = scenario.replace(**changes)
    print(
        f"{args.cells} cells, {units.format_duration(scenario.duration)}, "
        f"{args.members} members, {os.cpu_count()} cores"
    )

    _, base = build_base(scenario, terrain=False)
    warm_up(base.settings)  # this process's kernels, as each worker's
    perturbations = draw_perturbations(scenario.ensemble)
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        run_case(build_case(scenario), Path(tmp) / "plain", frames=False, quiet=True)
        plain = time.perf_counter() - t
        t = time.perf_counter()
        run_ensemble(scenario, Path(tmp) / "whole", workers=1, frames=False, quiet=True)
        whole = time.perf_counter() - t
    t = time.perf_counter()
    run_members(base, perturbations, workers=1, quiet=True)
    serial = time.perf_counter() - t
    t = time.perf_counter()
    # as bloomfront ensemble --workers 2 starts it: one solver thread a worker on 2 cores
    threads = str(max(1, (os.cpu_count() or 1) // 2))
    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        silence_logs=logging.ERROR,
        env={"NUMBA_NUM_THREADS": threads},
    ) as local:
        started = time.perf_counter() - t
        t = time.perf_counter()  # connecting, shipping the lake and warming up included
        run_members(base, perturbations, scheduler=local.scheduler_address, quiet=True)
        cluster = time.perf_counter() - t
    n = args.members
    print(f"plain run without frames (set-up, results and VTK files included): {plain:.2f} s")
    print(
        f"whole serial ensemble: {whole:.2f} s, {whole / n:.2f} s a member "
        "(set-up and outputs included)"
    )
    print(f"members serially:    {60.0 * n / serial:.2f} members/min ({serial / n:.2f} s each)")
    print(
        f"members on 2 workers: {60.0 * n / cluster:.2f} members/min (the cluster's start, "
        f"{started:.1f} s, not counted)"
    )
    print(f"cluster / serial: {serial / cluster:.2f}x (target >= 1.7x)")
    print(f"serial member / plain run: {serial / n / plain:.2f}x (target <= 1.2x)")


if __name__ == "__main__":
    main()

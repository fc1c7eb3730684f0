"""Members per minute of an ensemble, serially and on a 2-worker LocalCluster.

Run from the repository root::

    .venv/bin/python benchmarks/ensemble.py            # the default scenario at 300 cells
    .venv/bin/python benchmarks/ensemble.py --cells 150 --duration "12 h" --members 8

Every timing is the best of ``--repeats`` tries, one try of each timing per round (the
machine may be shared: the best try is the one least disturbed, and a busy spell of the
machine falls on all of them alike); each try says how many cores other processes kept
busy meanwhile. Every member runs on one solver (numba) thread, here as in each worker
(app.ensemble.member.MEMBER_THREADS), and so does the plain run here: the comparison is of
1 process doing the members one after the other against 2 processes doing them side by
side. It prints, from one run:

- a plain ``run`` of the case without frames (build_case and run_case(frames=False), its
  results and VTK files included), and the plain run's simulation alone (build_case, then
  stepped to each output time as ``run`` steps it);
- the members one after the other here, the lake built once and the kernels warmed
  (members per minute, seconds a member, member 0's seconds: the unperturbed run);
- the same members on a 2-worker LocalCluster as ``bloomfront ensemble --workers 2`` starts
  it, a fresh one each round (none idles beside the serial tries), warmed as this process
  is (``warm_up``: the workers' imports and kernel loads, reported apart with the cluster's
  start): each try connects, ships the lake, warms the workers and runs the members;
- the cluster's rate over the serial one (target >= 1.7x) and a member's cost over the
  plain run (target <= 1.2x), and over the plain run's simulation alone.

Every member perturbs the wind and the growth ([ensemble] wind_speed_sd, wind_direction_sd,
growth_sd), so that no two members are the same run; the ensemble writes no frames.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import os
import sys
import tempfile
import time
from pathlib import Path

import numba
import psutil
from dask.distributed import Client

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app import units  # noqa: E402
from app.ensemble.member import MEMBER_THREADS, run_member, warm_up  # noqa: E402
from app.ensemble.perturb import draw_perturbations  # noqa: E402
from app.ensemble.run import build_base, local_cluster, run_members  # noqa: E402
from app.run import run_case  # noqa: E402
from app.scenario import EnsembleSpec, TerrainSpec, default_scenario  # noqa: E402
from app.setup import build_case  # noqa: E402


def busy() -> tuple[float, float]:
    """Return CPU seconds used so far on this machine: by all processes, by this one's tree."""
    total = psutil.cpu_times()
    machine = total.user + total.nice + total.system + total.irq + total.softirq + total.steal
    me = psutil.Process()
    ours = 0.0
    for process in (me, *me.children(recursive=True)):
        with contextlib.suppress(psutil.NoSuchProcess):
            times = process.cpu_times()
            ours += times.user + times.system
    return machine, ours


def timed(work) -> tuple[float, float]:
    """Run ``work()``; return its seconds and the cores other processes kept busy meanwhile.

    Others are other users of the machine and the hypervisor's steal, on average over the
    try; this process and its children (the cluster's workers) are not counted.
    """
    machine, ours = busy()
    start = time.perf_counter()
    work()
    seconds = time.perf_counter() - start
    machine_after, ours_after = busy()
    return seconds, max(0.0, (machine_after - machine) - (ours_after - ours)) / seconds


def tries(found: list[tuple[float, float]]) -> str:
    return ", ".join(f"{seconds:.2f} s ({others:.2f})" for seconds, others in found)


def simulate(scenario) -> None:
    """The plain run's simulation alone: stepped to each output time as ``run`` steps it."""
    case = build_case(scenario)
    sim = case.simulation
    for t in case.output_times:
        if t > sim.time:
            sim.advance(float(t - sim.time))
        sim.covered_area()


def load() -> str:
    return "load average " + ", ".join(f"{v:.2f}" for v in os.getloadavg())


def main() -> None:
    """Time the plain run, the serial members and the 2-worker ones; print the ratios."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=300)
    parser.add_argument("--duration", default=None, help="simulated time (default 2 days)")
    parser.add_argument("--members", type=int, default=16, help="members of each ensemble")
    parser.add_argument("--repeats", type=int, default=3, help="tries of each timing")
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
    numba.set_num_threads(MEMBER_THREADS)  # the plain run's, as a member's
    n, repeats = args.members, args.repeats
    print(
        f"{args.cells} cells, {units.format_duration(scenario.duration)}, {n} members, "
        f"{os.cpu_count()} cores, {MEMBER_THREADS} solver thread a member, best of {repeats}; "
        f"{load()}"
    )

    _, base = build_base(scenario, terrain=False)
    warm_up(base.settings)  # this process's kernels, as each worker's
    perturbations = draw_perturbations(scenario.ensemble)
    found: dict[str, list[tuple[float, float]]] = {
        name: [] for name in ("plain", "alone", "member 0", "serial", "start", "warm", "cluster")
    }
    with tempfile.TemporaryDirectory() as tmp:
        # a round of one try of each, so that a busy spell of the machine is shared out
        for k in range(repeats):
            found["plain"].append(
                timed(
                    lambda k=k: run_case(
                        build_case(scenario), Path(tmp) / f"plain{k}", frames=False, quiet=True
                    )
                )
            )
            found["alone"].append(timed(lambda: simulate(scenario)))
            found["member 0"].append(timed(lambda: run_member(base, perturbations[0])))
            found["serial"].append(
                timed(lambda: run_members(base, perturbations, workers=1, quiet=True))
            )
            # a fresh cluster each round (none idles beside the serial tries), warmed as
            # this process was: the workers' imports and kernel loads
            start = time.perf_counter()
            with local_cluster(2) as local, Client(local) as client:  # as --workers 2
                found["start"].append((time.perf_counter() - start, 0.0))
                found["warm"].append(timed(lambda: client.run(warm_up, base.settings)))
                found["cluster"].append(
                    timed(
                        lambda: run_members(
                            base, perturbations, scheduler=local.scheduler_address, quiet=True
                        )
                    )
                )
    best = {name: min(found[name]) for name in found}
    (plain, plain_others), (alone, _), (member0, _) = (
        best[name] for name in ("plain", "alone", "member 0")
    )
    serial, cluster = best["serial"][0], best["cluster"][0]
    print(
        f"plain run without frames: {plain:.2f} s (set-up, results and VTK files included; "
        f"others kept {plain_others:.2f} cores busy); its simulation alone: {alone:.2f} s"
    )
    print(
        f"members serially:     {60.0 * n / serial:6.1f} members/min ({serial / n:.2f} s a "
        f"member); tries (others' cores): {tries(found['serial'])}"
    )
    print(
        f"members on 2 workers: {60.0 * n / cluster:6.1f} members/min ({cluster / n:.2f} s a "
        f"member, connecting, shipping the lake and warming up included); tries: "
        f"{tries(found['cluster'])}"
    )
    print(
        f"  before them, a fresh cluster's start: {best['start'][0]:.1f} s, warming its "
        f"workers (imports, kernel loads): {best['warm'][0]:.1f} s"
    )
    print(f"cluster / serial: {serial / cluster:.2f}x (target >= 1.7x)")
    print(
        f"serial member / plain run: {serial / n / plain:.2f}x (target <= 1.2x); member 0 "
        f"(the unperturbed run, {member0:.2f} s) / the plain run's simulation alone: "
        f"{member0 / alone:.2f}x"
    )
    print(f"at the end: {load()}")


if __name__ == "__main__":
    main()

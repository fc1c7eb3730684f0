"""Time one solver step on a 1000 x 1000 lake against a plain NumPy/SciPy baseline.

Run from the repository root::

    .venv/bin/python benchmarks/step.py

Timings are the best of several runs (the machine may be shared). It prints, from one run:
the baseline step (np.gradient for the normal plus
scipy.ndimage.map_coordinates(order=1) for the backtrace), the solver's step on the same
lake (with island, growth and drift; periodic reinitialisation amortised), their ratio, and
the cost of the same patch on a 2000 x 2000 grid over the 1000 x 1000 one. Then:

- the observed-map front of examples/taihu_bloom_map.toml at 1000 cells (lake grid and
  starting phi built by the app's own code, its growth of 15 m/h, default walls): the
  median step against the same baseline on the same phi (target >= 8x), with the same
  case under ``walls="paper"`` and the congestion's share of the step;
  and the arrival-time bookkeeping's share of the step (target <= 10 %);
- a held patch of ~70,000 cells at 1000^2 (a half disc of radius 210 cells pressed
  against a straight wall of land by a uniform onshore drift of 6 cm/s): the median step
  with ``walls="congestion"`` over the same step with ``walls="paper"`` (target <= 5x),
  the two taking their steps in turns, and what the congestion projection did inside
  those steps (its CongestionStats).

It also prints the numba ``prange`` flags ``solver._kernels.PARALLEL`` and
``solver._bspline.PARALLEL`` as the solver has them (this script does not change them).
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import time
from pathlib import Path

import numpy as np
from scipy import ndimage

import solver

H = 50.0  # metres per cell
GROWTH = 0.02  # m/s, the paper's |u_n|
DRIFT = (0.001, 0.0005)  # m/s, the paper's |u_a| order
SEEDS = [(-8000.0, 3000.0, 1500.0), (5000.0, -6000.0, 2500.0), (9000.0, 9000.0, 1000.0)]
TAIHU_MAP = Path(__file__).resolve().parents[1] / "examples" / "taihu_bloom_map.toml"
ONSHORE = 0.06  # m/s, the held patch's drift towards the wall


def lake(n: int) -> tuple[solver.Domain, np.ndarray]:
    """A round lake filling an n x n grid with an island, and the same patch for every n."""
    c = (n - 1) / 2.0
    j, i = np.mgrid[0:n, 0:n]
    r = np.hypot(i - c, j - c)
    solid = r > 0.48 * n
    solid |= np.hypot(i - c - 60.0, j - c - 40.0) < 50.0  # an island near the centre
    domain = solver.Domain(solid, H, origin=(-c * H, -c * H))
    return domain, solver.seeds_to_phi(domain, SEEDS)


def baseline_step(
    phi: np.ndarray,
    dt: float,
    h: float = H,
    growth: float = GROWTH,
    drift: tuple[float, float] = DRIFT,
) -> np.ndarray:
    """The plain step: normal by np.gradient, bilinear backtrace by map_coordinates."""
    gy, gx = np.gradient(phi, h)
    norm = np.hypot(gx, gy)
    norm[norm == 0] = 1.0
    ux = growth * gx / norm + drift[0]
    uy = growth * gy / norm + drift[1]
    j, i = np.indices(phi.shape, dtype=float)
    coords = np.stack([j - dt * uy / h, i - dt * ux / h])
    return ndimage.map_coordinates(phi, coords, order=1, mode="nearest")


def taihu_map(cells: int) -> tuple[solver.Domain, np.ndarray, float]:
    """Taihu's grid, the observed map's starting phi and its growth, by the app's own code."""
    from app import scenario, setup

    case = scenario.load_scenario(TAIHU_MAP)
    case = case.replace(grid=dataclasses.replace(case.grid, cells=cells))
    domain, projection, _ = setup.lake_grid(case)
    phi0 = setup.initial_phi(case, domain, projection)
    growth = setup.make_growth(case, domain, projection)  # 15 m/h, in m/s
    return domain, phi0, float(growth)


def held_patch(n: int, radius: float) -> tuple[solver.Domain, np.ndarray]:
    """A half disc of ``radius`` cells on an n x n grid, centred on a straight wall of land."""
    wall = int(0.7 * n)  # land from this column on
    solid = np.zeros((n, n), dtype=bool)
    solid[:, wall:] = True
    c = (n - 1) / 2.0
    domain = solver.Domain(solid, H, origin=(-c * H, -c * H))
    x, y = domain.coordinates()
    xx, yy = np.meshgrid(x, y)
    x_wall = 0.5 * (x[wall - 1] + x[wall])  # the wall face
    return domain, np.hypot(xx - x_wall, yy) - radius * H


def wall_times(fn, repeat: int) -> list[float]:
    """Return the wall time of each of ``repeat`` calls of ``fn()``."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return times


def median_of(fn, repeat: int) -> float:
    """Return the median wall time of ``fn()`` over ``repeat`` calls."""
    return float(np.median(wall_times(fn, repeat)))


def record_congestion(sim: solver.Simulation) -> list[tuple[float, object]]:
    """Wrap the simulation's congestion projection; return the list its calls append to.

    Each entry is (wall seconds, CongestionStats) of one ``correction`` call made by a
    step (the projection's work: the step subtracts it from the drift).
    """
    calls: list[tuple[float, object]] = []
    congestion = getattr(sim, "_congestion", None)
    if congestion is None:
        return calls
    correction = congestion.correction

    def timed(*args, **kwargs):
        t0 = time.perf_counter()
        result = correction(*args, **kwargs)
        calls.append((time.perf_counter() - t0, result[-1]))
        return result

    congestion.correction = timed
    return calls


def arrival_bookkeeping(sim: solver.Simulation, dt: float, arrival: np.ndarray) -> None:
    """What a step does for ``Simulation.arrival``: keep phi, then record first crossings."""
    kernels = importlib.import_module("solver._kernels")
    kernels.copy_tiles(sim.phi, sim._before, sim._tiles)
    kernels.record_arrival(sim._before, sim.phi, arrival, sim._tiles, sim.time, dt)


def median_steps(sim: solver.Simulation, warm: int, steps: int) -> tuple[float, float]:
    """Median wall time of one step over ``steps`` steps after ``warm`` ones; and the dt."""
    for _ in range(warm):
        sim.step()
    times = []
    dt = 0.0
    for _ in range(steps):
        t0 = time.perf_counter()
        dt = sim.step()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), dt


def interleaved_medians(
    sims: list[solver.Simulation], warm: int, steps: int, block: int = 5
) -> list[float]:
    """Median wall time of one step of each simulation over ``steps`` steps after ``warm``.

    The simulations take their steps in turns of ``block``, so that a machine that slows
    down for a while (a shared one does) slows them alike and their ratio holds.
    """
    for sim in sims:
        for _ in range(warm):
            sim.step()
    times: list[list[float]] = [[] for _ in sims]
    while len(times[0]) < steps:
        for sim, out in zip(sims, times, strict=True):
            for _ in range(min(block, steps - len(out))):
                t0 = time.perf_counter()
                sim.step()
                out.append(time.perf_counter() - t0)
    return [float(np.median(t)) for t in times]


def stats_line(calls: list[tuple[float, object]]) -> str:
    """The median of each CongestionStats field over the calls."""
    if not calls:
        return "no congestion call"
    rows = [dataclasses.asdict(stats) for _, stats in calls]
    parts = [f"{len(calls)} call{'s' if len(calls) != 1 else ''}"]
    for key in rows[0]:
        values = [row[key] for row in rows]
        if key.endswith("_s"):
            parts.append(f"{key} {np.median(values) * 1e3:.1f} ms")
        elif key == "max_p":
            parts.append(f"max_p {np.median(values):.3g} m^2/s")
        else:
            parts.append(f"{key} {np.median(values):.0f}")
    return ", ".join(parts)


def parallel_flags() -> str:
    """The solver's numba prange flags, as it has them."""
    flags = []
    for name in ("solver._kernels", "solver._bspline"):
        try:
            value = getattr(importlib.import_module(name), "PARALLEL", "absent")
        except ImportError:
            value = "absent"
        flags.append(f"{name}.PARALLEL = {value}")
    return ", ".join(flags)


def best_of(fn, repeat: int) -> float:
    """Return the best wall time of ``fn()`` over ``repeat`` calls."""
    return min(wall_times(fn, repeat))


def solver_step_time(n: int, steps: int, scheme: str = "cubic") -> tuple[float, int]:
    """Time of one step (reinitialisations included): the best mean over 5 runs of steps."""
    domain, phi0 = lake(n)
    sim = solver.Simulation(domain, phi0, growth=GROWTH, drift=DRIFT, scheme=scheme)
    for _ in range(4):  # compile (or load the cache) and settle
        sim.step()
    best = np.inf
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(steps):
            sim.step()
        best = min(best, (time.perf_counter() - t0) / steps)
    return best, sim.reinits


def reinit_time(n: int) -> float:
    """Best time of one reinitialisation of the band (steps do it only when needed)."""
    domain, phi0 = lake(n)
    sim = solver.Simulation(domain, phi0, growth=GROWTH, drift=DRIFT)
    sim.step()
    return best_of(sim.reinitialize, 5)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20, help="steps per timed run (5 runs)")
    parser.add_argument("--repeat", type=int, default=5, help="baseline repeats")
    parser.add_argument("--cells", type=int, default=1000, help="cells of the Taihu map case")
    parser.add_argument("--median", type=int, default=20,
                        help="timed steps of the Taihu and held-patch cases (median)")
    parser.add_argument("--warm", type=int, default=4, help="steps before those are timed")
    args = parser.parse_args(argv)

    domain, phi0 = lake(1000)
    phi = np.clip(phi0, -5 * H, 5 * H)
    dt = 0.9 * H / (GROWTH + np.hypot(*DRIFT))
    base = best_of(lambda: baseline_step(phi, dt), args.repeat)
    ours, reinits = solver_step_time(1000, args.steps)
    lin, lin_reinits = solver_step_time(1000, args.steps, scheme="bilinear")
    big, _ = solver_step_time(2000, args.steps)
    reinit = reinit_time(1000)
    print(f"one step, 1000 x 1000 lake with an island, growth and drift (dt = {dt:.0f} s)")
    print(f"  baseline (np.gradient + map_coordinates order=1): {base * 1e3:9.2f} ms")
    print(f"  solver, cubic (default), {reinits} reinits in {5 * args.steps + 4} steps: "
          f"{ours * 1e3:9.3f} ms   speed-up {base / ours:6.1f}x (target >= 30x)")
    label = f"solver, bilinear, {lin_reinits} reinits:"
    print(f"  {label:<51}{lin * 1e3:9.3f} ms   speed-up {base / lin:6.1f}x")
    print(f"  solver, cubic, 2000 x 2000, same patch:            {big * 1e3:9.3f} ms   "
          f"2000^2 / 1000^2 = {big / ours:4.2f}x (target <= 2.5x)")
    print(f"  one reinitialisation of the band, 1000 x 1000:     {reinit * 1e3:9.3f} ms   "
          f"(steps run it only when |grad phi| drifts from 1)")

    taihu_front(args)
    held_front(args)
    print(f"numba prange: {parallel_flags()}")


def taihu_front(args: argparse.Namespace) -> None:
    """The observed-map front of Taihu against the baseline on the same phi."""
    domain, phi0, growth = taihu_map(args.cells)
    h = min(domain.spacing)
    sim = solver.Simulation(domain, phi0, growth=growth)
    calls = record_congestion(sim)
    for _ in range(args.warm):
        sim.step()
    phi = np.array(sim.phi)  # the phi the timed steps start from
    covered = int(np.count_nonzero((phi <= 0) & ~domain.solid))
    calls.clear()
    ours, dt = median_steps(sim, 0, args.median)
    share = float(np.median([t for t, _ in calls])) if calls else 0.0
    scratch = np.array(sim.arrival)
    arrival = median_of(lambda: arrival_bookkeeping(sim, dt, scratch), args.repeat)
    base = median_of(lambda: baseline_step(phi, dt, h, growth, (0.0, 0.0)), args.repeat)
    paper = solver.Simulation(domain, phi0, growth=growth, walls="paper")
    lone, _ = median_steps(paper, args.warm, args.median)
    ny, nx = domain.shape
    print(f"observed-map front, {TAIHU_MAP.name} at {args.cells} cells ({ny} x {nx}, "
          f"{h:.1f} m, growth {growth * 3600:g} m/h, no drift, dt = {dt:.0f} s, "
          f"{covered} cells covered); medians of {args.median} steps after {args.warm}")
    print(f"  baseline (np.gradient + map_coordinates order=1): {base * 1e3:9.2f} ms")
    print(f"  solver, default (walls='congestion'):              {ours * 1e3:9.3f} ms   "
          f"speed-up {base / ours:6.1f}x (target >= 8x)")
    print(f"    of which the congestion projection:             {share * 1e3:9.3f} ms   "
          f"in {len(calls)} of {args.median} steps")
    print(f"    of which the arrival-time bookkeeping:          {arrival * 1e3:9.3f} ms   "
          f"{100 * arrival / ours:5.1f} % of the step (target <= 10 %)")
    print(f"  solver, walls='paper':                             {lone * 1e3:9.3f} ms   "
          f"speed-up {base / lone:6.1f}x")


def held_front(args: argparse.Namespace) -> None:
    """A patch held against a straight shore: the step with the congestion and without."""
    domain, phi0 = held_patch(1000, 210.0)
    covered = int(np.count_nonzero((phi0 <= 0) & ~domain.solid))
    sim = solver.Simulation(domain, phi0, drift=(ONSHORE, 0.0))
    paper = solver.Simulation(domain, phi0, drift=(ONSHORE, 0.0), walls="paper")
    calls = record_congestion(sim)
    for _ in range(args.warm):
        sim.step()
        paper.step()
    calls.clear()
    held, lone = interleaved_medians([sim, paper], 0, args.median)
    dt = sim.stable_dt()
    share = float(np.median([t for t, _ in calls])) if calls else 0.0
    line = stats_line(calls)
    ux = np.full(domain.shape, ONSHORE)
    uy = np.zeros(domain.shape)
    dx, dy = domain.spacing
    cold = None
    if sim._congestion is not None:  # a fresh projection (no first guess) on the held phi
        fresh = type(sim._congestion)()
        t0 = time.perf_counter()
        _, _, stats = fresh.project(sim.phi, domain.solid, ux, uy, dx, dy)
        cold = (time.perf_counter() - t0, stats)
    print(f"held patch, 1000 x 1000, {covered} cells in a half disc of radius 210 cells "
          f"against a straight wall, onshore drift {ONSHORE * 100:g} cm/s (dt = {dt:.0f} s); "
          f"medians of {args.median} steps after {args.warm}")
    print(f"  solver, walls='paper' (no congestion):           {lone * 1e3:9.3f} ms")
    print(f"  solver, walls='congestion' (default):            {held * 1e3:9.3f} ms   "
          f"{held / lone:6.1f}x the paper's step (target <= 5x)")
    print(f"    of which the congestion projection:            {share * 1e3:9.3f} ms   "
          f"per step ({line})")
    if cold is not None:
        print(f"    one cold projection (new Congestion) on the held phi: "
              f"{cold[0] * 1e3:.1f} ms ({stats_line([cold])})")


if __name__ == "__main__":
    main()

"""Measure the numbers behind issue 7: step/call independence, shore, transport benchmarks.

Run from the repository root::

    .venv/bin/python benchmarks/convergence.py            # every case
    .venv/bin/python benchmarks/convergence.py zalesak    # some: splits zalesak vortex
                                                          # shore island discs channels map

The cases are the ones of tests/test_solver_convergence.py and tests/test_solver_shore.py
(imported from there, so the numbers and the tests cannot drift apart), at their standard
settings. It prints, per case, the measured numbers next to the tests' tolerances:

- splits: final area of the same day advanced in 1, 24, 240 and 1000 calls (open water,
  Meiliang Bay on Taihu's 200-cell grid) and their spread (max/min - 1; test: <= 2 %);
- zalesak: area error and symmetric difference after one turn in 100 fixed steps and at the
  default Courant number (about 500 steps) (tests: 1 %, 5 %);
- vortex: LeVeque's single vortex, area error at T/2 and T and symmetric difference at T
  (tests: 2 %, 2 %, 12 %);
- shore: area / start area every 3 h of a day's onshore push and 8 h offshore, along-shore
  extent, land covered or not; with growth, area and the open-water area every 3 h;
- island: area / start area after grazing an island (test: within 5 %);
- discs: how many of the 1.2-cell discs are left after 2 h of 1-minute steps;
- channels: cells per growth-cell taken through the 1-cell channels, against the path;
- map: the observed bloom map of examples/taihu_bloom_map.toml at 500, 1000 and 1500 cells,
  its area at the start and after the day (minutes: it runs last).

A case that raises (a half-edited solver) prints the error and the others go on.
"""

from __future__ import annotations

import sys
import time
import traceback
from pathlib import Path

import numpy as np
from scipy import ndimage

ROOT = Path(__file__).resolve().parents[1]
sys.path += [str(ROOT), str(ROOT / "tests")]  # after PYTHONPATH, which may name another solver

import test_solver_convergence as conv  # noqa: E402
import test_solver_shore as shore  # noqa: E402

import solver  # noqa: E402


def splits() -> None:
    h = 50.0
    domain = conv._open(100, 100, h)
    phi0 = solver.seeds_to_phi(domain, [(1500.0, 1500.0, 500.0)])
    cases = {
        "open water (100^2, 50 m, growth 1 km/day, drift 2.2 cm/s)": lambda: solver.Simulation(
            domain, phi0, growth=conv.KM_PER_DAY, drift=(0.02, 0.01)),
    }
    bay, x, y = conv._meiliang_bay()
    bay_phi0 = solver.seeds_to_phi(bay, [(x, y, 2500.0)])
    cases["Meiliang Bay (Taihu 200 cells, 350 m, r 2.5 km, growth 1 km/day)"] = (
        lambda: solver.Simulation(bay, bay_phi0, growth=conv.KM_PER_DAY))
    for name, make in cases.items():
        areas = conv._areas_by_split(make, conv.DAY)
        text = ", ".join(f"{n}: {a / 1e6:.4f}" for n, a in areas.items())
        print(f"  {name}\n    km^2 by calls {text}; spread {100 * conv._spread(areas):.2f} %")
    exact = np.pi * 1500.0**2 / 1e6
    print(f"    (open-water analytic area {exact:.4f} km^2)")


def zalesak() -> None:
    domain, phi0, drift, period = conv.zalesak()
    runs = {"100 fixed steps": 100, "default cfl": None}
    for name, n in runs.items():
        sim = solver.Simulation(domain, phi0, drift=drift)
        a0 = sim.covered_area()
        t0 = time.perf_counter()
        if n is None:
            sim.advance(period)
        else:
            for _ in range(n):
                sim.step(period / n)
        wall = time.perf_counter() - t0
        err = sim.covered_area() / a0 - 1.0
        print(f"  {name:16s} steps {sim.steps:4d}  area {100 * err:+.2f} %  symmetric "
              f"difference {100 * conv.mismatch(sim.phi, phi0):.2f} %  ({wall:.2f} s)")


def vortex() -> None:
    domain, phi0, drift, period = conv.vortex()
    sim = solver.Simulation(domain, phi0, drift=drift)
    a0 = sim.covered_area()
    t0 = time.perf_counter()
    sim.advance(period / 2)
    half = sim.covered_area() / a0 - 1.0
    sim.advance(period / 2)
    wall = time.perf_counter() - t0
    end = sim.covered_area() / a0 - 1.0
    print(f"  128^2, T = 8: steps {sim.steps}, reinitialisations {getattr(sim, 'reinits', '?')}"
          f"\n  area at T/2 {100 * half:+.2f} %, at T {100 * end:+.2f} %, symmetric difference "
          f"at T {100 * conv.mismatch(sim.phi, phi0):.2f} %  ({wall:.2f} s)")


def _shore_case(kind: str) -> None:
    solid = shore._shore(kind)
    domain = solver.Domain(solid, shore.H)
    phi0 = solver.seeds_to_phi(domain, [shore.SEED])

    def drift(t):
        return (shore.ONSHORE if t < shore.DAY else -shore.ONSHORE, 0.0)

    sim = solver.Simulation(domain, phi0, drift=drift)
    watch = shore._Watch(solid)
    a0 = sim.covered_area()
    extent0 = shore._extent_along_shore(sim.phi)
    ratios = []
    for _ in range(32 // 3 + 1):
        sim.advance(min(3 * shore.HOUR, 32 * shore.HOUR - sim.time), on_step=watch)
        ratios.append(sim.covered_area() / a0)
        if sim.time == shore.DAY:
            extent = shore._extent_along_shore(sim.phi)
            touching = shore._touches(sim.phi, solid)
    covered = sim.phi <= 0
    parts = ndimage.label(covered)[1]
    specks = shore._outside_the_largest(covered)
    gap = ndimage.distance_transform_edt(~solid)[covered].min() if covered.any() else np.nan
    print(f"  {kind}, no growth: area / start every 3 h (onshore to 24 h, then offshore):\n"
          f"    {' '.join(f'{r:.3f}' for r in ratios)}\n"
          f"    along-shore extent {extent0:.0f} m -> {extent:.0f} m at 24 h, at the shore "
          f"{touching}; after 8 h offshore {parts} patch(es) ({specks} points outside the "
          f"largest), {gap:.1f} cells from land; "
          f"land covered: {watch.lowest <= 0}")

    growth = shore.KM_PER_DAY
    sim = solver.Simulation(domain, phi0, growth=growth, drift=(shore.ONSHORE, 0.0))
    water = solver.Domain(np.zeros((shore.NY, 2 * shore.NX + 20), dtype=bool), shore.H)
    free = solver.Simulation(water, solver.seeds_to_phi(water, [shore.SEED]), growth=growth,
                             drift=(shore.ONSHORE, 0.0))
    watch = shore._Watch(solid)
    rows, falls = [], 0
    before = sim.covered_area()
    for k in range(24):
        sim.advance(shore.HOUR, on_step=watch)
        free.advance(shore.HOUR)
        area = sim.covered_area()
        falls += area < before
        before = area
        if k % 3 == 2:
            rows.append(f"{area / 1e6:.3f}/{free.covered_area() / 1e6:.3f}")
    print(f"  {kind}, growth 1 km/day: km^2 walls/open water every 3 h:\n    {' '.join(rows)}"
          f"\n    hours in which the area fell: {falls}; land covered: {watch.lowest <= 0}")


def shores() -> None:
    for kind in ("straight", "wavy"):
        _shore_case(kind)


def island() -> None:
    h = 20.0
    j, i = np.mgrid[0:80, 0:200]
    solid = np.hypot(i - 70.0, j - 40.0) <= 10.0
    domain = solver.Domain(solid, h)
    phi0 = solver.seeds_to_phi(domain, [(25 * h, 54 * h, 8 * h)])
    sim = solver.Simulation(domain, phi0, drift=(shore.ONSHORE, 0.0))
    a0 = sim.covered_area()
    ratios = []
    for _ in range(7):
        sim.advance(shore.HOUR)
        ratios.append(sim.covered_area() / a0)
    print(f"  area / start every hour: {' '.join(f'{r:.3f}' for r in ratios)}; "
          f"island covered: {sim.phi[solid].min() <= 0}")


def observed_map() -> None:
    # examples/taihu_bloom_map.toml (growth 15 m/h and drift for a day) at the cells.
    import dataclasses

    from app import scenario, setup

    base = scenario.load_scenario(ROOT / "examples" / "taihu_bloom_map.toml")
    for cells in (500, 1000, 1500):
        t0 = time.perf_counter()
        case = setup.build_case(base.replace(grid=dataclasses.replace(base.grid, cells=cells)))
        sim = case.simulation
        start = sim.covered_area() / 1e6
        sim.advance(float(case.output_times[-1]))
        print(f"  {cells} cells: {start:.1f} -> {sim.covered_area() / 1e6:.1f} km^2 "
              f"({sim.steps} steps, {time.perf_counter() - t0:.0f} s)")


def discs() -> None:
    h, r = 20.0, 24.0
    domain = conv._open(64, 48, h)
    offsets = [(0.0, 0.0), (0.5, 0.0), (0.25, 0.5), (0.5, 0.5), (0.7, 0.3), (0.1, 0.85)]
    centres = [((8 + ox) * h, (6 + 8 * k + oy) * h) for k, (ox, oy) in enumerate(offsets)]
    a = np.radians(30.0)
    drift = (0.06 * np.cos(a), 0.06 * np.sin(a))
    phi0 = solver.seeds_to_phi(domain, [(cx, cy, r) for cx, cy in centres])
    sim = solver.Simulation(domain, phi0, drift=drift)
    left = []
    for k in range(120):
        sim.step(60.0)
        if (k + 1) % 20 == 0:
            left.append(ndimage.label(sim.phi <= 0)[1])
    print(f"  discs left every 20 min (of {len(centres)}): {left}; "
          f"area {sim.covered_area():.0f} m^2 of {len(centres) * np.pi * r * r:.0f}")


def channels() -> None:
    h, g = 20.0, conv.KM_PER_DAY
    for kind in ("straight", "staircase"):
        solid, path, beyond = conv._two_basins(kind)
        domain = solver.Domain(solid, h)
        sim = solver.Simulation(domain, solver.seeds_to_phi(domain, [(240.0, 200.0, 80.0)]),
                                growth=g)
        reached = {}
        while len(reached) < 2 and sim.time < 10 * conv.DAY:
            dt = sim.step()
            for name, p in (("in", path[0]), ("out", beyond)):
                if name not in reached and sim.phi[p] <= 0:
                    reached[name] = sim.time
        euclid = np.hypot(beyond[0] - path[0][0], beyond[1] - path[0][1])
        if len(reached) < 2:
            print(f"  {kind}: the front never got through ({reached})")
            continue
        taken = (reached["out"] - reached["in"]) * g / h
        print(f"  {kind}: {taken:.2f} cells of growth time through; 4-connected path "
              f"{len(path)} links, straight line {euclid:.2f} cells; step {dt * g / h:.2f} cells")


CASES = {"splits": splits, "zalesak": zalesak, "vortex": vortex, "shore": shores,
         "island": island, "discs": discs, "channels": channels, "map": observed_map}


def main(argv: list[str]) -> int:
    names = argv or list(CASES)
    failed = 0
    for name in names:
        print(f"{name}:")
        t0 = time.perf_counter()
        try:
            CASES[name]()
        except Exception:  # a half-edited solver: report and go on
            traceback.print_exc(limit=3)
            failed += 1
        print(f"  [{time.perf_counter() - t0:.1f} s]")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

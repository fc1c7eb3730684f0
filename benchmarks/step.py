"""Time one solver step on a 1000 x 1000 lake against a plain NumPy/SciPy baseline.

Run from the repository root::

    .venv/bin/python benchmarks/step.py

Timings are the best of several runs (the machine may be shared). It prints, from one run:
the baseline step (np.gradient for the normal plus
scipy.ndimage.map_coordinates(order=1) for the backtrace), the solver's step on the same
lake (with island, growth and drift; periodic reinitialisation amortised), their ratio, and
the cost of the same patch on a 2000 x 2000 grid over the 1000 x 1000 one.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy import ndimage

import solver

H = 50.0  # metres per cell
GROWTH = 0.02  # m/s, the paper's |u_n|
DRIFT = (0.001, 0.0005)  # m/s, the paper's |u_a| order
SEEDS = [(-8000.0, 3000.0, 1500.0), (5000.0, -6000.0, 2500.0), (9000.0, 9000.0, 1000.0)]


def lake(n: int) -> tuple[solver.Domain, np.ndarray]:
    """A round lake filling an n x n grid with an island, and the same patch for every n."""
    c = (n - 1) / 2.0
    j, i = np.mgrid[0:n, 0:n]
    r = np.hypot(i - c, j - c)
    solid = r > 0.48 * n
    solid |= np.hypot(i - c - 60.0, j - c - 40.0) < 50.0  # an island near the centre
    domain = solver.Domain(solid, H, origin=(-c * H, -c * H))
    return domain, solver.seeds_to_phi(domain, SEEDS)


def baseline_step(phi: np.ndarray, dt: float) -> np.ndarray:
    """The plain step: normal by np.gradient, bilinear backtrace by map_coordinates."""
    gy, gx = np.gradient(phi, H)
    norm = np.hypot(gx, gy)
    norm[norm == 0] = 1.0
    ux = GROWTH * gx / norm + DRIFT[0]
    uy = GROWTH * gy / norm + DRIFT[1]
    j, i = np.indices(phi.shape, dtype=float)
    coords = np.stack([j - dt * uy / H, i - dt * ux / H])
    return ndimage.map_coordinates(phi, coords, order=1, mode="nearest")


def best_of(fn, repeat: int) -> float:
    """Return the best wall time of ``fn()`` over ``repeat`` calls."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.min(times))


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


if __name__ == "__main__":
    main()

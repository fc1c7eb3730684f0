"""Simulation.arrival: when each water point was first covered, against exact travel times."""

import numpy as np
import pytest

import solver

skfmm = pytest.importorskip("skfmm")

H = 10.0  # m per cell
GROWTH = 0.01  # m/s: a cell in 1000 s


def open_circle(n: int = 160, r0: float = 100.0):
    solid = np.zeros((n, n), dtype=bool)
    y, x = np.mgrid[0:n, 0:n] * H
    dist = np.hypot(x - n // 2 * H, y - n // 2 * H)
    return solver.Domain(solid, H), dist, dist - r0


def run_in_steps(sim: solver.Simulation, duration: float, split: int) -> int:
    """Advance in CFL steps each cut into ``split`` equal parts; return the steps taken."""
    steps = 0
    while sim.time < duration * (1 - 1e-12):
        dt = sim.stable_dt(duration - sim.time)
        for _ in range(split):
            sim.step(dt / split)
            steps += 1
    return steps


@pytest.mark.parametrize("split", [1, 2, 4])
def test_a_growing_circle_arrives_at_d_minus_r0_over_growth(split):
    domain, dist, phi0 = open_circle()
    sim = solver.Simulation(domain, phi0, growth=GROWTH)
    duration = 50_000.0
    steps = run_in_steps(sim, duration, split)
    dt = duration / steps
    reached = (dist > 100.0 + 2 * H) & (dist < 100.0 + GROWTH * duration - 3 * H)
    exact = (dist[reached] - 100.0) / GROWTH
    error = np.abs(sim.arrival[reached] - exact)
    # the bound: a tenth of a step's time plus half a cell's time
    assert error.max() <= 0.1 * dt + 0.5 * H / GROWTH
    assert np.all(sim.arrival[dist <= 100.0 - H] == 0.0)  # covered at the start
    assert np.all(np.isinf(sim.arrival[dist > 100.0 + GROWTH * duration + 2 * H]))


def test_arrival_does_not_depend_on_how_the_run_is_cut_into_calls():
    domain, dist, phi0 = open_circle()
    one = solver.Simulation(domain, phi0, growth=GROWTH)
    one.advance(30_000.0)
    whole = np.array(one.arrival)
    many = solver.Simulation(solver.Domain(np.zeros_like(domain.solid), H), phi0,
                             growth=GROWTH)
    for _ in range(37):
        many.advance(30_000.0 / 37)
    both = np.isfinite(whole) & np.isfinite(many.arrival)
    # the same points reached, but for a few that the front only grazes at the end
    assert np.count_nonzero(np.isfinite(whole) ^ np.isfinite(many.arrival)) <= 0.01 * both.sum()
    assert np.abs(whole[both] - many.arrival[both]).max() <= 0.25 * H / GROWTH


def island_case(n: int):
    """A round island between a growing seed and the far side: a shadow to fill."""
    side = 1600.0  # m: the same lake for every n
    h = side / n
    y, x = (np.mgrid[0:n, 0:n] + 0.0) * h
    solid = np.hypot(x - side / 2, y - side / 2) < side / 8
    dist = np.hypot(x - 0.19 * side, y - side / 2)
    r0 = 0.04 * side
    return solver.Domain(solid, h), solid, dist - r0, h, side, x, y


@pytest.mark.slow
def test_arrival_around_an_island_agrees_with_the_eikonal_travel_time():
    errors = []
    for n in (80, 160):
        domain, solid, phi0, h, side, x, y = island_case(n)
        sim = solver.Simulation(domain, phi0, growth=GROWTH)
        duration = 0.69 * side / GROWTH  # the front closes behind the island
        sim.advance(duration)
        truth = skfmm.travel_time(np.ma.MaskedArray(phi0, mask=solid),
                                  speed=np.full(phi0.shape, GROWTH), dx=h)
        truth = np.ma.filled(truth, np.inf)
        cell_time = h / GROWTH
        reached = ~solid & (truth < duration - 3 * cell_time) & (phi0 > 2 * h)
        error = sim.arrival[reached] - truth[reached]
        behind = reached & (x > 0.7 * side) & (np.abs(y - side / 2) < 0.1 * side)
        assert behind.sum() > 100  # the shadow behind the island was reached
        # within the front's own accuracy: under a cell's time everywhere (the largest
        # where the two fronts meet behind the island), a fifth of one on average
        assert np.abs(error).max() <= 0.1 * duration / sim.steps + 0.75 * cell_time
        assert np.abs(error).mean() <= 0.2 * cell_time
        assert np.all(np.isinf(sim.arrival[solid]))  # land is never covered
        errors.append(np.abs(error).mean())
    assert errors[1] < 0.6 * errors[0]  # first order: halving the cell halves the error


def test_the_first_cover_counts_when_a_patch_dies_back():
    domain, dist, phi0 = open_circle(n=96, r0=150.0)
    grow = solver.Simulation(domain, phi0, growth=GROWTH)
    grow.advance(10_000.0)
    first = np.array(grow.arrival)
    back = solver.Simulation(domain, np.array(grow.phi), growth=-GROWTH)
    assert np.all(back.arrival[np.isfinite(first)] == 0.0)
    back.advance(10_000.0)
    # die-off uncovers points but never gives them an arrival time or takes one away
    assert np.all(np.isfinite(back.arrival[np.isfinite(first)]))
    assert np.array_equal(np.isfinite(back.arrival), np.isfinite(first))


def test_arrival_is_read_only():
    domain, _, phi0 = open_circle(n=48, r0=60.0)
    sim = solver.Simulation(domain, phi0, growth=GROWTH)
    with pytest.raises(ValueError):
        sim.arrival[0, 0] = 1.0

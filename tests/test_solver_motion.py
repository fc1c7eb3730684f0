"""Growth, die-off, drift, rotation and forcing in time, each against an exact answer."""

from __future__ import annotations

import numpy as np
import pytest

import solver


def _open_lake(n=100, h=1.0, origin=(0.0, 0.0)):
    return solver.Domain(np.zeros((n, n), dtype=bool), h, origin=origin)


def _circle_fit(sim):
    """Least-squares circle through the front's points: (cx, cy, r)."""
    pts = sim.front().points.astype(float)
    x, y = pts[:, 0], pts[:, 1]
    a = np.c_[x, y, np.ones_like(x)]
    d, e, f = np.linalg.lstsq(a, -(x * x + y * y), rcond=None)[0]
    cx, cy = -d / 2, -e / 2
    return cx, cy, np.sqrt(cx * cx + cy * cy - f)


def _front_radius(sim, cx, cy):
    pts = sim.front().points
    return np.hypot(pts[:, 0] - cx, pts[:, 1] - cy)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize(("r0", "speed"), [(8.0, 0.5), (30.0, -0.4)])
def test_circle_grows_or_dies_at_the_normal_speed(dtype, r0, speed):
    h = 2.0
    domain = _open_lake(n=64, h=h, origin=(-64.0, -64.0))
    phi0 = solver.seeds_to_phi(domain, [(0.0, 0.0, r0)], dtype=dtype)
    sim = solver.Simulation(domain, phi0, growth=speed)
    assert sim.phi.dtype == dtype
    duration = 40.0
    sim.advance(duration)
    expected = r0 + speed * duration
    r = _front_radius(sim, 0.0, 0.0)
    assert np.abs(r - expected).max() < 0.5 * h
    assert np.sqrt(sim.covered_area() / np.pi) == pytest.approx(expected, abs=0.25 * h)


@pytest.mark.parametrize("drift", [(0.8, 0.0), (0.3, -0.5)])
def test_uniform_drift_carries_a_patch_to_the_exact_place(drift):
    h = 1.0
    domain = _open_lake(n=100, h=h)
    c0 = np.array([30.0, 62.0])
    phi0 = solver.seeds_to_phi(domain, [(c0[0], c0[1], 9.0)])
    sim = solver.Simulation(domain, phi0, drift=drift)
    a0 = sim.covered_area()
    assert a0 == pytest.approx(np.pi * 81.0, rel=0.01)
    sim.advance(50.0)
    c1 = c0 + 50.0 * np.asarray(drift)
    cx, cy, _ = _circle_fit(sim)
    assert np.abs(np.array([cx, cy]) - c1).max() < 0.1 * h
    r = _front_radius(sim, *c1)
    assert np.abs(r - 9.0).max() < 0.25 * h
    assert sim.covered_area() == pytest.approx(a0, rel=0.01)


def _notched_disc(domain, cx, cy, r, slot):
    x, y = domain.coordinates()
    xx, yy = np.meshgrid(x, y)
    disc = np.hypot(xx - cx, yy - cy) - r
    cut = np.maximum(np.abs(xx - cx) - slot / 2, yy - (cy + r / 3))
    return np.maximum(disc, -cut)


def _rotation(domain, period, centre):
    x, y = domain.coordinates()
    xx, yy = np.meshgrid(x, y)
    w = 2 * np.pi / period
    return -w * (yy - centre[1]), w * (xx - centre[0])


def test_rigid_rotation_brings_a_notched_disc_back():
    domain = _open_lake(n=128)
    phi0 = _notched_disc(domain, 64.0, 84.0, 24.0, 8.0)
    sim = solver.Simulation(domain, phi0, drift=_rotation(domain, 1000.0, (64.0, 64.0)))
    a0 = sim.covered_area()
    sim.advance(250.0)  # a quarter turn: the disc is on the left
    assert (sim.phi[76, 44] <= 0) and (sim.phi[84, 76] > 0)
    sim.advance(750.0)
    assert sim.covered_area() == pytest.approx(a0, rel=0.02)
    wrong = np.count_nonzero((sim.phi <= 0) != (phi0 <= 0))
    assert wrong < 0.06 * np.count_nonzero(phi0 <= 0)


def test_bilinear_scheme_is_kept_for_comparison_and_loses_more():
    domain = _open_lake(n=96)
    phi0 = _notched_disc(domain, 48.0, 62.0, 18.0, 6.0)
    drift = _rotation(domain, 600.0, (48.0, 48.0))
    areas = {}
    for scheme in ("cubic", "bilinear"):
        sim = solver.Simulation(domain, phi0, drift=drift, scheme=scheme)
        a0 = sim.covered_area()
        sim.advance(600.0)
        areas[scheme] = abs(sim.covered_area() / a0 - 1.0)
    assert areas["cubic"] < 0.02 < areas["bilinear"]


def test_where_growth_is_zero_the_front_stays_put():
    domain = _open_lake(n=100)
    x, y = domain.coordinates()
    growth = np.where(x[None, :] < 50.0, 0.5, 0.0) * np.ones((100, 1))
    phi0 = solver.seeds_to_phi(domain, [(50.0, 50.0, 15.0)])
    sim = solver.Simulation(domain, phi0, growth=growth)
    sim.advance(20.0)
    pts = sim.front().points
    r = np.hypot(pts[:, 0] - 50.0, pts[:, 1] - 50.0)
    still = pts[:, 0] > 53.0
    assert np.abs(r[still] - 15.0).max() < 0.25
    moving = pts[:, 0] < 45.0
    assert np.abs(r[moving] - 25.0).max() < 0.5
    assert r.max() < 25.5


def test_drift_callable_of_time_is_honoured():
    h = 1.0
    domain = _open_lake(n=120, h=h)
    period, amp = 200.0, 0.6

    def drift(t):
        return (amp * np.cos(2 * np.pi * t / period), 0.0)

    phi0 = solver.seeds_to_phi(domain, [(40.0, 60.0, 10.0)])
    sim = solver.Simulation(domain, phi0, drift=drift)
    sim.advance(period / 4)
    shift = amp * period / (2 * np.pi)  # the furthest the patch goes
    cx, cy, _ = _circle_fit(sim)
    assert (cx, cy) == pytest.approx((40.0 + shift, 60.0), abs=0.1 * h)
    sim.advance(3 * period / 4)
    assert sim.time == period
    cx, cy, _ = _circle_fit(sim)
    assert (cx, cy) == pytest.approx((40.0, 60.0), abs=0.1 * h)
    assert np.abs(_front_radius(sim, 40.0, 60.0) - 10.0).max() < 0.25 * h


def test_drift_arrays_are_honoured():
    domain = _open_lake(n=80)
    ux = np.full(domain.shape, 0.5)
    uy = np.full(domain.shape, 0.25)
    phi0 = solver.seeds_to_phi(domain, [(20.0, 20.0, 6.0)])
    sim = solver.Simulation(domain, phi0, drift=(ux, uy))
    sim.advance(40.0)
    cx, cy, r = _circle_fit(sim)
    np.testing.assert_allclose((cx, cy, r), (40.0, 30.0, 6.0), atol=0.1)


def test_advance_ends_exactly_and_calls_on_step():
    domain = _open_lake(n=40)
    phi0 = solver.seeds_to_phi(domain, [(20.0, 20.0, 5.0)])
    sim = solver.Simulation(domain, phi0, growth=0.1, drift=(0.05, 0.0), cfl=0.2)
    seen = []
    n = sim.advance(7.3, on_step=lambda s: seen.append(s.time))
    assert sim.time == 7.3 and n == len(seen) and seen[-1] == 7.3
    # The steps are equal: 7.3 s in the fewest steps of at most 0.2 cell / 0.05 m/s = 4 s.
    np.testing.assert_allclose(np.diff([0.0, *seen]), 7.3 / 2)
    dt = sim.stable_dt()
    # Drift: cfl cells per step; growth: half a cell per step (the Godunov scheme's limit).
    assert dt == pytest.approx(min(0.2 * 1.0 / 0.05, 0.5 * 1.0 / 0.1))
    assert sim.step() == pytest.approx(dt)
    assert sim.step(0.25) == 0.25
    assert sim.time == pytest.approx(7.3 + dt + 0.25)


def test_phi_is_the_grid_array_updated_in_place():
    domain = _open_lake(n=40, origin=(100.0, 200.0))
    phi0 = solver.seeds_to_phi(domain, [(120.0, 220.0, 5.0)])
    sim = solver.Simulation(domain, phi0, growth=0.2)
    view = domain.grid["phi"]
    assert np.shares_memory(sim.phi, view)
    sim.advance(5.0)
    np.testing.assert_array_equal(np.asarray(domain.grid["phi"]).reshape(40, 40), sim.phi)
    assert np.asarray(view).reshape(40, 40)[20, 20] == sim.phi[20, 20]
    front = sim.front()
    assert front.n_lines > 0
    np.testing.assert_array_equal(front.points[:, 2], 0.0)
    r = np.hypot(front.points[:, 0] - 120.0, front.points[:, 1] - 220.0)
    assert np.abs(r - 6.0).max() < 0.5


def test_covered_area_is_sub_cell_accurate():
    domain = _open_lake(n=50, h=2.0)
    for r in (11.7, 20.05, 33.3):
        phi0 = solver.seeds_to_phi(domain, [(50.0, 50.0, r)])
        sim = solver.Simulation(domain, phi0)
        assert sim.covered_area() == pytest.approx(np.pi * r * r, rel=0.01)


def test_no_patch_means_nothing_moves():
    domain = _open_lake(n=40)
    sim = solver.Simulation(domain, np.full(domain.shape, 1.0), growth=0.3, drift=(1.0, 0.0))
    sim.advance(30.0)
    assert sim.covered_area() == 0.0 and sim.front().n_points == 0


def test_front_growing_across_many_band_widths_stays_a_distance():
    # Regression: points clamped at the band's edge next to the front need their normal,
    # or the outside stops following the front and the distance property is lost.
    h = 50.0
    domain = _open_lake(n=128, h=h)
    phi0 = solver.seeds_to_phi(domain, [(3200.0, 3200.0, 500.0)])
    sim = solver.Simulation(domain, phi0, growth=0.02, reinit_every=0)
    sim.advance(25 * h / 0.02)  # 25 cells: five band widths
    x, y = domain.coordinates()
    exact = np.hypot(*np.meshgrid(x - 3200.0, y - 3200.0)) - (500.0 + 25 * h)
    near = np.abs(exact) < 3 * h
    assert np.abs(sim.phi[near] - exact[near]).max() < 0.3 * h
    assert sim.reinits == 0


@pytest.mark.parametrize("cfl", [3.0, 8.0])
def test_large_courant_numbers_keep_drift_and_growth_exact(cfl):
    # Regression: with long steps the growth's backtrace crossed small patches' centres.
    h = 1.0
    domain = _open_lake(n=100, h=h)
    phi0 = solver.seeds_to_phi(domain, [(25.0, 50.0, 4.0)])
    sim = solver.Simulation(domain, phi0, growth=0.05, drift=(1.0, 0.0), cfl=cfl)
    sim.advance(40.0)
    cx, cy, r = _circle_fit(sim)
    np.testing.assert_allclose((cx, cy, r), (65.0, 50.0, 6.0), atol=0.25 * h)


def test_covered_area_is_exact_for_a_straight_front():
    # Marching squares is exact where phi is linear: a tilted half-plane, cut at an
    # irrational place (counting cells would be off by up to a cell per column).
    domain = _open_lake(n=40, h=2.0)
    x, y = domain.coordinates()
    xx, yy = np.meshgrid(x, y)
    a, c = 0.3, 31.4159  # covered: y <= a * x + c
    phi0 = (yy - a * xx - c) / np.hypot(1.0, a)
    sim = solver.Simulation(domain, phi0)
    w = x[-1]
    exact = c * w + 0.5 * a * w * w  # below the line, over 0 <= x <= w
    # (Where the front meets the grid's edge, the reinitialisation measures distances to
    # the segment's end, which moves the crossings there a little.)
    assert sim.covered_area() == pytest.approx(exact, rel=1e-5)
    assert abs(np.count_nonzero(sim.phi <= 0) * 4.0 / exact - 1.0) > 0.01  # counting


def test_steps_keep_the_courant_number_of_a_drift_that_speeds_up():
    # The drift callable is sampled across each step: no step drifts the front more than
    # cfl cells at the fastest sampled speed, nor grows it more than half a cell.
    h, cfl, growth = 2.0, 0.8, 0.05
    domain = _open_lake(n=64, h=h)
    phi0 = solver.seeds_to_phi(domain, [(40.0, 64.0, 8.0)])

    def speed(t):
        return 0.02 * (1.0 + t)

    sim = solver.Simulation(domain, phi0, growth=growth, drift=lambda t: (speed(t), 0.0),
                            cfl=cfl)
    times = [0.0]
    sim.advance(30.0, on_step=lambda s: times.append(s.time))
    t0, t1 = np.array(times[:-1]), np.array(times[1:])
    dt = t1 - t0
    assert np.all(dt * speed(t1) <= cfl * h * (1 + 1e-9))
    assert np.all(dt * growth <= 0.5 * h * (1 + 1e-9))
    reach = np.maximum(dt * speed(t1) / (cfl * h), dt * growth / (0.5 * h))
    # Not needlessly short: advance evens out the steps left, which costs at most half of
    # the stable step when only one or two remain.
    assert np.all(reach[:-1] > 0.5) and np.median(reach) > 0.7
    cx, _, _ = _circle_fit(sim)
    assert cx == pytest.approx(40.0 + 0.02 * (30.0 + 30.0**2 / 2), abs=0.1 * h)

"""The narrow band: phi is clamped away from the front and the work follows the front."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

import solver


def _sim(n, **kwargs):
    domain = solver.Domain(np.zeros((n, n), dtype=bool), 1.0)
    phi0 = solver.seeds_to_phi(domain, [(30.0, 30.0, 8.0)])
    return solver.Simulation(domain, phi0, **kwargs)


def test_far_from_the_front_phi_is_clamped_to_the_band():
    sim = _sim(96, growth=0.2, drift=(0.1, 0.05))
    sim.advance(20.0)
    exact_r = 8.0 + 0.2 * 20.0
    x, y = sim.domain.coordinates()
    r = np.hypot(*np.meshgrid(x - 32.0, y - 31.0))
    far_out = r > exact_r + sim.width / 1.0 + 3.0
    far_in = r < exact_r - sim.width - 3.0
    np.testing.assert_array_equal(sim.phi[far_out], sim.width)
    np.testing.assert_array_equal(sim.phi[far_in], -sim.width)


def test_the_band_is_the_same_on_a_bigger_grid():
    small, big = _sim(64, growth=0.1), _sim(256, growth=0.1)
    for sim in (small, big):
        sim.advance(10.0)
    # The tiles a step touches (private, but this is what the cost follows).
    assert len(big._tiles) == len(small._tiles)
    np.testing.assert_array_equal(big.phi[:64, :64][:50, :50], small.phi[:50, :50])


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_reinitialize_now_keeps_the_front(dtype):
    domain = solver.Domain(np.zeros((80, 80), dtype=bool), 1.0)
    phi0 = solver.seeds_to_phi(domain, [(40.0, 40.0, 15.0)], dtype=dtype)
    x, y = domain.coordinates()
    xx, yy = np.meshgrid(x, y)
    squeezed = phi0 * (1.5 + 0.5 * np.sin(xx / 6.0))  # same front, |grad| from 1 to 2
    sim = solver.Simulation(domain, squeezed.astype(dtype), reinit_every=0)
    a0 = sim.covered_area()
    sim.reinitialize()
    assert sim.reinits == 1
    assert sim.covered_area() == pytest.approx(a0, rel=1e-3)
    near = np.abs(phi0) < 3.0
    assert np.abs(sim.phi[near] - phi0[near]).max() < 0.05


def test_memory_is_a_few_full_grid_arrays():
    # The budget: about a dozen full-grid arrays at any time. Count what a
    # simulation allocates (kernels already loaded), at construction and while stepping.
    warm = _sim(64, growth=0.1, drift=(np.zeros((64, 64)), np.zeros((64, 64))))
    warm.advance(2.0)
    n = 400
    full = n * n * 8
    domain = solver.Domain(np.zeros((n, n), dtype=bool), 1.0)
    phi0 = solver.seeds_to_phi(domain, [(200.0, 200.0, 30.0)])
    drift = (np.full((n, n), 0.2), np.zeros((n, n)))
    tracemalloc.start()
    try:
        sim = solver.Simulation(domain, phi0, growth=0.1, drift=drift)
        held, peak = tracemalloc.get_traced_memory()
        # phi, its work and coefficient arrays, the drift's two, the land's distance and
        # layers, phi before a step and the arrival map: ten at most, a dozen at the peak
        assert held < 10 * full and peak < 12 * full
        tracemalloc.reset_peak()
        before = tracemalloc.get_traced_memory()[0]
        sim.advance(10.0)
        sim.covered_area()
        assert tracemalloc.get_traced_memory()[1] - before < 0.5 * full
    finally:
        tracemalloc.stop()


def test_steps_reinitialise_a_sheared_patch_without_moving_its_front():
    # A shear u = a (y - yc) squeezes the level sets (|grad phi| drifts from 1) but maps
    # the circle exactly: (x, y) came from (x - a (y - yc) t, y). Redistancing keeps the
    # outer band a distance and never touches the values within three cells of the front.
    n, a, t = 96, 0.02, 60.0
    domain = solver.Domain(np.zeros((n, n), dtype=bool), 1.0)
    x, y = domain.coordinates()
    xx, yy = np.meshgrid(x, y)
    drift = (a * (yy - 48.0), np.zeros((n, n)))
    phi0 = solver.seeds_to_phi(domain, [(48.0, 48.0, 14.0)])
    outer, inner = {}, {}
    for every in (0, 2):
        sim = solver.Simulation(domain, phi0, drift=drift, reinit_every=every)
        sim.advance(t)
        gy, gx = np.gradient(sim.phi)
        error = np.abs(np.hypot(gx, gy) - 1.0)
        far = (np.abs(sim.phi) >= 3.5) & (np.abs(sim.phi) < 6.0)
        outer[every] = error[far].mean()
        inner[every] = error[np.abs(sim.phi) < 2.0].mean()
        pts = sim.front().points
        back = pts[:, 0] - a * (pts[:, 1] - 48.0) * t
        assert np.abs(np.hypot(back - 48.0, pts[:, 1] - 48.0) - 14.0).max() < 0.2
        assert (sim.reinits > 0) == (every > 0)
    assert outer[0] > 0.2 and outer[2] < 0.15
    assert inner[2] == pytest.approx(inner[0], abs=0.02)

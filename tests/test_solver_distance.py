"""signed_distance, seeds_to_phi and reinitialize against analytic distances."""

from __future__ import annotations

import numpy as np
import pytest

import solver


def _circle_grid(n=96, h=0.5, origin=(10.0, -20.0)):
    solid = np.zeros((n, n), dtype=bool)
    domain = solver.Domain(solid, h, origin=origin)
    x, y = domain.coordinates()
    return domain, np.meshgrid(x, y)


def test_signed_distance_of_a_circle_is_its_distance():
    domain, (xx, yy) = _circle_grid()
    cx, cy, r = 34.0, 3.0, 12.0
    exact = np.hypot(xx - cx, yy - cy) - r
    h = domain.spacing[0]
    sd = solver.signed_distance(exact <= 0, h)
    # The mask only knows the circle to within half a cell (its staircase edge): so much.
    assert np.abs(sd - exact).max() < 0.51 * h
    assert sd[exact < -h].max() < 0 and sd[exact > h].min() > 0


def test_signed_distance_has_unit_gradient():
    domain, (xx, yy) = _circle_grid()
    exact = np.hypot(xx - 34.0, yy - 3.0) - 12.0
    h = domain.spacing[0]
    sd = solver.signed_distance(exact <= 0, h)
    gy, gx = np.gradient(sd, h)
    norm = np.hypot(gx, gy)
    away = (np.abs(exact) > 2 * h) & (np.hypot(xx - 34.0, yy - 3.0) > 2 * h)
    away[:2, :] = away[-2:, :] = away[:, :2] = away[:, -2:] = False
    assert np.median(np.abs(norm[away] - 1.0)) < 0.005
    assert np.mean(np.abs(norm[away] - 1.0) < 0.1) > 0.98


def test_signed_distance_with_anisotropic_spacing():
    inside = np.zeros((20, 40), dtype=bool)
    inside[:, :10] = True  # edge half-way between columns 9 and 10
    sd = solver.signed_distance(inside, (2.0, 0.5))
    x = 2.0 * np.arange(40) - 19.0
    near = np.abs(x) < 12.0
    np.testing.assert_allclose(sd[7, near], x[near], atol=1e-9)
    np.testing.assert_allclose(sd[7], x, atol=0.75 + 1e-9)


def test_seeds_to_phi_is_the_analytic_union_of_circles():
    domain, (xx, yy) = _circle_grid()
    seeds = [(20.0, -5.0, 4.0), (40.0, 10.0, 6.5)]
    phi = solver.seeds_to_phi(domain, seeds)
    exact = np.minimum(np.hypot(xx - 20.0, yy + 5.0) - 4.0, np.hypot(xx - 40.0, yy - 10.0) - 6.5)
    np.testing.assert_allclose(phi, exact, atol=1e-12)
    assert phi.dtype == np.float64
    assert solver.seeds_to_phi(domain, seeds, dtype=np.float32).dtype == np.float32


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_reinitialize_keeps_the_front_and_restores_distance(dtype):
    domain, (xx, yy) = _circle_grid()
    h = domain.spacing[0]
    r = np.hypot(xx - 34.0, yy - 3.0)
    exact = r - 12.0
    # Same zero contour, smoothly rescaled: |grad| between 0.5 and 2.5.
    distorted = (exact * (1.5 + np.sin(xx / 4.0) * np.cos(yy / 5.0))).astype(dtype)
    out = solver.reinitialize(distorted, h, width=6.0)
    assert out.dtype == dtype
    near = np.abs(exact) < 4 * h
    # Sub-cell accurate: the front does not move by a tenth of a cell.
    assert np.abs(out[near] - exact[near]).max() < 0.1 * h
    far = np.abs(exact) > 7 * h
    np.testing.assert_allclose(np.abs(out[far]), 6.0 * h, rtol=1e-6)


def test_reinitialize_keeps_a_straight_front_exactly():
    x = np.arange(30) * 1.0
    phi = np.tile(2.5 * (x - 13.37), (12, 1))  # |grad| = 2.5, front at x = 13.37
    out = solver.reinitialize(phi, 1.0, width=5.0)
    np.testing.assert_allclose(out[5], np.clip(x - 13.37, -5, 5), atol=1e-9)

"""Solid walls: land is never covered, a patch held against the shore survives and spreads."""

from __future__ import annotations

import numpy as np
import pytest

import solver


def _bay(ny=60, nx=120, h=2.0, shore=90):
    """Water with land on the east from column ``shore`` on, a rim of land, an island."""
    solid = np.zeros((ny, nx), dtype=bool)
    solid[:, shore:] = True
    solid[0, :] = solid[-1, :] = True
    solid[:, 0] = True
    solid[8:14, 40:46] = True  # an island
    return solver.Domain(solid, h, origin=(500.0, 1000.0)), solid


def test_domain_classifies_interior_and_boundary_solid():
    domain, solid = _bay()
    layer = domain.layer
    assert (layer[~solid] == 0).all()
    assert (layer[solid] >= 1).all()
    assert (layer[:, 90][1:-1] == 1).all() and (layer[30, 91] == 2)
    assert layer[10, 40] == 1 and layer[10, 41] == 2 and layer[10, 42] == 3
    assert domain.water_area() == pytest.approx(np.count_nonzero(~solid) * 4.0)
    np.testing.assert_array_equal(
        np.asarray(domain.grid["solid"]).reshape(solid.shape), solid.astype(np.uint8)
    )


@pytest.mark.parametrize("growth", [0.0, 0.04, -0.01])
def test_onshore_drift_never_covers_land_and_the_patch_survives(growth):
    domain, solid = _bay()
    phi0 = solver.seeds_to_phi(domain, [(500.0 + 80.0, 1000.0 + 60.0, 20.0)])
    sim = solver.Simulation(domain, phi0, growth=growth, drift=(1.0, 0.2))
    lowest = []
    sim.advance(300.0, on_step=lambda s: lowest.append(s.phi[solid].min()))
    assert min(lowest) > 0.0
    shore = sim.phi[:, 89] <= 0
    assert shore.any(), "the patch vanished into the land"
    assert sim.covered_area() > 0.0
    # Nothing of the patch is left in open water far from the shore.
    assert not (sim.phi[:, :80] <= 0).any()


def test_a_patch_held_at_the_shore_spreads_along_it():
    domain, solid = _bay()
    phi0 = solver.seeds_to_phi(domain, [(500.0 + 150.0, 1000.0 + 60.0, 12.0)])
    sim = solver.Simulation(domain, phi0, growth=0.05, drift=(1.0, 0.0))
    sim.advance(100.0)
    rows0 = np.nonzero(sim.phi[:, 89] <= 0)[0]
    sim.advance(200.0)
    rows1 = np.nonzero(sim.phi[:, 89] <= 0)[0]
    assert rows0.size and rows1.size > rows0.size + 4
    assert rows1.min() < rows0.min() and rows1.max() > rows0.max()
    assert (sim.phi[solid] > 0).all()


def test_growth_against_an_island_stops_at_its_shore():
    domain, solid = _bay()
    # A patch just west of the island (columns 40-45, rows 8-13), growing into it.
    phi0 = solver.seeds_to_phi(domain, [(500.0 + 70.0, 1000.0 + 22.0, 6.0)])
    sim = solver.Simulation(domain, phi0, growth=0.2)
    sim.advance(150.0)
    assert (sim.phi[solid] > 0).all()
    # The patch has wrapped round the island: covered water on its far (east) side.
    assert (sim.phi[8:14, 47] <= 0).any()
    # The front keeps away from the island's points.
    pts = sim.front().points
    assert pts[:, 0].min() >= 500.0 + 2.0 - 1e-3


def test_tangential_drift_along_a_wall_keeps_the_shape():
    ny, nx = 64, 128
    solid = np.zeros((ny, nx), dtype=bool)
    solid[:10, :] = True  # a straight south shore, its face at y = 9.5 cells
    domain = solver.Domain(solid, 1.0)
    # A half-disc resting on the shore.
    phi0 = solver.seeds_to_phi(domain, [(30.0, 12.0, 10.0)])
    sim = solver.Simulation(domain, phi0, drift=(0.5, 0.0))
    a0 = sim.covered_area()
    sim.advance(100.0)
    assert (sim.phi[solid] > 0).all()
    x, y = domain.coordinates()
    xx, yy = np.meshgrid(x, y)
    dist = np.hypot(xx - 80.0, yy - 12.0) - 10.0
    expect = (dist <= 0.0) & ~solid
    clear = np.abs(dist) > 0.25  # leave out the points that the exact circle grazes
    np.testing.assert_array_equal((sim.phi <= 0)[clear], expect[clear])
    assert sim.covered_area() == pytest.approx(a0, rel=0.02)

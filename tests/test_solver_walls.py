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
    a0 = sim.covered_area()
    lowest = []
    sim.advance(300.0, on_step=lambda s: lowest.append(s.phi[solid].min()))
    assert min(lowest) > 0.0
    shore = sim.phi[:, 89] <= 0
    assert shore.any(), "the patch vanished into the land"
    # Scum pushed onto the shore piles up there: without growth it keeps its area (a
    # mat that cannot enter the land), with growth it gains, with die-off it loses.
    area = sim.covered_area()
    if growth == 0.0:
        assert area == pytest.approx(a0, rel=0.05)
    elif growth > 0.0:
        assert area > a0
    else:
        assert 0.0 < area < a0


def test_the_papers_wall_rule_alone_loses_a_patch_pushed_onshore():
    # walls="paper" (equations 6-8 only) is kept for comparison: the body of the patch
    # keeps its full onshore drift and is lost at the shore, where the mat is not.
    domain, solid = _bay()
    phi0 = solver.seeds_to_phi(domain, [(500.0 + 80.0, 1000.0 + 60.0, 20.0)])
    areas = {}
    for walls in ("paper", "congestion"):
        sim = solver.Simulation(domain, phi0, drift=(1.0, 0.2), walls=walls)
        a0 = sim.covered_area()
        sim.advance(300.0)
        assert (sim.phi[solid] > 0).all()
        areas[walls] = sim.covered_area() / a0
    assert areas["paper"] < 0.5 < 0.95 < areas["congestion"]


def test_a_patch_held_at_the_shore_spreads_along_it():
    domain, solid = _bay()
    phi0 = solver.seeds_to_phi(domain, [(500.0 + 150.0, 1000.0 + 60.0, 12.0)])
    sim = solver.Simulation(domain, phi0, growth=0.05, drift=(1.0, 0.0))
    sim.advance(20.0)
    rows0 = np.nonzero(sim.phi[:, 89] <= 0)[0]
    sim.advance(20.0)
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
    # The front stays on the water side of the island's shore, half-way between its
    # points (x 580-590, y 1016-1026) and the water points around them. (Marching squares
    # cut a convex corner of the shore by up to 0.09 cell, 0.17 m here: the patch covers
    # the water up to the shore, whose signed distance is round at a corner.)
    pts = sim.front().points
    cut = 0.1 * 2.0
    inside = ((pts[:, 0] > 579.0 + cut) & (pts[:, 0] < 591.0 - cut)
              & (pts[:, 1] > 1015.0 + cut) & (pts[:, 1] < 1027.0 - cut))
    assert not inside.any()
    assert (np.abs(pts[:, 0] - 579.0) < 0.05).any()  # it does reach the west shore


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
    clear[10] = np.abs(dist[10]) > 1.0  # on the shore row, where the front meets the shore
    np.testing.assert_array_equal((sim.phi <= 0)[clear], expect[clear])
    assert sim.covered_area() == pytest.approx(a0, rel=0.03)


def test_wall_velocity_is_the_papers_boundary_condition():
    # Equations 6-8: interior solid points get the solid's velocity (0); a boundary point
    # with water to its west (L) gets u = -u(west) (so u = 0 on the wall between them) and
    # keeps v (slip); with water to its south (B), v = -v(south) and u is kept.
    domain, solid = _bay()
    seeds = [(500.0 + 170.0, 1000.0 + 60.0, 10.0), (500.0 + 150.0, 1000.0 + 108.0, 6.0)]
    sim = solver.Simulation(domain, solver.seeds_to_phi(domain, seeds), drift=(0.7, 0.3),
                            walls="paper")
    sim.step()
    ux, uy = sim.velocity()
    j = 30
    assert ux[j, 90] == pytest.approx(-ux[j, 89]) and ux[j, 89] == pytest.approx(0.7)
    assert uy[j, 90] == pytest.approx(0.3)
    assert ux[j, 93] == 0.0 and uy[j, 93] == 0.0
    top = solid.shape[0] - 1  # the north rim: water to its south
    assert uy[top, 75] == pytest.approx(-uy[top - 1, 75]) and uy[top - 1, 75] == 0.3
    assert ux[top, 75] == pytest.approx(0.7)


@pytest.mark.parametrize("cfl", [0.9, 4.0])
@pytest.mark.parametrize("wall", ["straight", "diagonal"])
def test_a_patch_does_not_leak_through_a_wall_one_point_thick(wall, cfl):
    # Regression: the stencils reached across thin walls, whose extrapolated values mix
    # both sides, and the patch came out on the far side; with long steps the backtrace
    # also jumped a diagonal wall between its points.
    n = 80
    j, i = np.mgrid[0:n, 0:n]
    solid = (i == 40) if wall == "straight" else (i == j)
    far = (i > 40) if wall == "straight" else (i > j)
    domain = solver.Domain(solid, 1.0)
    centre = (30.0, 40.0) if wall == "straight" else (25.0, 50.0)
    drift = (1.0, 0.3) if wall == "straight" else (0.7, -0.7)
    phi0 = solver.seeds_to_phi(domain, [(*centre, 6.0)])
    sim = solver.Simulation(domain, phi0, growth=0.1, drift=drift, cfl=cfl)
    lowest = []
    sim.advance(80.0, on_step=lambda s: lowest.append(s.phi[solid].min()))
    assert min(lowest) > 0.0
    assert not (sim.phi[far] <= 0).any()
    assert (sim.phi[~far & ~solid] <= 0).any(), "the patch vanished into the wall"


def test_onshore_drift_does_not_cover_clear_shore():
    # Regression: a shore point that the drift pushes onshore lost growth * dt each step
    # even with no patch near it, and the shore filled up by itself (unless a
    # reinitialisation happened to reset it first).
    n = 80
    solid = np.zeros((n, n), dtype=bool)
    solid[:, :10] = True  # land on the west; the first water column is 10
    domain = solver.Domain(solid, 1.0)
    phi0 = solver.seeds_to_phi(domain, [(25.0, 40.0, 5.0)])
    sim = solver.Simulation(domain, phi0, growth=0.2, drift=(-0.01, 0.0), reinit_every=0)
    sim.advance(40.0)
    assert (sim.phi[:, 10] > 0).all()
    r = _front_radius(sim, 25.0 - 0.4, 40.0)
    assert np.abs(r - (5.0 + 0.2 * 40.0)).max() < 0.5


def _front_radius(sim, cx, cy):
    pts = sim.front().points
    return np.hypot(pts[:, 0] - cx, pts[:, 1] - cy)


def test_a_turning_drift_in_a_round_lake_creates_no_patch():
    # Regression: with land read as a copy of the shore's water, the shore under offshore
    # drift emitted the patch held there, and a patch with no growth filled the lake.
    n = 100
    j, i = np.mgrid[0:n, 0:n]
    solid = np.hypot(i - 49.5, j - 49.5) > 45.0
    domain = solver.Domain(solid, 1.0)

    def drift(t):
        return (np.cos(2 * np.pi * t / 300.0), np.sin(2 * np.pi * t / 300.0))

    sim = solver.Simulation(domain, solver.seeds_to_phi(domain, [(40.0, 50.0, 8.0)]),
                            drift=drift)
    a0 = sim.covered_area()
    areas, lowest = [], []

    def watch(s):
        areas.append(s.covered_area())
        lowest.append(s.phi[solid].min())

    sim.advance(300.0, on_step=watch)
    assert max(areas) < 1.01 * a0
    assert min(lowest) > 0.0


@pytest.mark.parametrize("cfl", [0.9, 4.0])
def test_offshore_drift_takes_a_patch_off_the_shore_whole(cfl):
    # Regression: with the wall's mirrored velocity the shore points stood still under
    # offshore drift and the patch streamed off them (its area more than doubled).
    n = 60
    solid = np.zeros((n, n), dtype=bool)
    solid[:, 40:] = True  # land on the east; the shore is at x = 39.5
    domain = solver.Domain(solid, 1.0)
    sim = solver.Simulation(domain, solver.seeds_to_phi(domain, [(36.0, 30.0, 5.0)]),
                            drift=(-1.0, 0.0), cfl=cfl)
    a0 = sim.covered_area()  # the disc, cut by the shore
    sim.advance(15.0)
    assert sim.covered_area() == pytest.approx(a0, rel=0.02)
    assert not (sim.phi[:, 30:] <= 0).any()
    x = sim.front().points[:, 0]
    assert x.min() == pytest.approx(36.0 - 5.0 - 15.0, abs=0.25)
    assert x.max() == pytest.approx(39.5 - 15.0, abs=0.75)


_H = 50.0


def _basin_covered_whole():
    """A 30 x 40 basin in land, covered up to its shore; drift onshore."""
    solid = np.ones((64, 80), dtype=bool)
    solid[17:47, 20:60] = False
    return solid, np.full(solid.shape, -10 * _H)


def _edge_strip():
    """Rows 0-119 of an open grid covered from edge to edge, a pier in the east."""
    j, i = np.mgrid[0:200, 0:100]
    solid = (i >= 80) & (j >= 100) & (j < 140)
    return solid, (j - 119.5) * _H


@pytest.mark.parametrize("case", [_basin_covered_whole, _edge_strip])
def test_the_band_hint_holds_every_covered_point(monkeypatch, case):
    # The simulation tells the projection and the area record where the patches are
    # (solver._simulation._tiles_window): a patch reaching the grid's open edge has
    # points far from any front and shore (here rows 0-89: the hint once missed them,
    # and the projection solved a third of the mat). Truth: the covered points.
    windows = []
    hint = solver._simulation._tiles_window

    def checked(tiles, phi, solid):
        window = hint(tiles, phi, solid)
        inside = np.zeros(phi.shape, dtype=bool)
        inside[window] = True
        windows.append(not ((phi <= 0) & ~solid & ~inside).any())
        return window

    monkeypatch.setattr(solver._simulation, "_tiles_window", checked)
    solid, phi0 = case()
    sim = solver.Simulation(solver.Domain(solid, _H), phi0, drift=(0.05, 0.02))
    for _ in range(3):
        sim.step()
    assert windows and all(windows)

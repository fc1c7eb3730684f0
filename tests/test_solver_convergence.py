"""Answers that do not depend on how they are computed (issue 7).

The same case split into 1, 24, 240 and 1000 ``advance`` calls, small patches in short steps,
channels one cell wide, and the classic benchmarks of level-set transport (Zalesak's slotted
disc, LeVeque's single vortex), each against a truth that does not come from the solver.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

import gis
import solver

DAY = 86400.0
KM_PER_DAY = 1000.0 / DAY  # m/s
SPLITS = (1, 24, 240, 1000)


def _open(ny, nx, h, origin=(0.0, 0.0)):
    return solver.Domain(np.zeros((ny, nx), dtype=bool), h, origin=origin)


def _areas_by_split(make, duration, on_step=None):
    """Final area of the same case advanced in n equal calls, for each n of SPLITS."""
    areas = {}
    for n in SPLITS:
        sim = make()
        for _ in range(n):
            sim.advance(duration / n, on_step=on_step)
        assert sim.time == pytest.approx(duration)
        areas[n] = sim.covered_area()
    return areas


def _spread(areas):
    values = np.array(list(areas.values()))
    return values.max() / values.min() - 1.0


# -- the same case in 1, 24, 240 and 1000 calls ------------------------------------------------


def test_open_water_result_does_not_depend_on_how_advance_is_called():
    # A growing disc drifting in open water: 1 km/day for a day on 50 m cells (20 cells of
    # growth, 35 + 17 cells of drift), far from the grid's edges.
    h = 50.0
    domain = _open(100, 100, h)
    r0, drift = 500.0, (0.02, 0.01)
    phi0 = solver.seeds_to_phi(domain, [(1500.0, 1500.0, r0)])

    def make():
        return solver.Simulation(domain, phi0, growth=KM_PER_DAY, drift=drift)

    areas = _areas_by_split(make, DAY)
    assert _spread(areas) <= 0.02, areas
    exact = np.pi * (r0 + KM_PER_DAY * DAY) ** 2  # the circle's analytic area
    for area in areas.values():
        assert area == pytest.approx(exact, rel=0.02)


def _meiliang_bay(cells=200):
    outline = gis.lake_at(120.2, 31.2)
    projection = gis.Projection.for_outline(outline)
    solid, spacing, origin = gis.rasterize(outline, projection, cells=cells)
    domain = solver.Domain(solid, spacing, origin)
    x, y = projection.forward(120.15, 31.48)
    return domain, float(x), float(y)


def test_a_bay_result_does_not_depend_on_how_advance_is_called():
    # Meiliang Bay (north of Taihu) on a 200-cell grid (350 m cells), growth 1 km/day for a
    # day; the patch starts 300 m short of the bay's west shore, so it is held against land
    # for most of the day, where the old solver eroded it at every step.
    domain, x, y = _meiliang_bay()
    j, i = domain.nearest_point(x, y)
    assert not domain.solid[j, i], "the seed point is on land at this resolution"
    shore_distance = ndimage.distance_transform_edt(~domain.solid)[j, i] * domain.spacing[0]
    r0 = 2500.0
    assert r0 < shore_distance < r0 + 0.5 * KM_PER_DAY * DAY  # it reaches the shore early
    phi0 = solver.seeds_to_phi(domain, [(x, y, r0)])
    lowest = []

    def make():
        return solver.Simulation(domain, phi0, growth=KM_PER_DAY)

    areas = _areas_by_split(make, DAY, lambda s: lowest.append(s.phi[domain.solid].min()))
    assert _spread(areas) <= 0.02, areas
    assert min(lowest) > 0.0, "land was covered"


# -- growing and shrinking circles -------------------------------------------------------------


@pytest.mark.parametrize(("r0", "speed"), [(6.0, 0.5), (30.0, -0.5)])
def test_growing_and_shrinking_circles_keep_their_analytic_area(r0, speed):
    h = 1.0
    domain = _open(80, 80, h, origin=(-40.0, -40.0))
    sim = solver.Simulation(domain, solver.seeds_to_phi(domain, [(0.3, -0.2, r0)]),
                            growth=speed)
    duration = 40.0
    for _ in range(8):  # in chunks: the analytic area holds at every chunk's end
        sim.advance(duration / 8)
        r = r0 + speed * sim.time
        assert np.sqrt(sim.covered_area() / np.pi) == pytest.approx(r, abs=0.25 * h)


# -- small patches -----------------------------------------------------------------------------


@pytest.mark.parametrize("how", ["step", "max_dt"])
def test_small_discs_drifting_in_short_steps_all_survive(how):
    # Discs of radius 1.2 cells (20 m cells) at sub-cell offsets, drifting at 6 cm/s for two
    # hours in one-minute steps (0.18 cells a step, 120 steps). The direction (30 degrees off
    # the x axis) moves every disc through changing sub-cell positions in both axes.
    h, r = 20.0, 1.2 * 20.0
    domain = _open(64, 48, h)
    offsets = [(0.0, 0.0), (0.5, 0.0), (0.25, 0.5), (0.5, 0.5), (0.7, 0.3), (0.1, 0.85)]
    centres = [((8 + ox) * h, (6 + 8 * k + oy) * h) for k, (ox, oy) in enumerate(offsets)]
    speed, angle = 0.06, np.radians(30.0)
    drift = (speed * np.cos(angle), speed * np.sin(angle))
    duration = 2 * 3600.0
    phi0 = solver.seeds_to_phi(domain, [(cx, cy, r) for cx, cy in centres])
    assert ndimage.label(phi0 <= 0)[1] == len(centres)
    if how == "step":
        sim = solver.Simulation(domain, phi0, drift=drift)
        for _ in range(120):
            assert sim.step(60.0) == 60.0
    else:
        sim = solver.Simulation(domain, phi0, drift=drift, max_dt=60.0)
        assert sim.advance(duration) >= 120
    assert sim.time == pytest.approx(duration)
    covered = sim.phi <= 0
    labels, count = ndimage.label(covered)
    assert count == len(centres), f"{count} of {len(centres)} discs left"
    for cx, cy in centres:
        ex, ey = cx + drift[0] * duration, cy + drift[1] * duration
        i, j = int(round(ex / h)), int(round(ey / h))
        # within a cell of the exact centre (21.6 cells downstream)
        assert sim.phi[j - 1:j + 2, i - 1:i + 2].min() < 0.0, (cx, cy)


# -- channels one cell wide ----------------------------------------------------------------------


def _two_basins(kind):
    """Two basins joined by a channel one cell wide: the solid, the channel's points in order
    and the first point of the second basin."""
    ny, nx = 40, 64
    solid = np.ones((ny, nx), dtype=bool)
    solid[2:20, 2:22] = False  # basin A
    if kind == "straight":
        solid[2:20, 42:62] = False  # basin B, east of A
        solid[11, 22:42] = False  # a straight channel 20 cells long
        path = [(11, i) for i in range(22, 42)]
        beyond = (11, 42)
    else:
        # a staircase: right, up, right, up... (4-connected, one cell wide), the raster of
        # a diagonal channel
        path = [(19, 22)]
        j, i = 19, 22
        for _ in range(12):
            i += 1
            path.append((j, i))
            j += 1
            path.append((j, i))
        solid[j + 1:38, i - 8:i + 12] = False  # basin B just north of the staircase's end
        for p in path:
            solid[p] = False
        beyond = (j + 1, i)
    return solid, path, beyond


@pytest.mark.parametrize("kind", ["straight", "staircase"])
def test_a_front_reaches_a_second_basin_through_a_one_cell_channel(kind):
    # Growth only, 1 km/day on 20 m cells. Times are taken between the channel's first point
    # and the first point of basin B, so that the basins' shapes do not enter the truth.
    h, g = 20.0, KM_PER_DAY
    solid, path, beyond = _two_basins(kind)
    domain = solver.Domain(solid, h)
    assert ndimage.label(~solid)[1] == 1  # 4-connected: one water body
    start = path[0]
    assert not solid[beyond]
    phi0 = solver.seeds_to_phi(domain, [(12.0 * h, 10.0 * h, 4.0 * h)])
    sim = solver.Simulation(domain, phi0, growth=g)
    reached = {}
    while len(reached) < 2 and sim.time < 10 * DAY:
        dt = sim.step()
        for name, p in (("in", start), ("out", beyond)):
            if name not in reached and sim.phi[p] <= 0:
                reached[name] = sim.time
        assert sim.phi[solid].min() > 0.0
    assert set(reached) == {"in", "out"}, f"the front never got through ({reached})"
    taken = reached["out"] - reached["in"]
    # The path length: water points connect through their edges (4-connected), so a front
    # runs the channel's links, straight or staircase (the staircase's straight diagonal,
    # up to sqrt(2) shorter, is not a path on this grid; scikit-fmm's upwind stencil gives
    # the links too).
    path_length = len(path) * h  # path[0] .. path[-1] then one more link into basin B
    slack = 1.5 * h / g + dt  # the front's sub-cell position, and a step to see it
    assert abs(taken - path_length / g) <= slack, (taken * g / h, len(path))


# -- Zalesak's slotted disc ----------------------------------------------------------------------


def _box(xx, yy, x0, x1, y0, y1):
    """Signed distance to the rectangle [x0, x1] x [y0, y1]."""
    cx, cy, hx, hy = (x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 2, (y1 - y0) / 2
    qx, qy = np.abs(xx - cx) - hx, np.abs(yy - cy) - hy
    return np.hypot(np.maximum(qx, 0), np.maximum(qy, 0)) + np.minimum(np.maximum(qx, qy), 0)


def zalesak():
    """The classic set-up: 100 x 100 cells, disc r 15 at (50, 75), slot 5 x 25, T = 628."""
    domain = _open(100, 100, 1.0)
    x, y = domain.coordinates()
    xx, yy = np.meshgrid(x, y)
    disc = np.hypot(xx - 50.0, yy - 75.0) - 15.0
    slot = _box(xx, yy, 47.5, 52.5, 60.0 - 5.0, 60.0 + 25.0)  # from the disc's bottom, 25 up
    phi0 = np.maximum(disc, -slot)
    period = 628.0
    w = 2 * np.pi / period
    drift = (-w * (yy - 50.0), w * (xx - 50.0))
    return domain, phi0, drift, period


def mismatch(phi, phi0):
    """The symmetric difference of two patches as a fraction of the first one's area."""
    return np.count_nonzero((phi <= 0) != (phi0 <= 0)) / np.count_nonzero(phi0 <= 0)


def test_zalesak_slotted_disc_after_one_turn():
    domain, phi0, drift, period = zalesak()
    sim = solver.Simulation(domain, phi0, drift=drift)
    a0 = sim.covered_area()
    assert a0 == pytest.approx(np.pi * 15**2 - 5 * 25, rel=0.03)  # the set-up is right
    sim.advance(period)
    assert sim.covered_area() == pytest.approx(a0, rel=0.01)
    assert mismatch(sim.phi, phi0) < 0.05


# -- LeVeque's single vortex ---------------------------------------------------------------------


def vortex(n=128, period=8.0):
    """Single vortex on the unit square, reversed by cos(pi t / T); disc r 0.15 at (.5, .75)."""
    h = 1.0 / n
    domain = _open(n, n, h, origin=(h / 2, h / 2))  # cell centres of the unit square
    x, y = domain.coordinates()
    xx, yy = np.meshgrid(x, y)
    u = -np.sin(np.pi * xx) ** 2 * np.sin(2 * np.pi * yy)
    v = np.sin(2 * np.pi * xx) * np.sin(np.pi * yy) ** 2

    def drift(t):
        c = np.cos(np.pi * t / period)
        return c * u, c * v

    phi0 = np.hypot(xx - 0.5, yy - 0.75) - 0.15
    return domain, phi0, drift, period


def test_leveque_single_vortex_comes_back():
    domain, phi0, drift, period = vortex()
    sim = solver.Simulation(domain, phi0, drift=drift)
    a0 = sim.covered_area()
    assert a0 == pytest.approx(np.pi * 0.15**2, rel=0.01)
    sim.advance(period / 2)
    assert sim.covered_area() == pytest.approx(a0, rel=0.02), "at T/2"
    sim.advance(period / 2)
    assert sim.covered_area() == pytest.approx(a0, rel=0.02), "at T"
    assert mismatch(sim.phi, phi0) < 0.12

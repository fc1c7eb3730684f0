"""The shore keeps the bloom (issue 7): scum pushed onshore piles up along the shore.

A patch pushed onto a straight or a wavy shore keeps its area and spreads along the shore;
when the drift turns offshore it leaves whole; with growth its area never falls, and never
exceeds what the same patch covers on open water; a patch grazing an island keeps its area.
Land is never covered. Every truth here is geometric (area without walls, land mask), none
comes from the solver.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

import solver

HOUR = 3600.0
DAY = 24 * HOUR
KM_PER_DAY = 1000.0 / DAY  # m/s
ONSHORE = 0.06  # m/s, 6 cm/s: a wind drift of about 2 m/s wind

H = 50.0  # m; the shore cases' cells
NY, NX = 200, 100  # 10 km along the shore, 5 km across
SHORE = 80  # the first land column of the straight shore
SEED = (55 * H, 100 * H, 10 * H)  # r 500 m, 15 cells (750 m, 3.5 h of drift) off the shore


def _shore(kind):
    """Land on the east: a straight shore, or one waving +/- 4 cells over 40 cells."""
    j, i = np.mgrid[0:NY, 0:NX]
    if kind == "straight":
        return i >= SHORE
    return i >= SHORE + 4.0 * np.sin(2 * np.pi * j / 40.0)


def _extent_along_shore(phi):
    rows = np.nonzero((phi <= 0).any(axis=1))[0]
    return (rows.max() - rows.min() + 1) * H if rows.size else 0.0


def _touches(phi, solid):
    return ((phi <= 0) & ndimage.binary_dilation(solid)).any()


def _outside_the_largest(covered):
    """Covered points not in the largest 4-connected patch."""
    labels, count = ndimage.label(covered)
    if count == 0:
        return 0
    sizes = np.bincount(labels.ravel())[1:]
    return int(sizes.sum() - sizes.max())


class _Watch:
    """Records the lowest phi on land after every step."""

    def __init__(self, solid):
        self.solid = solid
        self.lowest = np.inf

    def __call__(self, sim):
        self.lowest = min(self.lowest, float(sim.phi[self.solid].min()))


@pytest.mark.parametrize("kind", ["straight", "wavy"])
def test_onshore_drift_piles_the_patch_up_along_the_shore_then_it_leaves_whole(kind):
    solid = _shore(kind)
    domain = solver.Domain(solid, H)
    phi0 = solver.seeds_to_phi(domain, [SEED])

    def drift(t):  # onshore for a day, then offshore
        return (ONSHORE if t < DAY else -ONSHORE, 0.0)

    sim = solver.Simulation(domain, phi0, drift=drift)
    watch = _Watch(solid)
    a0 = sim.covered_area()
    extent0 = _extent_along_shore(sim.phi)
    for _ in range(24):
        sim.advance(HOUR, on_step=watch)
        area = sim.covered_area()
        assert area == pytest.approx(a0, rel=0.10), f"t = {sim.time / HOUR:g} h"
        # without walls the area is a0 for all time: the walls must not create any
        assert area <= 1.01 * a0, f"t = {sim.time / HOUR:g} h"
    assert watch.lowest > 0.0, "land was covered"
    assert _touches(sim.phi, solid), "the patch is not held at the shore"
    # Pushed for 20 h after contact, an incompressible mat spreads along the shore at the
    # order of the drift speed: 20 % wider than the disc is far above a cell's noise.
    extent = _extent_along_shore(sim.phi)
    assert extent > 1.2 * extent0, (extent0, extent)

    sim.advance(8 * HOUR, on_step=watch)  # 1.7 km offshore
    assert watch.lowest > 0.0, "land was covered"
    assert sim.covered_area() == pytest.approx(a0, rel=0.10)
    covered = sim.phi <= 0
    # One patch. The thin tails' tips may leave specks of a point or two (measured: 0 to
    # 0.3 of a cell's area, changing with the steps and the pressure's tolerance), below
    # what the grid resolves; a piece torn off the 330-point mat would be far more.
    assert _outside_the_largest(covered) <= 4, "it did not leave as one patch"
    to_land = ndimage.distance_transform_edt(~solid)
    assert to_land[covered].min() > 2.0, "still at the shore"


@pytest.mark.parametrize("kind", ["straight", "wavy"])
def test_a_growing_patch_at_the_shore_never_shrinks_nor_outgrows_open_water(kind):
    solid = _shore(kind)
    domain = solver.Domain(solid, H)
    growth, drift = KM_PER_DAY, (ONSHORE, 0.0)
    sim = solver.Simulation(domain, solver.seeds_to_phi(domain, [SEED]), growth=growth,
                            drift=drift)
    # The same patch and forcing on open water wide enough for the day's 5.2 km of drift.
    open_water = solver.Domain(np.zeros((NY, 2 * NX + 20), dtype=bool), H)
    free = solver.Simulation(open_water, solver.seeds_to_phi(open_water, [SEED]),
                             growth=growth, drift=drift)
    watch = _Watch(solid)
    before = sim.covered_area()
    for _ in range(24):
        sim.advance(HOUR, on_step=watch)
        free.advance(HOUR)
        area = sim.covered_area()
        assert area >= before, f"the area fell at t = {sim.time / HOUR:g} h"
        assert area <= 1.01 * free.covered_area(), f"area created at t = {sim.time / HOUR:g} h"
        before = area
    assert watch.lowest > 0.0, "land was covered"
    assert _touches(sim.phi, solid)


def test_a_patch_grazing_an_island_keeps_its_area():
    # 20 m cells; an island of radius 10 cells in the drift's path, the patch (radius 8)
    # overlapping it by 4 cells across the drift, so it slides along the island's flank.
    h = 20.0
    j, i = np.mgrid[0:80, 0:200]
    solid = np.hypot(i - 70.0, j - 40.0) <= 10.0
    domain = solver.Domain(solid, h)
    phi0 = solver.seeds_to_phi(domain, [(25 * h, (40 + 10 + 8 - 4) * h, 8 * h)])
    sim = solver.Simulation(domain, phi0, drift=(ONSHORE, 0.0))
    watch = _Watch(solid)
    a0 = sim.covered_area()
    sim.advance(7 * HOUR, on_step=watch)  # 75.6 cells: its centre ends 30 cells past the island
    assert watch.lowest > 0.0, "the island was covered"
    x = domain.coordinates()[0]
    covered = sim.phi <= 0
    centroid = (covered * x[None, :]).sum() / max(np.count_nonzero(covered), 1)
    assert centroid > (70 + 10 + 8) * h, "the patch has not passed the island"
    assert sim.covered_area() == pytest.approx(a0, rel=0.05)

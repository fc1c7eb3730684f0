"""From a scenario to a Case: lake grid, patches, growth, drift, terrain."""

from __future__ import annotations

import dataclasses
import tomllib

import numpy as np
import pytest

import solver
from app import forcing
from app.errors import ScenarioError
from app.scenario import default_scenario, parse_scenario
from app.setup import auto_seed, build_case, initial_phi, lake_grid, make_drift, make_growth

BASE = """
duration = "6 h"
[lake]
lake_at = [120.2, 31.2]
[grid]
cells = 60
[terrain]
show = false
"""


def scenario(extra: str = "", base: str = BASE, tmp=None):
    return parse_scenario(tomllib.loads(base + extra), source="t.toml", base=tmp)


@pytest.fixture(scope="module")
def grid():
    return lake_grid(scenario())


def test_lake_grid_and_case(grid):
    domain, projection, name = grid
    assert max(domain.shape) == 60 and domain.solid.any() and (~domain.solid).any()
    assert name == "Lake Tai (Taihu)"  # the gazetteer's name, not GSHHG's id
    case = build_case(scenario('[[seeds]]\nlon = 120.2\nlat = 31.2\nradius = "3 km"\n'))
    assert case.terrain is None
    assert case.lake_area_m2 == pytest.approx(domain.water_area())
    assert 2.0e9 < case.lake_area_m2 < 2.8e9  # Taihu is about 2,400 km^2
    assert case.simulation.covered_area() == pytest.approx(np.pi * 3000**2, rel=0.15)
    assert case.output_times[0] == 0 and case.output_times[-1] == 6 * 3600


def test_a_solver_setting_the_solver_refuses_names_the_file():
    with pytest.raises(ScenarioError, match=r"^t\.toml: .*cfl"):
        build_case(scenario("[solver]\ncfl = 50\n"))


def test_automatic_seed_is_on_open_water(grid):
    domain, projection, _ = grid
    x, y, r = auto_seed(domain)
    i, j = (round(v) for v in domain.index_of(x, y))
    assert not domain.solid[j, i] and r >= 2 * domain.spacing[0]
    phi = initial_phi(scenario(), domain, projection)
    assert (phi < 0).sum() > 0


def test_seed_outside_the_grid(grid):
    domain, projection, _ = grid
    with pytest.raises(ScenarioError, match=r"seed 1 \(lon 121.5000, lat 31.2000\) is outside"):
        initial_phi(scenario("[[seeds]]\nlon = 121.5\nlat = 31.2\n"), domain, projection)


def test_seed_on_land_names_the_nearest_water(grid):
    import re

    domain, projection, _ = grid
    with pytest.raises(ScenarioError) as caught:
        initial_phi(scenario("[[seeds]]\nlon = 120.6\nlat = 31.5\n"), domain, projection)
    message = str(caught.value)
    assert message.startswith("t.toml: seed 1 (lon 120.6000, lat 31.5000) is on land")
    km, lon, lat = map(
        float, re.search(r"is ([\d.]+) km away, at lon ([\d.]+), lat ([\d.]+)", message).groups()
    )
    x, y = projection.forward(lon, lat)
    i, j = (round(float(v)) for v in domain.index_of(x, y))
    assert not domain.solid[j, i]  # the suggested point is water
    x0, y0 = projection.forward(120.6, 31.5)
    assert np.hypot(x - x0, y - y0) / 1e3 == pytest.approx(km, abs=0.1)
    # and no water cell is nearer than the one named
    xs, ys = domain.coordinates()
    xx, yy = np.meshgrid(xs, ys)
    nearest = np.hypot(xx - x0, yy - y0)[~domain.solid].min()
    assert nearest / 1e3 == pytest.approx(km, abs=0.1)


def test_seed_map_outline_and_seeds_together(grid, tmp_path):
    import json

    domain, projection, _ = grid
    square = [[120.1, 31.1], [120.2, 31.1], [120.2, 31.2], [120.1, 31.2], [120.1, 31.1]]
    bloom = {"type": "Polygon", "coordinates": [square]}
    (tmp_path / "bloom.geojson").write_text(json.dumps(bloom))
    extra = '[seed_map]\nfile = "bloom.geojson"\n'
    phi = initial_phi(scenario(extra, tmp=tmp_path), domain, projection)
    cell = domain.spacing[0] * domain.spacing[1]
    km2 = (0.1 * 111.32 * np.cos(np.radians(31.15))) * (0.1 * 110.9)  # about 105 km^2
    assert np.count_nonzero(phi <= 0) * cell / 1e6 == pytest.approx(km2, rel=0.15)
    # its centre is where the square is
    x, y = projection.forward(120.15, 31.15)
    i, j = (round(float(v)) for v in domain.index_of(x, y))
    assert phi[j, i] < 0
    # with a seed as well: both patches
    extra += '[[seeds]]\nlon = 120.2\nlat = 31.45\nradius = "2 km"\n'
    both = initial_phi(scenario(extra, tmp=tmp_path), domain, projection)
    gained = np.count_nonzero(both <= 0) - np.count_nonzero(phi <= 0)
    assert gained * cell == pytest.approx(np.pi * 2000**2, rel=0.5)


def test_growth_raster_is_sampled_on_the_grid(grid, tmp_path):
    domain, projection, _ = grid
    (tmp_path / "g.asc").write_text(
        "ncols 2\nnrows 2\nxllcorner 119.0\nyllcorner 30.0\ncellsize 2.0\n"
        "NODATA_value -9999\n36 36\n36 36\n"
    )
    s = scenario('[growth]\nraster = "g.asc"\nunit = "m/h"\n', tmp=tmp_path)
    growth = make_growth(s, domain, projection)
    assert growth.shape == domain.shape
    np.testing.assert_allclose(growth, 0.01)  # 36 m/h


def test_drift_forms(grid, tmp_path):
    domain, projection, _ = grid
    start = None
    ux, uy = make_drift(
        scenario('[drift]\nspeed = "1 m/s"\ntowards = 90\n'), domain, projection, start
    )
    assert (ux, uy) == pytest.approx((1.0, 0.0), abs=1e-12)
    ux, uy = make_drift(
        scenario('[drift]\nwind_speed = "10 m/s"\nwind_from = 0\n'), domain, projection, start
    )
    assert (ux, uy) == pytest.approx((0.0, -0.3), abs=1e-12)  # a north wind drifts south
    np.savez(
        tmp_path / "f.npz",
        lon=[119.0, 121.0],
        lat=[30.0, 32.0],
        u=np.full((2, 2), 0.2),
        v=np.full((2, 2), -0.1),
    )
    ux, uy = make_drift(
        scenario('[drift]\nfield = "f.npz"\nfield_factor = 0.5\n', tmp=tmp_path),
        domain,
        projection,
        start,
    )
    assert ux.shape == domain.shape
    np.testing.assert_allclose(ux, 0.1)
    np.testing.assert_allclose(uy, -0.05)


def test_station_drift_sets_the_clock_and_a_step_limit(tmp_path):
    (tmp_path / "w.csv").write_text(
        "time,speed,direction\n2021-05-30T08:00:00+08:00,5,180\n2021-05-30T09:00:00+08:00,5,180\n"
    )
    s = scenario('[[seeds]]\nlon = 120.2\nlat = 31.2\n[drift]\nstation = "w.csv"\n', tmp=tmp_path)
    case = build_case(s)
    assert case.start.isoformat() == "2021-05-30T08:00:00+08:00"
    assert isinstance(case.simulation._drift_fn, forcing.StationDrift)
    case.simulation.advance(600.0)
    assert case.simulation.time == 600.0


def test_image_without_world_file_needs_a_width(tmp_path):
    import imageio.v3 as iio

    picture = np.full((40, 40, 3), 255, np.uint8)
    picture[8:32, 8:32] = (30, 60, 140)  # a blue square lake on white land
    iio.imwrite(tmp_path / "lake.png", picture)
    base = 'duration = "1 h"\n[lake]\nimage = "lake.png"\n'
    with pytest.raises(ScenarioError, match=r"no world file; give lake.width"):
        lake_grid(scenario("[grid]\ncells = 20\n", base=base, tmp=tmp_path))
    domain, projection, _ = lake_grid(
        scenario(
            'width = "4 km"\ncenter = [120.0, 31.0]\n[grid]\ncells = 20\n', base=base, tmp=tmp_path
        )
    )
    assert isinstance(domain, solver.Domain)
    assert domain.spacing[0] == pytest.approx(200.0)
    assert (projection.lon0, projection.lat0) == (120.0, 31.0)
    assert 0.2 < (~domain.solid).mean() < 0.5  # the square is (24/40)^2 = 0.36 of the image


def test_seed_map_cleaning_is_reported(grid, tmp_path):
    """A big square bloom plus a 100 m speck: the speck goes, and the start says so."""
    import json

    from app.setup import initial_start

    domain, projection, _ = grid
    square = [[120.1, 31.1], [120.2, 31.1], [120.2, 31.2], [120.1, 31.2], [120.1, 31.1]]
    s = 0.001  # about 100 m: narrower than min_patch
    speck = [[120.3, 31.3], [120.3 + s, 31.3], [120.3 + s, 31.3 + s], [120.3, 31.3 + s]]
    bloom = {"type": "MultiPolygon", "coordinates": [[square], [speck + [speck[0]]]]}
    (tmp_path / "bloom.geojson").write_text(json.dumps(bloom))
    extra = '[seed_map]\nfile = "bloom.geojson"\nmin_patch = "300 m"\n'
    phi, start = initial_start(scenario(extra, tmp=tmp_path), domain, projection)
    assert start.min_patch == 300.0 and start.work_spacing == pytest.approx((75.0, 75.0))
    speck_m2 = (s * 111.32e3 * np.cos(np.radians(31.3))) * (s * 110.9e3)
    # the speck, and a few pixels of the square's corners and staircase edges
    assert 0.4 * speck_m2 < start.removed_m2 < 1.6 * speck_m2 + 1e-3 * start.map_area_m2
    assert start.area_m2 == pytest.approx(start.map_area_m2 - start.removed_m2, rel=0.01)
    assert (phi == initial_phi(scenario(extra, tmp=tmp_path), domain, projection)).all()
    x, y = projection.forward(120.3 + s / 2, 31.3 + s / 2)
    i, j = (round(float(v)) for v in domain.index_of(x, y))
    assert phi[j, i] > 0  # the speck is gone
    # cleaning off: the speck stays in the map's area
    off = initial_start(scenario(extra.replace("300 m", "0 m"), tmp=tmp_path), domain, projection)
    assert off[1].removed_m2 == 0.0  # on a third of a cell: the map area within a few %
    assert off[1].map_area_m2 == pytest.approx(start.map_area_m2, rel=0.03)


def test_seeds_the_grid_does_not_resolve_are_noted():
    base = default_scenario()
    coarse = build_case(base.replace(grid=dataclasses.replace(base.grid, cells=40)))
    (note,) = [n for n in coarse.notes if n.startswith("seeds ")]
    # Taihu is about 76 km across: 1.9 km cells; the 1.2 km seeds need 0.6 km ones
    assert note.startswith("seeds 1, 2, 3 (radius from 1.2 km) are under 2 grid cells of 1.9")
    assert note.endswith("use --cells 128 or more")
    fine = build_case(base.replace(grid=dataclasses.replace(base.grid, cells=150)))
    assert not [n for n in fine.notes if n.startswith("seed")]

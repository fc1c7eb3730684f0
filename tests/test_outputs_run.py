"""What every run writes beyond its fronts: arrival.tif, isochrones, watch points, shore.

Each against a truth: the growth speed's travel time, the run's own phi at the isochrone's
hour, the projection's placement of a lon/lat, a patch driven onto one known shore.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv
import rasterio
from rasterio.transform import rowcol
from scipy import ndimage
from test_cli import assert_one_line_error, square_lake

import gis
from app.cli import main
from app.outputs.results import Results
from app.scenario import OutputSpec, load_scenario
from app.setup import build_case

GROWTH_M_PER_H = 300.0
LON0, LAT0, SIZE = 120.0, 31.0, 0.1  # a square lake of about 9.5 x 11 km
CENTRE = (LON0 + SIZE / 2, LAT0 + SIZE / 2)


def scenario_file(tmp_path: Path, body: str, points: str = "") -> Path:
    lake = square_lake(tmp_path / "lake.geojson", LON0, LAT0, SIZE, island=0.01,
                       island_at=(-0.35, -0.35))
    path = tmp_path / "case.toml"
    path.write_text(f"""
name = "square"
start = 2021-06-01T00:00:00+08:00
duration = "9 h"
[lake]
file = "{lake.name}"
[grid]
cells = 80
{body}
{points}
""")
    return path


def run(tmp_path: Path, body: str, points: str = "", *extra: str) -> Path:
    out = tmp_path / "out"
    rc = main(["run", str(scenario_file(tmp_path, body, points)), "--out", str(out),
               "--quiet", "--size", "160x120", *extra])
    assert rc == 0
    return out


GROWING = f"""
[[seeds]]
lon = {CENTRE[0]}
lat = {CENTRE[1]}
radius = "600 m"
[growth]
speed = "{GROWTH_M_PER_H} m/h"
[output]
every = "3 h"
isochrone_every = "3 h"
"""


@pytest.fixture(scope="module")
def growing_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("growing")
    points = tmp / "points.csv"
    # east of the seed: 2 km (reached after (2000 - 600) / 300 = 4.67 h) and 4 km (never)
    proj = gis.Projection(*CENTRE)
    rows = ["name,lon,lat"]
    for name, d in (("near intake", 2000.0), ("far beach", 4000.0)):
        lon, lat = proj.inverse(np.array([d]), np.array([0.0]))
        rows.append(f"{name},{lon[0]:.7f},{lat[0]:.7f}")
    points.write_text("\n".join(rows) + "\n")
    out = run(tmp, GROWING, "", "--points", str(points))
    return tmp, out


def read_csv(path: Path) -> list[dict]:
    with path.open() as handle:
        return list(csv.DictReader(handle))


def test_a_watch_point_is_reached_after_its_distance_over_the_growth_speed(growing_run):
    _, out = growing_run
    near, far = read_csv(out / "points.csv")
    cell_h = 130.0 / GROWTH_M_PER_H  # about a cell's travel time (80 cells over ~10 km)
    assert float(near["first_arrival_h"]) == pytest.approx((2000 - 600) / GROWTH_M_PER_H,
                                                           abs=0.5 * cell_h + 0.1)
    assert near["first_arrival"].startswith("2021-06-01T04:")
    assert float(near["hours_covered"]) == pytest.approx(9 - float(near["first_arrival_h"]),
                                                         abs=0.01)
    assert near["covered_at_end"] == "true"
    # inside the patch: minus the distance to its edge, r0 + growth * T - d
    edge_km = (600 + GROWTH_M_PER_H * 9 - 2000) / 1000
    assert float(near["front_distance_km"]) == pytest.approx(-edge_km, abs=0.15)
    assert far["first_arrival"] == "" and far["first_arrival_h"] == ""
    assert far["covered_at_end"] == "false" and float(far["hours_covered"]) == 0.0
    assert float(far["front_distance_km"]) == pytest.approx(4 - 3.3, abs=0.15)


def test_arrival_tif_is_placed_where_the_projection_says(growing_run):
    _, out = growing_run
    described = json.loads((out / "run.json").read_text())
    proj = gis.Projection(**described["projection"])
    ny, nx = described["grid"]["shape"]
    with rasterio.open(out / "arrival.tif") as tif:
        hours = tif.read(1)
        assert tif.crs.to_epsg() is None and "aeqd" in tif.crs.to_proj4()
        assert (tif.height, tif.width) == (ny, nx)
        # the point 2 km east of the seed, by the file's own georeference
        x, y = proj.forward(np.array([CENTRE[0]]), np.array([CENTRE[1]]))
        x, y = float(x[0]) + 2000.0, float(y[0])
        row, col = rowcol(tif.transform, x, y)
        value = hours[row, col]
    phi = pv.read(out / "phi_final.vti")
    dx, dy = described["grid"]["spacing"]
    ox, oy = described["grid"]["origin"]
    i, j = round((x - ox) / dx), round((y - oy) / dy)
    assert (ny - 1 - row, col) == (j, i)  # north up: row 0 is the grid's last row
    cell_h = min(dx, dy) / GROWTH_M_PER_H
    assert value == pytest.approx((np.hypot(i * dx + ox - x + 2000, j * dy + oy - y) - 600)
                                  / GROWTH_M_PER_H, abs=0.6 * cell_h + 0.1)
    solid = np.asarray(phi["solid"]).reshape(ny, nx).astype(bool)
    final = np.asarray(phi["phi"]).reshape(ny, nx)
    never = np.flipud(np.isnan(hours))
    # NaN exactly on land and on the water never covered
    assert np.array_equal(never, solid | (final > 0) & never)
    assert not never[~solid & (final <= 0)].any()
    assert np.all(hours[~np.isnan(hours)] >= 0) and np.nanmax(hours) <= 9.0


def test_isochrones_lie_on_the_front_at_their_hour(growing_run):
    _, out = growing_run
    described = json.loads((out / "run.json").read_text())
    proj = gis.Projection(**described["projection"])
    dx, dy = described["grid"]["spacing"]
    ox, oy = described["grid"]["origin"]
    ny, nx = described["grid"]["shape"]
    features = json.loads((out / "isochrones.geojson").read_text())["features"]
    assert [f["properties"]["hours"] for f in features] == [3.0, 6.0, 9.0]
    for feature in features:
        hour = feature["properties"]["hours"]
        k = described["times_s"].index(hour * 3600.0)
        phi = np.asarray(pv.read(out / described["phi"][k])["phi"]).reshape(ny, nx)
        lines = feature["geometry"]["coordinates"]
        if feature["geometry"]["type"] == "LineString":
            lines = [lines]
        lonlat = np.concatenate([np.asarray(line) for line in lines])
        x, y = proj.forward(lonlat[:, 0], lonlat[:, 1])
        on = ndimage.map_coordinates(phi, [(y - oy) / dy, (x - ox) / dx], order=1)
        assert np.abs(on).max() <= min(dx, dy), hour  # within a cell of the front
        # and the ring is the circle of radius r0 + growth * hour
        cx, cy = proj.forward(np.array([CENTRE[0]]), np.array([CENTRE[1]]))
        radius = np.hypot(x - cx[0], y - cy[0])
        assert np.median(radius) == pytest.approx(600 + GROWTH_M_PER_H * hour, abs=0.5 * dx)


ONSHORE = f"""
[[seeds]]
lon = {CENTRE[0] + 0.3 * SIZE}
lat = {CENTRE[1]}
radius = "800 m"
[drift]
speed = "5 cm/s"
towards = 90
[output]
frames = 4
shore_segment = "1 km"
"""


def test_a_patch_driven_onto_one_shore_reaches_its_segments_and_no_other(tmp_path):
    out = run(tmp_path, ONSHORE)
    described = json.loads((out / "run.json").read_text())
    proj = gis.Projection(**described["projection"])
    shore = json.loads((out / "shore.geojson").read_text())["features"]
    assert shore, "no shore segment reached"
    east_x = proj.forward(np.array([LON0 + SIZE]), np.array([CENTRE[1]]))[0][0]
    for feature in shore:
        lonlat = np.asarray(feature["geometry"]["coordinates"])
        x, y = proj.forward(lonlat[:, 0], lonlat[:, 1])
        assert np.all(np.abs(x - east_x) < 400.0), feature["properties"]  # the east shore
        # the patch (0.8 km radius) arrives at 3 km east in (3000 - 800 - 2 * 1300) / 0.05 s
        assert feature["properties"]["first_reached_h"] < 9.0
    rows = read_csv(out / "shore.csv")
    last = [r for r in rows if float(r["time_s"]) == 9 * 3600.0]
    covered = sum(float(r["covered_length_m"]) for r in last)
    # the patch is a disc 1.6 km across pressed onto the straight shore: it lines at least
    # its diameter of it, and not the whole shore
    assert 1600.0 <= covered < 6000.0
    reached = {f["properties"]["segment"] for f in shore}
    assert {int(r["segment"]) for r in last if float(r["covered_length_m"]) > 0} <= reached


def test_a_watch_point_on_land_or_off_the_grid_is_one_line_naming_it(tmp_path, capsys):
    path = scenario_file(tmp_path, GROWING, f"""
[[points]]
name = "Shore pump"
lon = {LON0 - 0.02}
lat = {CENTRE[1]}
""")
    rc = main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"])
    assert_one_line_error(capsys, rc, "Shore pump", "outside the lake")
    assert not (tmp_path / "out").exists()
    island = (CENTRE[0] - 0.35 * SIZE, CENTRE[1] - 0.35 * SIZE)
    points = tmp_path / "p.csv"
    points.write_text(f"name,lon,lat\nIsland jetty,{island[0]},{island[1]}\n")
    rc = main(["run", str(scenario_file(tmp_path, GROWING)), "--points", str(points),
               "--out", str(tmp_path / "out"), "--quiet"])
    assert_one_line_error(capsys, rc, "Island jetty", "on land")
    points.write_text("name,lon\nA,120\n")
    rc = main(["run", str(scenario_file(tmp_path, GROWING)), "--points", str(points),
               "--out", str(tmp_path / "out"), "--quiet"])
    assert_one_line_error(capsys, rc, "p.csv", "lat")


def test_watch_points_do_not_depend_on_the_output_schedule(tmp_path):
    path = scenario_file(tmp_path, GROWING, f"""
[[points]]
name = "P"
lon = {CENTRE[0] + 0.015}
lat = {CENTRE[1] + 0.01}
""")
    scenario = load_scenario(path)
    firsts = []
    for frames in (2, 40):
        case = build_case(scenario.replace(output=OutputSpec(frames=frames)))
        results = Results(case)
        sim = case.simulation
        for t in case.output_times[1:]:
            sim.advance(float(t - sim.time), on_step=results.update)
        firsts.append((results.points.tracker.first[0], results.points.tracker.covered_s[0]))
    (a0, c0), (a1, c1) = firsts
    assert np.isfinite(a0)
    assert a1 == pytest.approx(a0, abs=60.0) and c1 == pytest.approx(c0, abs=60.0)


def test_shore_impact_does_not_depend_on_the_output_schedule(tmp_path):
    # steps of at most 5 min whatever the schedule: what is left is the solver's own step
    # error (without it, 2 output times step 2500 s and 40 step 830 s, and a segment the
    # patch grazes is first reached 10 min apart), and the tracker adds none of its own
    step = 300.0
    scenario = load_scenario(scenario_file(tmp_path, ONSHORE + '[solver]\nmax_dt = "5 min"\n'))
    found = []
    for frames in (2, 40):
        output = OutputSpec(frames=frames, shore_segment=scenario.output.shore_segment)
        case = build_case(scenario.replace(output=output))
        results = Results(case)
        sim = case.simulation
        for t in case.output_times[1:]:
            sim.advance(float(t - sim.time), on_step=results.update)
        found.append((results.shore.first_reached(), results.shore.hours_covered()))
    (first0, hours0), (first1, hours1) = found
    reached = np.isfinite(first0)
    assert reached.any() and np.array_equal(reached, np.isfinite(first1))
    np.testing.assert_allclose(first1[reached], first0[reached], atol=step)
    np.testing.assert_allclose(hours1, hours0, atol=step / 3600.0)
    assert hours0[reached].max() > 1.0  # covered for hours, not one output time


def test_too_many_isochrones_are_refused_before_the_run(tmp_path, capsys):
    path = scenario_file(tmp_path, GROWING.replace('isochrone_every = "3 h"',
                                                    'isochrone_every = "1 s"'))
    rc = main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"])
    assert_one_line_error(capsys, rc, "output.isochrone_every = 1 s", "at most 500")
    assert not (tmp_path / "out").exists()

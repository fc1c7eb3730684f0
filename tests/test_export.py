from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from datetime import UTC, datetime, timedelta, timezone

import numpy as np
import pytest
import pyvista as pv

from app import export
from app._atomic import MANIFEST, Staging, atomic_path


def disc_phi(n=41, h=1.0, holes=False):
    y, x = np.mgrid[0:n, 0:n] * h
    c = (n - 1) * h / 2
    r = np.hypot(x - c, y - c)
    if holes:  # an annulus: covered for 5 < r < 12
        return np.abs(r - 8.5) - 3.5
    return r - 10.0


def assert_valid_fronts(doc: dict, bounds: tuple[float, float, float, float]) -> list:
    """Check a fronts.geojson document as RFC 7946 asks; return its polygons.

    Every feature has ``time_s``; every ring is closed with 4 or more points; exteriors are
    anticlockwise and holes clockwise; every hole lies inside its exterior; every
    coordinate is inside ``bounds`` (lon0, lat0, lon1, lat1).
    """
    from matplotlib.path import Path as MplPath

    assert doc["type"] == "FeatureCollection"
    polygons = []
    for feature in doc["features"]:
        assert feature["type"] == "Feature"
        assert isinstance(feature["properties"]["time_s"], float)
        geometry = feature["geometry"]
        assert geometry["type"] in ("Polygon", "MultiPolygon")
        parts = geometry["coordinates"]
        parts = parts if geometry["type"] == "MultiPolygon" else [parts]
        for part in parts:
            rings = [np.array(r, dtype=float) for r in part]
            for k, ring in enumerate(rings):
                assert len(ring) >= 4 and np.array_equal(ring[0], ring[-1])
                assert (export.ring_area(ring) > 0) == (k == 0)  # right-hand rule
                lon0, lat0, lon1, lat1 = bounds
                assert np.all((lon0 <= ring[:, 0]) & (ring[:, 0] <= lon1))
                assert np.all((lat0 <= ring[:, 1]) & (ring[:, 1] <= lat1))
            outer = MplPath(rings[0])
            for hole in rings[1:]:
                assert outer.contains_points(hole[:-1]).all(), "a hole outside its exterior"
            polygons.append(rings)
    return polygons


def identity(x, y):
    return np.asarray(x), np.asarray(y)


def test_area_csv():
    start = datetime(2021, 5, 30, 8, 0, tzinfo=timezone(timedelta(hours=8)))
    text = export.area_csv([0, 3600], [1e6, 2.5e6], 1e8, start)
    lines = text.splitlines()
    assert lines[0] == "time_s,time,area_m2,area_km2,percent_of_lake"
    assert lines[2] == "3600,2021-05-30T09:00:00+08:00,2500000.000000,2.500000,2.500000"
    assert datetime.fromisoformat(lines[2].split(",")[1]) == start + timedelta(hours=1)
    naive = export.area_csv([90], [0.0], 1e8, datetime(2024, 7, 1, 6, 0))
    assert naive.splitlines()[1].startswith("90,2024-07-01T06:01:30,")  # no zone: no offset


def test_disc_polygon_matches_the_circle():
    polygons = export.covered_polygons(disc_phi(), None, 1.0, (0.0, 0.0))
    assert len(polygons) == 1 and len(polygons[0]) == 1
    ring = polygons[0][0]
    assert np.all(ring[0] == ring[-1])
    assert export.ring_area(ring) == pytest.approx(np.pi * 100, rel=0.01)
    assert np.hypot(ring[:, 0] - 20, ring[:, 1] - 20) == pytest.approx(10, abs=0.05)


def test_annulus_keeps_its_hole_with_the_right_hand_rule():
    polygons = export.covered_polygons(disc_phi(holes=True), None, 2.0, (100.0, -50.0))
    ((outer, hole),) = polygons
    assert export.ring_area(outer) > 0 > export.ring_area(hole)
    assert export.ring_area(outer) + export.ring_area(hole) == pytest.approx(
        np.pi * (24**2 - 10**2), rel=0.02
    )
    assert outer[:, 0].min() == pytest.approx(100 + 40 - 24, abs=0.1)


def test_two_patches_and_an_island_inside_one():
    phi = np.minimum(disc_phi(), np.roll(disc_phi(), 0, axis=0))
    phi = np.concatenate([phi, disc_phi()], axis=1)  # two discs side by side
    solid = np.zeros(phi.shape, bool)
    solid[18:23, 18:23] = True  # an island in the first disc
    polygons = export.covered_polygons(phi, solid, 1.0, (0.0, 0.0))
    assert len(polygons) == 2
    assert sorted(len(p) for p in polygons) == [1, 2]  # one has the island as a hole
    feature = export.front_feature(polygons, identity, 60.0)
    assert feature["geometry"]["type"] == "MultiPolygon"
    assert feature["properties"] == {"time_s": 60.0}


def test_nothing_covered_gives_an_empty_multipolygon():
    polygons = export.covered_polygons(np.ones((5, 5)), None, 1.0, (0, 0))
    assert polygons == []
    feature = export.front_feature(polygons, identity, 0.0)
    assert feature["geometry"] == {"type": "MultiPolygon", "coordinates": []}


def test_land_is_never_covered():
    solid = np.zeros((41, 41), bool)
    solid[:, :20] = True
    polygons = export.covered_polygons(disc_phi(), solid, 1.0, (0, 0))
    ((ring,),) = polygons
    assert ring[:, 0].min() >= 19.5


def test_front_feature_orientation_in_lonlat_and_time(tmp_path):
    from datetime import datetime

    polygons = export.covered_polygons(disc_phi(holes=True), None, 1.0, (0, 0))

    def mirrored(x, y):  # a projection that flips orientation must not flip the output
        return -np.asarray(x) / 1e5, np.asarray(y) / 1e5

    feature = export.front_feature(
        polygons, mirrored, 10.0, when=datetime(2021, 5, 30, 8), properties={"area_km2": 1.0}
    )
    outer, hole = (np.array(r) for r in feature["geometry"]["coordinates"])
    assert export.ring_area(outer) > 0 > export.ring_area(hole)
    assert feature["properties"]["time"] == "2021-05-30T08:00:00"
    path = tmp_path / "fronts.geojson"
    export.write_geojson(path, [feature], name="test")
    doc = json.loads(path.read_text())
    assert doc["type"] == "FeatureCollection" and doc["name"] == "test"
    assert [p.name for p in tmp_path.iterdir()] == ["fronts.geojson"]


def test_vti_and_pvd_round_trip(tmp_path):
    grid = pv.ImageData(dimensions=(4, 3, 1), spacing=(2.0, 2.0, 1.0))
    grid.point_data["phi"] = np.arange(12, dtype=np.float32)
    export.write_image(tmp_path / "phi_0000.vti", grid)
    export.write_pvd(tmp_path / "phi.pvd", [(0.0, "phi_0000.vti"), (3600.0, "phi_0001.vti")])
    back = pv.read(tmp_path / "phi_0000.vti")
    np.testing.assert_array_equal(back["phi"], grid["phi"])
    root = ET.parse(tmp_path / "phi.pvd").getroot()
    sets = root.findall("./Collection/DataSet")
    assert [(d.get("timestep"), d.get("file")) for d in sets] == [
        ("0", "phi_0000.vti"),
        ("3600", "phi_0001.vti"),
    ]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["phi.pvd", "phi_0000.vti"]


def test_atomic_path_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("boom")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_staging_commits_and_aborts(tmp_path):
    out = tmp_path / "out"
    (out / "frames").mkdir(parents=True)
    (out / "frames" / "frame_0009.png").write_text("stale")
    staging = Staging(out)
    (staging.path("frames/frame_0000.png")).write_text("new")
    staging.path("area.csv").write_text("a")
    elsewhere = tmp_path / "movie.gif"
    staging.elsewhere(elsewhere).write_text("gif")
    staging.commit()
    listing = [MANIFEST, "area.csv", "frames"]
    assert sorted(p.name for p in out.iterdir()) == listing
    # a file bloomfront did not write (the manifest does not list it) is kept
    assert sorted(p.name for p in (out / "frames").iterdir()) == [
        "frame_0000.png",
        "frame_0009.png",
    ]
    assert elsewhere.read_text() == "gif"
    staging = Staging(out)
    staging.path("area.csv").write_text("half")
    staging.abort()
    assert (out / "area.csv").read_text() == "a"
    assert sorted(p.name for p in out.iterdir()) == listing


def test_specks_below_a_cell_fraction_are_left_out():
    # one point a hair under zero is a speck of about 1e-12 of a cell, not a patch
    phi = disc_phi()
    phi[5, 5] = -1e-6
    polygons = export.covered_polygons(phi, None, 1.0, (0.0, 0.0))
    assert len(polygons) == 1
    assert export.ring_area(polygons[0][0]) == pytest.approx(np.pi * 100, rel=0.01)


def test_rings_that_rounding_flattens_are_never_written_clockwise():
    polygons = export.covered_polygons(disc_phi(holes=True), None, 1.0, (0.0, 0.0))

    def scaled(factor):  # rings a few 1e-7 degrees across: 7 digits flatten the smaller
        return lambda x, y: (np.asarray(x) * factor, np.asarray(y) * factor)

    feature = export.front_feature(polygons, scaled(1e-8), 0.0)
    (exterior,) = feature["geometry"]["coordinates"]  # the hole rounds to no area: left out
    assert export.ring_area(np.array(exterior)) > 0
    flat = export.front_feature(polygons, scaled(1e-9), 0.0)  # all of it rounds to a point
    assert flat["geometry"] == {"type": "MultiPolygon", "coordinates": []}


def test_front_across_the_antimeridian_is_split_at_180():
    import gis

    projection = gis.Projection(180.0, -17.0)
    polygons = export.covered_polygons(disc_phi(holes=True), None, 500.0, (-10000, -10000))
    feature = export.front_feature(polygons, projection.inverse, 0.0)
    assert feature["geometry"]["type"] == "MultiPolygon"
    parts = feature["geometry"]["coordinates"]
    assert len(parts) == 2  # the annulus, cut in two C shapes
    east, west = sorted(parts, key=lambda p: -p[0][0][0])
    assert_valid_fronts(
        {"type": "FeatureCollection", "features": [feature]}, (-180, -18, 180, -16)
    )
    assert np.array(east[0])[:, 0].min() > 179 and np.array(east[0])[:, 0].max() == 180.0
    assert np.array(west[0])[:, 0].max() < -179 and np.array(west[0])[:, 0].min() == -180.0


def test_percent_of_lake_is_at_most_100():
    import solver

    solid = np.ones((40, 50), bool)
    solid[4:36, 4:46] = False
    solid[10:14, 30:38] = True  # an island
    solid[30:36, 4:9] = True  # a corner of land
    domain = solver.Domain(solid, 25.0)
    sim = solver.Simulation(domain, np.full(solid.shape, -1e3), growth=0.01)
    sim.advance(600.0)
    start = datetime(2024, 1, 1, tzinfo=UTC)
    text = export.area_csv([600.0], [sim.covered_area()], domain.water_area(), start)
    percent = float(text.splitlines()[1].split(",")[4])
    assert percent == pytest.approx(100.0, abs=1e-6)


def test_vtk_files_carry_their_georeference(tmp_path):
    import pyproj

    import gis
    import solver
    from app.case import Case
    from app.run import snapshot

    projection = gis.Projection(120.2, 31.2)
    domain = solver.Domain(np.zeros((30, 40), bool), 100.0, origin=(-2000.0, -1500.0))
    sim = solver.Simulation(domain, solver.seeds_to_phi(domain, [(0.0, 0.0, 500.0)]))
    case = Case(
        "t",
        sim,
        projection,
        domain.water_area(),
        np.array([0.0, 60.0]),
        datetime(2024, 7, 1, tzinfo=UTC),
    )
    export.write_image(tmp_path / "phi.vti", snapshot(case))
    grid = pv.read(tmp_path / "phi.vti")
    assert np.allclose(grid.field_data["centre_lonlat"], [120.2, 31.2])
    crs = pyproj.CRS.from_wkt(str(grid.field_data["crs_wkt"][0]))
    to_crs = pyproj.Transformer.from_crs(4326, crs, always_xy=True)
    corners = np.asarray(grid.field_data["corners_lonlat"])
    x, y = to_crs.transform(corners[:, 0], corners[:, 1])
    x0, x1, y0, y1 = grid.bounds[:4]
    assert np.allclose(x, [x0, x1, x1, x0], atol=0.01) and np.allclose(
        y, [y0, y0, y1, y1], atol=0.01
    )

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import pyvista as pv

from app import export
from app._atomic import Staging, atomic_path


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
    text = export.area_csv([0, 3600], [1e6, 2.5e6], 1e8)
    lines = text.splitlines()
    assert lines[0] == "time_s,area_m2,area_km2,percent_of_lake"
    assert lines[2] == "3600,2500000.000000,2.500000,2.500000"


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
    assert sorted(p.name for p in out.iterdir()) == ["area.csv", "frames"]
    assert [p.name for p in (out / "frames").iterdir()] == ["frame_0000.png"]
    assert elsewhere.read_text() == "gif"
    staging = Staging(out)
    staging.path("area.csv").write_text("half")
    staging.abort()
    assert (out / "area.csv").read_text() == "a"
    assert sorted(p.name for p in out.iterdir()) == ["area.csv", "frames"]

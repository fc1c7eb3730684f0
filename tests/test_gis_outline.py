"""gis outlines: read_outline (GeoJSON, Shapefile), lake_at (GSHHG), geodesic_area."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest

import gis
from gis import GISError, Outline, geodesic_area, lake_at, read_outline
from gis.outline import ring_area

SQUARE = [[120.0, 31.0], [120.1, 31.0], [120.1, 31.1], [120.0, 31.1], [120.0, 31.0]]
HOLE = [[120.04, 31.04], [120.06, 31.04], [120.06, 31.06], [120.04, 31.06], [120.04, 31.04]]


def write(tmp_path, doc, name="lake.geojson"):
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return path


@pytest.fixture(scope="module")
def osm(shared_data):
    return read_outline(shared_data / "taihu_outline.geojson")


# --- GeoJSON ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "doc",
    [
        {"type": "Polygon", "coordinates": [SQUARE, HOLE]},
        {"type": "Polygon", "coordinates": [SQUARE[::-1], HOLE[::-1]]},
        {"type": "MultiPolygon", "coordinates": [[SQUARE, HOLE]]},
        {
            "type": "Feature",
            "properties": {"name": "Sq"},
            "geometry": {"type": "Polygon", "coordinates": [SQUARE, HOLE]},
        },
        {
            "type": "FeatureCollection",
            "features": [
                {
                    "type": "Feature",
                    "properties": {},
                    "geometry": {"type": "Polygon", "coordinates": [SQUARE, HOLE]},
                }
            ],
        },
    ],
    ids=["polygon", "reversed", "multipolygon", "feature", "collection"],
)
def test_geojson_kinds_and_orientation(tmp_path, doc):
    outline = read_outline(write(tmp_path, doc))
    assert isinstance(outline, Outline)
    assert len(outline.exteriors) == 1 and len(outline.holes) == 1
    assert ring_area(outline.exteriors[0]) > 0  # exteriors CCW
    assert ring_area(outline.holes[0]) < 0  # holes CW
    assert len(outline.exteriors[0]) == 4  # stored open
    assert outline.bounds == pytest.approx((120.0, 31.0, 120.1, 31.1))
    assert outline.source.endswith("lake.geojson")


def test_multipolygon_two_lakes_and_legacy_crs(tmp_path):
    far = (np.array(SQUARE) + [0.5, 0.0]).tolist()
    outline = read_outline(
        write(tmp_path, {"type": "MultiPolygon", "coordinates": [[SQUARE], [far]]})
    )
    assert len(outline.polygons) == 2 and outline.bounds[2] == pytest.approx(120.6)
    # legacy GeoJSON 2008 "crs" member in UTM 51N
    import pyproj

    tr = pyproj.Transformer.from_crs(4326, 32651, always_xy=True)
    utm = np.column_stack(tr.transform(*np.array(SQUARE).T)).tolist()
    doc = {
        "type": "Polygon",
        "coordinates": [utm],
        "crs": {"type": "name", "properties": {"name": "EPSG:32651"}},
    }
    back = read_outline(write(tmp_path, doc, "utm.geojson"))
    assert back.bounds == pytest.approx((120.0, 31.0, 120.1, 31.1), abs=1e-9)


def test_osm_outline(osm):
    assert len(osm.polygons) == 1 and len(osm.holes) == 60
    assert osm.name == "Taihu Lake"
    assert osm.bounds == pytest.approx((119.89251, 30.92630, 120.64145, 31.54989), abs=1e-5)
    assert osm.n_vertices == 9271 - 61  # closing vertices dropped
    assert "Taihu Lake" in repr(osm)


def test_geodesic_area_osm_net(osm):
    assert geodesic_area(osm) / 1e6 == pytest.approx(2357.29, abs=0.01)
    outer = Outline(((osm.exteriors[0], ()),), source="outer")
    assert geodesic_area(outer) / 1e6 == pytest.approx(2451.86, abs=0.01)


@pytest.mark.parametrize(
    ("name", "km2", "holes"),
    [
        ("taihu_outline_gshhs_f.geojson", 2422.40, 2),
        ("taihu_outline_ne10m.geojson", 2507.12, 0),
        ("taihu_watermask_gf.geojson", 2186.93, 34),
        ("taihu_watermask_gf_utm51n.shp", 2186.93, 34),
    ],
)
def test_real_outlines(shared_data, name, km2, holes):
    outline = read_outline(shared_data / name)
    assert len(outline.holes) == holes
    assert geodesic_area(outline) / 1e6 == pytest.approx(km2, abs=0.01)


def test_shapefile_utm_matches_geojson(shared_data):
    shp = read_outline(shared_data / "taihu_watermask_gf_utm51n.shp")
    gj = read_outline(shared_data / "taihu_watermask_gf.geojson")
    assert shp.bounds == pytest.approx(gj.bounds, abs=1e-6)
    assert shp.bounds == pytest.approx((119.89143, 30.92799, 120.48414, 31.54864), abs=1e-5)


def test_shapefile_written_here_lonlat_and_prj(tmp_path):
    import shapefile

    base = tmp_path / "sq"
    with shapefile.Writer(str(base), shapeType=shapefile.POLYGON) as w:
        w.field("name", "C")
        # shapefile rule: exterior clockwise, hole counter-clockwise
        ext = [list(p) for p in SQUARE[::-1]]
        w.poly([ext, HOLE])
        w.record("sq")
    outline = read_outline(base.with_suffix(".shp"))
    assert len(outline.holes) == 1
    assert outline.bounds == pytest.approx((120.0, 31.0, 120.1, 31.1))
    # the same rings in UTM zone 51N with an ESRI .prj: converted back to lon/lat
    import pyproj

    to_utm = pyproj.Transformer.from_crs(4326, 32651, always_xy=True)
    utm = tmp_path / "utm"
    with shapefile.Writer(str(utm), shapeType=shapefile.POLYGON) as w:
        w.field("name", "C")
        w.poly([np.column_stack(to_utm.transform(*np.array(r).T)).tolist() for r in (ext, HOLE)])
        w.record("sq")
    utm.with_suffix(".prj").write_text(pyproj.CRS.from_epsg(32651).to_wkt("WKT1_ESRI"))
    back = read_outline(utm.with_suffix(".shp"))
    assert back.bounds == pytest.approx((120.0, 31.0, 120.1, 31.1), abs=1e-9)
    assert geodesic_area(back) == pytest.approx(geodesic_area(outline), rel=1e-9)


def test_from_rings_and_read_only():
    outline = Outline.from_rings(np.array(SQUARE), [np.array(HOLE)], source="made", name="sq")
    assert len(outline.holes) == 1 and outline.name == "sq" and outline.source == "made"
    with pytest.raises(ValueError, match="read-only"):
        outline.exteriors[0][0, 0] = 0.0


def test_geodesic_area_engines_agree():
    outline = lake_at(120.2, 31.2)
    a = geodesic_area(outline)
    b = geodesic_area(outline, engine="geographiclib")
    assert a == pytest.approx(b, rel=1e-12)


# --- lake_at -----------------------------------------------------------------------------


def test_lake_at_taihu():
    t = time.perf_counter()
    taihu = lake_at(120.2, 31.2)
    first = time.perf_counter() - t
    assert first < 3.0
    assert len(taihu.exteriors) == 1 and len(taihu.holes) == 2  # Xishan, Mashan
    outer = Outline(((taihu.exteriors[0], ()),))
    assert geodesic_area(outer) / 1e6 == pytest.approx(2519.2, abs=0.05)
    assert geodesic_area(taihu) / 1e6 == pytest.approx(2422.40, abs=0.05)
    sizes = sorted(geodesic_area(Outline(((h, ()),))) / 1e6 for h in taihu.holes)
    assert sizes == pytest.approx([31.47, 65.36], abs=0.01)
    assert taihu.bounds == pytest.approx((119.89056, 30.92166, 120.60111, 31.54139), abs=1e-4)
    t = time.perf_counter()
    assert lake_at(120.3, 31.3) is taihu  # cached
    assert time.perf_counter() - t < 0.5


def test_lake_at_matches_shared_gshhs_file(shared_data):
    ref = read_outline(shared_data / "taihu_outline_gshhs_f.geojson")
    taihu = lake_at(120.2, 31.2)
    assert taihu.n_vertices == ref.n_vertices
    assert taihu.bounds == pytest.approx(ref.bounds, abs=1e-5)  # the file rounds to 1e-5
    assert geodesic_area(taihu) == pytest.approx(geodesic_area(ref), rel=1e-5)
    for ours, theirs in zip(taihu.rings, ref.rings, strict=True):
        assert len(ours) == len(theirs)
        assert geodesic_area(Outline(((ours, ()),))) == pytest.approx(
            geodesic_area(Outline(((theirs, ()),))), rel=1e-4
        )


def test_lake_at_other_lake():
    # Lake Geneva (Lac Léman)
    geneva = lake_at(6.5, 46.45)
    assert 520e6 < geodesic_area(geneva) < 590e6  # published 580 km^2; GSHHG 538


# --- bad input -----------------------------------------------------------------------------


def test_missing_file(tmp_path):
    with pytest.raises(GISError, match=r"nope\.geojson: outline file not found"):
        read_outline(tmp_path / "nope.geojson")


def test_malformed_json(tmp_path):
    path = tmp_path / "bad.geojson"
    path.write_text('{"type": "Polygon", "coordinates": [[[120, 31], ')
    with pytest.raises(GISError, match=r"bad\.geojson: not valid JSON"):
        read_outline(path)


def test_not_geojson(tmp_path):
    with pytest.raises(GISError, match=r"not a GeoJSON object"):
        read_outline(write(tmp_path, [1, 2, 3]))


def test_unknown_format(tmp_path):
    path = tmp_path / "lake.kml"
    path.write_text("<kml/>")
    with pytest.raises(GISError, match=r"lake\.kml: unknown outline format"):
        read_outline(path)


@pytest.mark.parametrize(
    "doc",
    [
        {"type": "Polygon", "coordinates": [[[120, 31], [120.1, 31], [120.2, 31], [120, 31]]]},
        {"type": "LineString", "coordinates": [[120, 31], [121, 32]]},
        {"type": "FeatureCollection", "features": []},
    ],
    ids=["collinear", "line", "empty"],
)
def test_geometry_with_no_area(tmp_path, doc):
    with pytest.raises(GISError, match=r"lake\.geojson: the geometry has no area"):
        read_outline(write(tmp_path, doc))


def test_projected_coordinates_in_geojson(tmp_path):
    doc = {
        "type": "Polygon",
        "coordinates": [
            [[204000, 3424000], [259000, 3424000], [259000, 3493000], [204000, 3424000]]
        ],
    }
    with pytest.raises(
        GISError,
        match=r"lake\.geojson: coordinate \(204000, 3.424e\+06\) "
        r"is not lon/lat.*projected",
    ):
        read_outline(write(tmp_path, doc))


def test_shapefile_without_prj_in_metres(tmp_path, shared_data):
    for ext in ("shp", "shx", "dbf"):
        (tmp_path / f"m.{ext}").write_bytes(
            (shared_data / f"taihu_watermask_gf_utm51n.{ext}").read_bytes()
        )
    with pytest.raises(GISError, match=r"m\.shp: .* is not lon/lat.*\.prj"):
        read_outline(tmp_path / "m.shp")


def test_unknown_prj(tmp_path, shared_data):
    for ext in ("shp", "shx", "dbf"):
        (tmp_path / f"m.{ext}").write_bytes(
            (shared_data / f"taihu_watermask_gf_utm51n.{ext}").read_bytes()
        )
    (tmp_path / "m.prj").write_text('PROJCS["Made_Up",GEOGCS["nothing"],FOO[1]]')
    with pytest.raises(GISError, match=r"m\.prj: unknown projection .*Made_Up"):
        read_outline(tmp_path / "m.shp")


def test_broken_shapefile(tmp_path):
    (tmp_path / "x.shp").write_bytes(b"not a shapefile at all")
    with pytest.raises(GISError, match=r"x\.shp: cannot read the shapefile"):
        read_outline(tmp_path / "x.shp")


def test_point_in_no_lake():
    with pytest.raises(GISError, match=r"no lake in GSHHG .* lon=0\.0, lat=0\.0"):
        lake_at(0.0, 0.0)
    with pytest.raises(GISError, match=r"lake_at: \(204000\.0, 3424000\.0\) is not lon/lat"):
        lake_at(204000.0, 3424000.0)


def test_point_on_island():
    with pytest.raises(GISError, match=r"on an island in GSHHG lake 180564"):
        lake_at(120.27, 31.11)  # Xishan


def test_public_names():
    for name in (
        "read_outline",
        "Outline",
        "Projection",
        "rasterize",
        "lake_at",
        "geodesic_area",
        "GISError",
    ):
        assert name in gis.__all__
    assert issubclass(GISError, ValueError)


@pytest.mark.parametrize(
    ("doc", "message"),
    [
        ({"type": "MultiPolygon", "coordinates": 5}, "malformed polygon coordinates"),
        ({"type": "Polygon", "coordinates": [[["a", "b"], [1, 2], [3, 4]]]}, "malformed"),
        ({"type": "FeatureCollection", "features": 5}, "the geometry has no area"),
        ({"type": "Feature", "geometry": None, "properties": None}, "the geometry has no area"),
        (
            {
                "type": "Polygon",
                "crs": {"type": "name", "properties": 5},
                "coordinates": [[[204000, 3424000], [259000, 3424000], [259000, 3493000]]],
            },
            "is not lon/lat",
        ),
    ],
    ids=["multipolygon-number", "strings", "features-number", "null-geometry", "crs-props"],
)
def test_malformed_geojson_members(tmp_path, doc, message):
    with pytest.raises(GISError, match=rf"lake\.geojson: .*{message}"):
        read_outline(write(tmp_path, doc))


def test_polygon_with_a_degenerate_exterior_is_left_out(tmp_path):
    # the exterior is too short to be a ring: its hole must not become a lake
    doc = {"type": "MultiPolygon", "coordinates": [[[[0, 0], [1, 1]], HOLE], [SQUARE]]}
    outline = read_outline(write(tmp_path, doc))
    assert len(outline.polygons) == 1 and not outline.holes
    assert outline.bounds == pytest.approx((120.0, 31.0, 120.1, 31.1))


def test_a_path_where_an_outline_is_expected():
    with pytest.raises(GISError, match=r"rasterize: got the path 'lake\.geojson'.*read_outline"):
        gis.rasterize("lake.geojson", cells=100)
    with pytest.raises(GISError, match=r"geodesic_area: int is not a gis\.Outline"):
        geodesic_area(3)
    with pytest.raises(GISError, match=r"Projection\.for_outline: NoneType is not"):
        gis.Projection.for_outline(None)

"""gis: what a careless user gives every public function and file reader gets one GISError.

Each bad input is made here, in tmp_path; each must raise gis.GISError (never TypeError,
AttributeError, RecursionError, cv2.error or pyproj's errors) with a message that names
the file or the argument and what is wrong.
"""

from __future__ import annotations

import json
import struct
import zlib

import imageio.v3 as iio
import numpy as np
import pytest
from PIL import Image, TiffImagePlugin, TiffTags

import gis
from app.cli import main
from gis import GISError, Outline, Projection

LOCAL_CS = (
    'LOCAL_CS["CAD drawing",LOCAL_DATUM["Unknown",0],UNIT["metre",1],'
    'AXIS["X",EAST],AXIS["Y",NORTH]]'
)
SQUARE = [[120.0, 31.0], [120.1, 31.0], [120.1, 31.1], [120.0, 31.1], [120.0, 31.0]]
HEADER = "ncols 3\nnrows 3\nxllcorner 119.9\nyllcorner 30.9\ncellsize 0.1\n"


def geojson(tmp_path, coordinates, kind="Polygon", name="lake.geojson"):
    path = tmp_path / name
    path.write_text(json.dumps({"type": kind, "coordinates": coordinates}))
    return path


@pytest.fixture(scope="module")
def square():
    return Outline.from_rings(np.array(SQUARE), source="square")


@pytest.fixture(scope="module")
def small_grid(square):
    projection = Projection.for_outline(square)
    return (*gis.rasterize(square, projection, cells=40, margin=6), projection)


# --- wrong types in the library ---------------------------------------------------------


def test_wrong_argument_types_name_the_argument(square, small_grid):
    solid, spacing, origin, projection = small_grid
    cases = [
        (lambda: gis.read_outline(5), r"read_outline: path=5 \(type int\) is not a file path"),
        (lambda: gis.read_dem(5), r"read_dem: path=5 \(type int\) is not a file path"),
        (lambda: gis.read_image(5), r"read_image: path=5 \(type int\) is not a file path"),
        (lambda: gis.read_outline(""), r"read_outline: path is empty"),
        (
            lambda: gis.rasterize(square, "aeqd", cells=40),
            r"rasterize: projection='aeqd' \(type str\) is not a gis\.Projection",
        ),
        (
            lambda: gis.terrain(solid, spacing, origin, "aeqd", dem="dem.asc"),
            r"terrain: projection='aeqd' .* is not a gis\.Projection",
        ),
        (
            lambda: gis.terrain(solid, spacing, "centre"),
            r"terrain: origin='centre' must be two finite numbers",
        ),
        (
            lambda: gis.sample_image(5, projection, solid.shape, spacing, origin),
            r"image=5 \(type int\) is not a gis\.GeoImage",
        ),
        (
            lambda: gis.voxelize_geoimage("x.png", projection, solid.shape, spacing, origin),
            r"image='x\.png' \(type str\) is not a gis\.GeoImage.*read_image",
        ),
        (
            lambda: gis.read_bloom_map(5, projection, solid.shape, spacing, origin),
            r"read_bloom_map: source=5 \(type int\) is not a file path",
        ),
        (
            lambda: gis.read_bloom_map(np.zeros((4, 4)), None, solid.shape, spacing, origin),
            r"read_bloom_map: projection=None .* is not a gis\.Projection",
        ),
        (lambda: Outline(5), r"polygons must be a sequence of \(exterior, holes\) pairs"),
        (lambda: Outline([5]), r"each polygon must be an \(exterior, holes\) pair"),
        (lambda: Outline.from_rings("abc"), r"a ring must be a list of \[lon, lat\] positions"),
        (
            lambda: gis.GeoImage(np.zeros((4, 4, 3), np.uint8), transform=(0, 0, 0, 0, 1, 2)),
            r"transform=.* must be the six finite numbers A D B E C F",
        ),
        (lambda: gis.GeoImage(np.ones((4, 4), complex)), r"dtype complex128 are not an image"),
    ]
    for call, message in cases:
        with pytest.raises(GISError, match=message):
            call()


def test_a_crs_of_the_wrong_type_is_named(tmp_path):
    path = geojson(tmp_path, [SQUARE])
    with pytest.raises(GISError, match=r"lake\.geojson: crs=<object .*\(type object\)"):
        gis.read_outline(path, crs=object())
    with pytest.raises(GISError, match=r"crs=True \(type bool\) is not a CRS"):
        gis.read_outline(path, crs=True)


def test_nan_hint_is_refused_before_it_becomes_pixels():
    rgb = np.zeros((40, 40, 3), np.uint8)
    rgb[10:30, 10:30] = (20, 40, 200)
    rgb[:8] = (200, 180, 100)
    for hint in (np.array([[np.nan, 5.0]]), (np.nan, 0, 10, 10)):
        with pytest.raises(GISError, match=r"hint must be numbers"):
            gis.segment_water(rgb, hint=hint)


# --- outline geometry -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("coordinates", "kind", "message"),
    [
        (
            [[[120.0, 31.0], [120.1, 31.1], [120.1, 31.0], [120.0, 31.1], [120.0, 31.0]]],
            "Polygon",
            r"the polygon is not valid: a ring .* crosses itself .* near lon 120\.050000, "
            r"lat 31\.050000; fix the outline in a GIS",
        ),
        (
            [SQUARE, [[121.0, 31.0], [121.1, 31.0], [121.1, 31.1], [121.0, 31.0]]],
            "Polygon",
            r"the polygon is not valid: an island \(hole\) lies outside the lake's shore near "
            r"lon 121\.1",
        ),
        (
            [SQUARE, [[119, 30], [122, 30], [122, 33], [119, 33], [119, 30]]],
            "Polygon",
            r"island \(hole\) 1 of the polygon is as large as its shore or larger, so the "
            r"lake would be inside out",
        ),
        (
            [
                [SQUARE],
                [[[120.05, 31.05], [120.2, 31.05], [120.2, 31.2], [120.05, 31.2]]],
            ],
            "MultiPolygon",
            r"polygons 1 and 2 overlap near lon 120\.0\d+, lat 31\.0\d+, so their common "
            r"water would count as land; merge them",
        ),
        (
            [[[-100.0, 0.0], [100.0, 0.0], [100.0, 10.0], [-100.0, 10.0]]],
            "Polygon",
            r"the outline spans 200\.0 degrees of longitude .* more than the 180",
        ),
    ],
    ids=["bow-tie", "hole-outside", "hole-covers", "overlapping-parts", "wider-than-180"],
)
def test_invalid_outline_is_refused_with_the_place(tmp_path, coordinates, kind, message):
    with pytest.raises(GISError, match=r"lake\.geojson: " + message):
        gis.read_outline(geojson(tmp_path, coordinates, kind))


def test_zero_width_spike_is_repaired_with_a_note(tmp_path):
    spiked = [[120.0, 31.0], [120.1, 31.0], [120.1, 31.05], [120.2, 31.05], [120.1, 31.05]]
    spiked += [[120.1, 31.1], [120.0, 31.1], [120.0, 31.0]]
    outline = gis.read_outline(geojson(tmp_path, [spiked]))
    plain = Outline.from_rings(np.array(SQUARE))
    assert gis.geodesic_area(outline) == pytest.approx(gis.geodesic_area(plain), rel=1e-9)
    assert outline.bounds == pytest.approx(plain.bounds)  # the spike is gone
    (note,) = outline.notes
    assert "lake.geojson: repaired the polygon (a ring " in note
    assert note.endswith("the repair keeps its water as the rings draw it")


def test_ring_with_too_few_points_is_left_out_with_a_note(tmp_path):
    outline = gis.read_outline(geojson(tmp_path, [SQUARE, [[120.05, 31.05], [120.06, 31.06]]]))
    assert not outline.holes
    assert outline.notes == (
        f"{tmp_path / 'lake.geojson'}: left out 1 ring(s) with fewer than 3 distinct "
        "vertices or no area (they hold no water)",
    )


def test_lake_across_the_antimeridian_is_one_lake(tmp_path):
    # split at 180 degrees as RFC 7946 section 3.1.9 asks; the same lake at lon 10 to compare
    east = [[179.8, -17.0], [180.0, -17.0], [180.0, -16.8], [179.8, -16.8], [179.8, -17.0]]
    west = [[-180.0, -17.0], [-179.8, -17.0], [-179.8, -16.8], [-180.0, -16.8]]
    outline = gis.read_outline(geojson(tmp_path, [[east], [west + west[:1]]], "MultiPolygon"))
    assert outline.bounds == pytest.approx((179.8, -17.0, 180.2, -16.8))
    projection = Projection.for_outline(outline)
    assert abs(projection.lon0) == pytest.approx(180.0)
    solid, spacing, _ = gis.rasterize(outline, projection, cells=40)
    same = Outline.from_rings(np.array([[9.8, -17.0], [10.2, -17.0], [10.2, -16.8], [9.8, -16.8]]))
    solid_same, spacing_same, _ = gis.rasterize(same, cells=40)
    assert spacing == pytest.approx(spacing_same, rel=1e-9)
    assert np.array_equal(solid, solid_same)
    # two geodesic edges along -17 degrees bow less than one: a few ppm apart
    assert gis.geodesic_area(outline) == pytest.approx(gis.geodesic_area(same), rel=1e-5)


# --- file readers: JSON, GeoTIFF, CRS, ESRI ASCII, DEM heights, big images --------------


def test_geojson_nested_100000_levels(tmp_path):
    path = tmp_path / "deep.geojson"
    path.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(GISError, match=r"deep\.geojson: the JSON nests too deep to read"):
        gis.read_outline(path)


def test_geojson_with_a_byte_order_mark_is_read(tmp_path):
    path = tmp_path / "bom.geojson"
    text = json.dumps({"type": "Polygon", "coordinates": [SQUARE]})
    path.write_bytes(b"\xef\xbb\xbf" + text.encode())
    assert gis.read_outline(path).bounds == pytest.approx((120.0, 31.0, 120.1, 31.1))


def write_tiff(path, tags):
    ifd = TiffImagePlugin.ImageFileDirectory_v2()
    for tag, (value, kind) in tags.items():
        ifd[tag] = value
        ifd.tagtype[tag] = kind
    Image.fromarray(np.zeros((4, 4), np.float32)).save(path, tiffinfo=ifd)
    return path


TIE = (0.0, 0.0, 0.0, 120.0, 31.0, 0.0)


@pytest.mark.parametrize(
    "tags",
    [
        {33550: ((0.1,), TiffTags.DOUBLE), 33922: (TIE, TiffTags.DOUBLE)},
        {33550: ((0.0, 0.0, 0.0), TiffTags.DOUBLE), 33922: (TIE, TiffTags.DOUBLE)},
        {34264: ((1.0, 0.0, 0.0, 120.0), TiffTags.DOUBLE)},
    ],
    ids=["short-scale", "zero-scale", "short-matrix"],
)
def test_geotiff_with_damaged_georeference(tmp_path, tags):
    # GDAL drops a damaged geotransform: no DEM, and an image that is not georeferenced
    path = write_tiff(tmp_path / "dem.tif", tags)
    with pytest.raises(
        GISError,
        match=r"dem\.tif: not a one-band georeferenced DEM .*no "
        r"geotransform",
    ):
        gis.read_dem(path)
    assert not gis.read_image(path).georeferenced


def test_geotiff_with_an_unknown_epsg_code(tmp_path):
    path = write_tiff(
        tmp_path / "dem.tif",
        {
            33550: ((0.1, 0.1, 0.0), TiffTags.DOUBLE),
            33922: (TIE, TiffTags.DOUBLE),
            34735: ((1, 1, 0, 1, 2048, 0, 1, 9), TiffTags.SHORT),
        },
    )
    for read in (gis.read_dem, gis.read_image):
        with pytest.raises(
            GISError,
            match=r"dem\.tif: the coordinate reference system .* "
            r"cannot be converted to lon/lat",
        ):
            read(path)


def test_crs_without_a_way_to_lonlat(tmp_path, small_grid):
    # a CAD drawing's LOCAL_CS: pyproj parses it, but has no transformation to lon/lat
    path = geojson(tmp_path, [[[0, 0], [50, 0], [50, 40], [0, 40], [0, 0]]])
    with pytest.raises(GISError, match=r"lake\.geojson: .*'CAD drawing' cannot be converted"):
        gis.read_outline(path, crs=LOCAL_CS)
    with pytest.raises(GISError, match=r"its type is Geocentric CRS"):
        gis.read_outline(path, crs="EPSG:4978")
    (tmp_path / "dem.asc").write_text(HEADER + "1 2 3\n4 5 6\n7 8 9\n")
    (tmp_path / "dem.prj").write_text(LOCAL_CS)
    with pytest.raises(GISError, match=r"dem\.prj: the coordinate reference system"):
        gis.read_dem(tmp_path / "dem.asc")


@pytest.mark.parametrize(
    ("header", "message"),
    [
        (HEADER.replace("ncols 3", "ncols nan"), r"the header's ncols nan is not a finite"),
        (HEADER.replace("ncols 3", "ncols inf"), r"the header's ncols inf is not a finite"),
        (
            HEADER.replace("nrows 3", "nrows 3.5"),
            r"the header's ncols 3, nrows 3\.5, .* do not make a grid",
        ),
        (
            HEADER.replace("nrows 3", "nrows -3"),
            r"the header's ncols 3, nrows -3, .* do not make a grid",
        ),
        (HEADER.replace("119.9", "nan"), r"the header's xllcorner nan is not a finite"),
        (HEADER.replace("0.1\n", "1e400\n"), r"the header's cellsize inf is not a finite"),
        (
            HEADER.replace("cellsize 0.1", "cellsize 0,1"),
            r"the header's cellsize '0,1' is not a number",
        ),
        (
            HEADER.replace("cellsize 0.1", "cellsize -0.1"),
            r"the header's ncols 3, nrows 3, cellsize -0\.1 do not make a grid",
        ),
        # GDAL would put these at (0, 0) or truncate them without a word
        (
            HEADER.replace("yllcorner", "yllcenter"),
            r"the header mixes xllcorner and yllcenter; give xllcorner and yllcorner",
        ),
        (
            HEADER.replace("cellsize 0.1", "dx 0.1\ndy 0"),
            r"the header's ncols 3, nrows 3, dx 0\.1, dy 0 do not make a grid",
        ),
    ],
    ids=[
        "ncols-nan",
        "ncols-inf",
        "nrows-fraction",
        "nrows-negative",
        "xll-nan",
        "cell-inf",
        "comma",
        "cell-negative",
        "corner-and-centre",
        "dy-zero",
    ],
)
def test_esri_ascii_header_values(tmp_path, header, message):
    path = tmp_path / "grid.asc"
    path.write_text(header + "1 2 3\n4 5 6\n7 8 9\n")
    with pytest.raises(GISError, match=r"grid\.asc: " + message):
        gis.read_dem(path)


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ("1 2 3\n4 5 6\n7 8\n", r"the header says 3 x 3 values, the file has 8"),
        ("1 2 3\n4 5 6\n7 8 9\n10\n", r"the header says 3 x 3 values, the file has 10"),
        ("1 2 3\n4 x 6\n7 8 9\n", r"the grid's value 'x' is not a number; mark missing"),
        ("1,5 2 3\n4 5 6\n7 8 9\n", r"the grid's value '1,5' is not a number"),
    ],
    ids=["short-last-row", "extra-value", "word", "decimal-comma"],
)
def test_esri_ascii_values_gdal_would_misread(tmp_path, values, message):
    # GDAL's AAIGrid driver reads a missing last value or a word as 0 and ignores extra ones
    path = tmp_path / "grid.asc"
    path.write_text(HEADER + values)
    with pytest.raises(GISError, match=r"grid\.asc: " + message):
        gis.read_dem(path)


def test_esri_ascii_with_a_prj_gdal_cannot_parse(tmp_path):
    # GDAL ignores it (the grid would silently be lon/lat): pyproj's reading says why
    (tmp_path / "dem.asc").write_text(HEADER + "1 2 3\n4 5 6\n7 8 9\n")
    (tmp_path / "dem.prj").write_text("Transverse Mercator, zone 51")
    with pytest.raises(GISError, match=r"dem\.prj: unknown projection 'Transverse Mercator"):
        gis.read_dem(tmp_path / "dem.asc")


def test_esri_ascii_data_row_of_nan_is_data_not_header(tmp_path):
    path = tmp_path / "grid.asc"
    path.write_text(HEADER + "nan nan nan\n4 5 6\n7 8 9\n")
    dem = gis.read_dem(path)
    assert np.isnan(dem.values[-1]).all() and dem.values[0].tolist() == [7.0, 8.0, 9.0]


def test_dem_of_fill_values_is_refused(tmp_path, small_grid):
    solid, spacing, origin, projection = small_grid
    path = tmp_path / "dem.asc"
    path.write_text(HEADER + "1e30 1e30 1e30\n1e30 1e30 1e30\n1e30 1e30 1e30\n")
    with pytest.raises(GISError, match=r"dem\.asc: height 1e\+30 m near lon .* beyond any"):
        gis.terrain(solid, spacing, origin, projection, dem=path)
    path.write_text(HEADER + "NODATA_value 1e30\n" + "1e30 1e30 1e30\n5 6 7\n5 6 7\n")
    land = gis.terrain(solid, spacing, origin, projection, dem=path)["elevation"]
    assert np.isfinite(land).all() and land.max() <= 2.0 + 1e-9


def png_header_only(path, width, height):
    def chunk(kind, data):
        return (
            struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
        )

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    body = chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\x00")) + chunk(b"IEND", b"")
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + body)
    return path


def test_image_over_2_30_pixels(tmp_path):
    path = png_header_only(tmp_path / "huge.png", 40_000, 30_000)
    with pytest.raises(GISError, match=r"huge\.png: the image is too big to read \(over 2\*\*30"):
        gis.read_image(path)


def test_libpng_messages_about_a_broken_png_do_not_reach_the_terminal(tmp_path, capfd):
    pixels = (np.random.default_rng(0).random((200, 300, 3)) * 255).astype(np.uint8)
    iio.imwrite(tmp_path / "whole.png", pixels)
    data = (tmp_path / "whole.png").read_bytes()
    (tmp_path / "cut.png").write_bytes(data[: len(data) // 2])  # cut inside its pixels
    with pytest.raises(gis.GISError, match=r"cut.png: not an image OpenCV can read"):
        gis.read_image(tmp_path / "cut.png", world_file=False)
    out, err = capfd.readouterr()
    assert out == "" and err == ""  # libpng's "Read Error" went to the log


def test_the_run_prints_what_was_repaired_in_the_outline(tmp_path, capsys):
    spiked = [[120.0, 31.0], [120.1, 31.0], [120.1, 31.05], [120.2, 31.05], [120.1, 31.05]]
    spiked += [[120.1, 31.1], [120.0, 31.1], [120.0, 31.0]]
    lake = geojson(tmp_path, [spiked])
    rc = main(
        [
            "run",
            "--lake",
            str(lake),
            "--cells",
            "40",
            "--duration",
            "1 h",
            "--frames",
            "2",
            "--size",
            "160x120",
            "--quiet",
            "--out",
            str(tmp_path / "out"),
        ]
    )
    assert rc == 0
    out = capsys.readouterr().out
    assert f"bloomfront: {lake}: repaired the polygon (a ring " in out

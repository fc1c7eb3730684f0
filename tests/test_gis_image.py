"""gis image path (paper eqs. 1-3), georeferenced images and observed bloom maps."""

from __future__ import annotations

import json

import numpy as np
import pyproj
import pytest

import gis
from gis import GISError
from gis.bloom import bloom_index, bloom_pixels, read_bloom_map
from gis.image import (
    GeoImage,
    _grid_points,
    patch_average,
    read_image,
    sample_image,
    segment_water,
    voxelize_geoimage,
    voxelize_image,
)

GF = "taihu_bloom_ndvi_gf1_20210530.png"


def iou(a, b):
    return (a & b).sum() / (a | b).sum()


def synthetic_lake(h=240, w=320, seed=0):
    """A blue lake (ellipse) with a round island on noisy green-brown land, north up."""
    rng = np.random.default_rng(seed)
    rows, cols = np.mgrid[0:h, 0:w]
    lake = ((cols - 0.55 * w) / (0.38 * w)) ** 2 + ((rows - 0.45 * h) / (0.36 * h)) ** 2 < 1
    island = (cols - 0.45 * w) ** 2 + (rows - 0.40 * h) ** 2 < (0.08 * h) ** 2
    water = lake & ~island
    land_rgb = np.array([96, 140, 70]) + rng.normal(0, 12, (h, w, 3))
    land_rgb[rows > 0.8 * h] = np.array([150, 120, 90]) + rng.normal(0, 12, (3,))
    water_rgb = np.array([40, 80, 160]) + rng.normal(0, 10, (h, w, 3))
    rgb = np.where(water[:, :, None], water_rgb, land_rgb)
    return np.clip(rgb, 0, 255).astype(np.uint8), water


@pytest.fixture(scope="module")
def gf_image(shared_data):
    return read_image(shared_data / GF, crs="EPSG:32651")


@pytest.fixture(scope="module")
def gf_water(gf_image):
    return segment_water(gf_image)


@pytest.fixture(scope="module")
def gf_mask_outline(shared_data):
    return gis.read_outline(shared_data / "taihu_watermask_gf.geojson")


@pytest.fixture(scope="module")
def gf_grid(gf_mask_outline):
    projection = gis.Projection.for_outline(gf_mask_outline)
    solid, spacing, origin = gis.rasterize(gf_mask_outline, projection, cells=400)
    return solid, spacing, origin, projection


# --- equations 2-3: the patch mapping ----------------------------------------------------


def test_patch_average_image_finer_than_grid():
    t = np.zeros((4, 6))
    t[:2, :3] = 1  # top-left block of land
    t[3, 5] = 1
    f = patch_average(t, (2, 2))
    assert f == pytest.approx(np.array([[1.0, 0.0], [0.0, 1 / 6]]))


def test_patch_average_image_coarser_than_grid():
    t = np.array([[1.0, 0.0], [0.0, 0.0]])
    f = patch_average(t, (4, 6))  # each cell maps to one pixel
    expected = np.kron(t, np.ones((2, 3)))
    assert f == pytest.approx(expected)


def test_patch_average_mixed_axes():
    # rows: image coarser (2 -> 4); columns: image finer (8 -> 4)
    t = np.zeros((2, 8))
    t[0, :3] = 1
    f = patch_average(t, (4, 4))
    assert f[:2] == pytest.approx(np.array([[1.0, 0.5, 0, 0]] * 2))
    assert f[2:] == pytest.approx(0.0)


def test_patch_average_non_integer_ratio_covers_overlapping_pixels():
    # 5 pixels onto 2 cells: cell 0 spans pixels 0..2.5 -> pixels 0,1,2; cell 1 -> 2,3,4
    t = np.array([[1.0, 1.0, 0.0, 0.0, 0.0]])
    f = patch_average(t, (1, 2))
    assert f == pytest.approx(np.array([[2 / 3, 0.0]]))


def test_voxelize_mask_threshold_and_row_zero_south():
    water = np.zeros((10, 10), bool)
    water[0:4, 2:6] = True  # top of the image = north
    solid = voxelize_image(water, (5, 5))
    assert solid.shape == (5, 5) and solid.dtype == bool
    # image rows 0-3 -> top two image rows of cells -> grid rows 4 and 3 (north)
    assert not solid[4, 1] and not solid[4, 2] and not solid[3, 1]
    assert solid[:3].all()
    # F = 0.5 exactly is solid (equation 3: V = 1 when F >= 0.5)
    water2 = np.zeros((2, 2), bool)
    water2[0, 0] = water2[1, 0] = True
    assert voxelize_image(water2, (1, 1))[0, 0]
    water2[0, 1] = True
    assert not voxelize_image(water2, (1, 1))[0, 0]


@pytest.mark.parametrize(
    ("image_shape", "cells"),
    [((7, 40), (12, 9)), ((40, 7), (9, 12)), ((5, 7), (12, 17)), ((60, 90), (7, 11))],
    ids=["rows-coarser-cols-finer", "rows-finer-cols-coarser", "coarser", "finer"],
)
def test_voxelize_image_patch_mapping_per_axis(image_shape, cells):
    # a random water mask and the paper's mapping written out cell by cell: along an
    # axis where the image is coarser a cell takes pixel floor(I/R x); where finer, the
    # pixels floor(I/R x) .. ceil(I/R (x+1)) - 1; V = 1 where the land share F >= 0.5
    water = np.random.default_rng(3).random(image_shape) < 0.5
    water[0, 0] = True
    h, w = image_shape
    ny, nx = cells

    def patch(n_pix, n_cells, k):
        lo = (n_pix * k) // n_cells
        hi = lo if n_pix <= n_cells else -(-n_pix * (k + 1) // n_cells) - 1
        return slice(lo, hi + 1)

    expected = np.array(
        [
            [(~water[patch(h, ny, r), patch(w, nx, c)]).mean() >= 0.5 for c in range(nx)]
            for r in range(ny)
        ]
    )[::-1]  # image row 0 is north, grid row 0 south
    assert np.array_equal(voxelize_image(water, cells), expected)


def test_voxelize_cells_longer_side():
    water = np.ones((30, 60), bool)
    water[:, :3] = False
    assert voxelize_image(water, 20).shape == (10, 20)
    assert voxelize_image(water.T.copy(), 20).shape == (20, 10)


# --- equation 1: GrabCut on synthetic top views ---------------------------------------------


@pytest.fixture(scope="module")
def synthetic():
    return synthetic_lake()


def test_segment_synthetic_lake(synthetic):
    rgb, truth = synthetic
    water = segment_water(rgb)
    assert water.shape == truth.shape
    assert iou(water, truth) > 0.97


@pytest.mark.parametrize("bands", ["grey and alpha", "rgba"])
def test_segment_two_and_four_band_pictures(synthetic, bands):
    # A GeoTIFF may carry grey + alpha or RGBA: the colour bands are the picture.
    rgb, truth = synthetic
    alpha = np.full(truth.shape + (1,), 255, dtype=np.uint8)
    if bands == "rgba":
        image = np.concatenate([rgb, alpha], axis=2)
    else:
        noise = np.random.default_rng(1).normal(0, 8, truth.shape)
        grey = np.clip(np.where(truth, 60.0, 170.0) + noise, 0, 255).astype(np.uint8)
        image = np.concatenate([grey[:, :, None], alpha], axis=2)
    assert iou(segment_water(image), truth) > 0.9


def test_segment_large_image_on_a_scaled_copy(synthetic):
    rgb, truth = synthetic
    water = segment_water(rgb, max_pixels=20_000)
    assert water.shape == truth.shape
    assert iou(water, truth) > 0.95


def test_voxelize_synthetic_lake_known_answer(synthetic):
    rgb, truth = synthetic
    solid = voxelize_image(rgb, (60, 80))
    expected = (patch_average(~truth, (60, 80)) >= 0.5)[::-1]
    assert (solid != expected).mean() < 0.01
    # the island is solid, the middle of the water is not
    assert solid[60 - 1 - int(0.40 * 60), int(0.45 * 80)]
    assert not solid[60 - 1 - int(0.45 * 60), int(0.75 * 80)]


@pytest.mark.parametrize("kind", ["rect", "seeds", "mask"])
def test_segment_with_hints(synthetic, kind):
    rgb, truth = synthetic
    h, w = truth.shape
    if kind == "rect":
        hint = (int(0.15 * w), int(0.05 * h), int(0.8 * w), int(0.85 * h))
    elif kind == "seeds":
        hint = np.array([[0.75 * w, 0.45 * h], [0.3 * w, 0.6 * h]])
    else:
        rows, cols = np.mgrid[0:h, 0:w]
        hint = ((cols - 0.55 * w) / (0.4 * w)) ** 2 + ((rows - 0.45 * h) / (0.4 * h)) ** 2 < 1
    assert iou(segment_water(rgb, hint), truth) > 0.95


def test_segment_seed_hint_on_a_crop_inside_the_lake():
    # water all round the frame, an island in the middle: the automatic start takes the
    # colour rare in the corners (the island) for water; one seed on the water fixes it
    rng = np.random.default_rng(5)
    rows, cols = np.mgrid[0:200, 0:200]
    island = (cols - 100) ** 2 + (rows - 100) ** 2 < 50**2
    rgb = np.where(island[:, :, None], [90, 140, 60], [40, 80, 160]) + rng.normal(
        0, 10, (200, 200, 3)
    )
    rgb = np.clip(rgb, 0, 255).astype(np.uint8)
    water = segment_water(rgb, hint=np.array([[10, 10]]))
    assert iou(water, ~island) > 0.98


def test_grabcut_cleans_what_colour_alone_gets_wrong():
    # colours so noisy that the best pixel-by-pixel rule (the nearer of the two true
    # colours) mislabels many pixels; GrabCut's smoothness term recovers the lake
    h, w = 240, 320
    rows, cols = np.mgrid[0:h, 0:w]
    truth = ((cols - 0.55 * w) / (0.38 * w)) ** 2 + ((rows - 0.45 * h) / (0.36 * h)) ** 2 < 1
    water_rgb, land_rgb = np.array([40, 80, 160]), np.array([96, 140, 70])
    noise = np.random.default_rng(0).normal(0, 35, (h, w, 3))
    rgb = np.clip(np.where(truth[:, :, None], water_rgb, land_rgb) + noise, 0, 255)
    rgb = rgb.astype(np.uint8)
    nearer = np.linalg.norm(rgb - water_rgb, axis=2) < np.linalg.norm(rgb - land_rgb, axis=2)
    assert iou(nearer, truth) < 0.93
    assert iou(segment_water(rgb), truth) > 0.99


def test_image_with_no_water():
    with pytest.raises(GISError, match=r"image: no water found: the image is a single colour"):
        segment_water(np.full((50, 60, 3), 255, np.uint8))
    with pytest.raises(GISError, match=r"no water found"):
        voxelize_image(np.zeros((20, 20), bool), 10)


def test_bad_hint_and_cells(synthetic):
    rgb, _ = synthetic
    with pytest.raises(GISError, match=r"hint of shape \(3,\) not understood"):
        segment_water(rgb, hint=(1, 2, 3))
    with pytest.raises(GISError, match=r"segment_water: iterations='3' must be a whole number"):
        segment_water(rgb, iterations="3")
    with pytest.raises(GISError, match=r"segment_water: max_pixels=0 must be a whole number"):
        segment_water(rgb, max_pixels=0)
    with pytest.raises(GISError, match=r"hint seed points must be"):
        segment_water(rgb, hint=np.array([[1000.0, 5.0]]))
    with pytest.raises(GISError, match=r"cells='many' must be an integer"):
        voxelize_image(rgb, "many")
    with pytest.raises(GISError, match=r"not an image"):
        segment_water(np.zeros((4, 4, 7)))
    with pytest.raises(GISError, match=r"image: no water found: the image is a single colour"):
        segment_water(np.full((20, 20), np.nan))  # no RuntimeWarning on the way


def test_image_grid_too_big_or_empty(gf_image):
    water = np.zeros((40, 40), bool)
    water[10:30, 10:30] = True
    with pytest.raises(
        GISError, match=r"voxelize_image: a grid of 1000000 x 1000000 .*fewer cells"
    ):
        voxelize_image(water, 10**6)
    p = gis.Projection(120.2, 31.2)
    png = r"taihu_bloom_ndvi_gf1_20210530\.png: "
    with pytest.raises(GISError, match=png + r"a grid of 1000000 x 1000000 .*coarser spacing"):
        voxelize_geoimage(gf_image, p, (10**6, 10**6), 0.01, (0.0, 0.0), water=water)
    with pytest.raises(GISError, match=png + r"grid shape=\(0, 10\) must be \(ny, nx\)"):
        voxelize_geoimage(gf_image, p, (0, 10), 100.0, (0.0, 0.0), water=water)
    with pytest.raises(GISError, match=png + r"spacing=-1\.0 must be a positive number"):
        voxelize_geoimage(gf_image, p, (10, 10), -1.0, (0.0, 0.0), water=water)


def test_image_that_misses_the_grid(gf_image):
    # the GF-1 image is over Taihu; a grid at (0, 0) does not overlap it
    with pytest.raises(
        GISError, match=r"\.png: the image \(749 x 921 pixels\) does not overlap the grid.*crs"
    ):
        voxelize_geoimage(gf_image, gis.Projection(0.0, 0.0), (10, 10), 100.0, (0.0, 0.0))


# --- the real Gaofen-1 image -------------------------------------------------------------


def test_read_georeferenced_image(gf_image):
    assert gf_image.shape == (921, 749) and gf_image.pixels.shape == (921, 749, 3)
    assert gf_image.georeferenced and gf_image.crs.to_epsg() == 32651
    assert gf_image.transform[0] == pytest.approx(74.666222)
    col, row = gf_image.pixel_of(np.array([204007.668]), np.array([3493708.086]))
    assert col[0] == pytest.approx(0.0) and row[0] == pytest.approx(0.0)


def test_gf_water_against_published_mask(shared_data, gf_image, gf_water, gf_mask_outline):
    # the published mask, rasterized in the image's pixels through the .pgw
    tr = pyproj.Transformer.from_crs(4326, 32651, always_xy=True)
    rings = []
    for ring in gf_mask_outline.rings:
        x, y = tr.transform(ring[:, 0], ring[:, 1])
        col, row = gf_image.pixel_of(np.asarray(x), np.asarray(y))
        rings.append(np.column_stack([col, row]))
    # even-odd over the rings, by matplotlib (not gis's own scanline), at the centres of
    # every third pixel each way
    from matplotlib.path import Path as MplPath

    rows, cols = np.mgrid[0 : gf_image.shape[0] : 3, 0 : gf_image.shape[1] : 3]
    centres = np.column_stack([cols.ravel(), rows.ravel()])
    truth = np.zeros(len(centres), bool)
    for ring in rings:
        truth ^= MplPath(ring).contains_points(centres)
    truth = truth.reshape(rows.shape)
    assert iou(gf_water[::3, ::3], truth) > 0.98  # SOURCES.md: 0.987 for the non-white pixels
    nonwhite = gf_image.pixels.min(axis=2) < 240
    assert iou(gf_water, nonwhite) > 0.99  # bloom streaks are water, white is land


def test_segment_real_picture_where_the_lake_touches_the_edges(shared_data):
    # the drift figure of the same scene: blue water and green bloom under red arrows, on
    # white land; the lake runs into the picture's left and bottom edges (half the edge
    # pixels are blue), but not into its corners. White is land, everything else water.
    picture = read_image(shared_data / "taihu_bloom_drift_gf_20210530.png")
    edge = np.concatenate([picture.pixels[0], picture.pixels[-1]] + [picture.pixels[:, 0]])
    assert (edge.min(axis=1) < 240).mean() > 0.3
    nonwhite = picture.pixels.min(axis=2) < 240
    assert iou(segment_water(picture), nonwhite) > 0.98


def test_gf_voxelize_on_the_mask_grid(gf_image, gf_water, gf_grid):
    solid, spacing, origin, projection = gf_grid
    image_solid = voxelize_geoimage(
        gf_image, projection, solid.shape, spacing, origin, water=gf_water
    )
    assert image_solid.shape == solid.shape
    assert iou(~image_solid, ~solid) > 0.98


def test_gf_voxelize_without_georeference(shared_data, gf_water):
    img = read_image(shared_data / GF, world_file=False)
    assert not img.georeferenced
    solid = voxelize_image(gf_water, (92, 75))
    assert solid.shape == (92, 75)
    # the image's bottom row is the grid's row 0
    expected = (patch_average(~gf_water, (92, 75)) >= 0.5)[::-1]
    assert np.array_equal(solid, expected)


def test_grid_points_interpolation_is_exact_enough(gf_image, gf_grid):
    solid, spacing, origin, projection = gf_grid
    col, row = _grid_points(projection, solid.shape, spacing, origin, gf_image, 1)
    j, i = 123, 77
    lon, lat = projection.inverse(origin[0] + i * spacing, origin[1] + j * spacing)
    x, y = pyproj.Transformer.from_crs(4326, 32651, always_xy=True).transform(lon, lat)
    c, r = gf_image.pixel_of(np.array([x]), np.array([y]))
    assert col[j, i] == pytest.approx(c[0], abs=1e-4) and row[j, i] == pytest.approx(
        r[0], abs=1e-4
    )


def test_sample_image_on_grid(gf_image, gf_grid):
    solid, spacing, origin, projection = gf_grid
    values, inside = sample_image(gf_image, projection, solid.shape, spacing, origin)
    assert values.shape == (*solid.shape, 3) and inside.shape == solid.shape
    nonwhite = values.min(axis=2) < 240
    assert iou(nonwhite, ~solid) > 0.95
    assert not inside[0, 0] or values[0, 0].min() >= 240


def test_image_errors(tmp_path, shared_data):
    with pytest.raises(GISError, match=r"nope\.png: image file not found"):
        read_image(tmp_path / "nope.png")
    (tmp_path / "bad.png").write_bytes(b"not png")
    with pytest.raises(GISError, match=r"bad\.png: not an image OpenCV can read"):
        read_image(tmp_path / "bad.png")
    with pytest.raises(
        GISError,
        match=r"\.pgw: the image's origin .* is not lon/lat.*"
        r"crs=",
    ):
        read_image(shared_data / GF)
    import shutil

    shutil.copy(shared_data / GF, tmp_path / "x.png")
    for text in ("1\n2\n", "1\n0\n0\n-1\nnan\n0\n"):
        (tmp_path / "x.pgw").write_text(text)
        with pytest.raises(GISError, match=r"x\.pgw: not a world file"):
            read_image(tmp_path / "x.png")
    (tmp_path / "x.pgw").write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(GISError, match=r"x\.pgw: not a world file"):
        read_image(tmp_path / "x.png")
    img = read_image(tmp_path / "x.png", world_file=False)
    p = gis.Projection(120.2, 31.2)
    with pytest.raises(GISError, match=r"has no georeference"):
        voxelize_geoimage(img, p, (10, 10), 100.0, (0.0, 0.0))


def test_image_lonlat_world_file(tmp_path):
    # a small lon/lat-referenced picture: a water square in the middle of white land
    rgb = np.full((100, 100, 3), 255, np.uint8)
    rgb[25:75, 25:75] = (30, 60, 150)
    import cv2

    cv2.imwrite(str(tmp_path / "sq.png"), rgb[:, :, ::-1])
    # 0.001 deg pixels, upper-left pixel centre at (120.0, 31.1)
    (tmp_path / "sq.pgw").write_text("0.001\n0\n0\n-0.001\n120.0\n31.1\n")
    img = read_image(tmp_path / "sq.png")
    assert img.crs is None and img.georeferenced
    p = gis.Projection(120.0495, 31.0505)
    solid = voxelize_geoimage(img, p, (60, 60), 200.0, (-5900.0, -5900.0))
    water_area = (~solid).sum() * 200.0**2
    expected = 0.05 * 0.05 * 111_000 * 95_300
    assert water_area == pytest.approx(expected, rel=0.05)


# --- observed blooms ------------------------------------------------------------------------


def test_bloom_index_inverts_viridis():
    import matplotlib

    lut = (matplotlib.colormaps["viridis"](np.linspace(0, 1, 11))[:, :3] * 255).round()
    pic = np.vstack([lut, [[255, 255, 255]]]).astype(np.uint8)[None]
    index = bloom_index(pic)
    assert index[0, :11] == pytest.approx(np.linspace(0, 1, 11), abs=0.01)
    assert np.isnan(index[0, 11])  # white: not a colour of the map
    assert bloom_pixels(pic).tolist() == [[False] * 6 + [True] * 5 + [False]]
    assert bloom_pixels(pic, threshold=0.85).sum() == 2


def test_bloom_pixels_masks_and_bands():
    mask = np.zeros((4, 4), np.uint8)
    mask[1:3, 1:3] = 255
    assert bloom_pixels(mask).sum() == 4
    band = np.linspace(-0.2, 0.3, 16).reshape(4, 4)
    assert bloom_pixels(band, threshold=0.0).sum() == (band >= 0).sum()
    band2 = np.r_[np.full(10, -0.1), np.full(6, 0.2)].reshape(4, 4) + np.linspace(
        0, 0.01, 16
    ).reshape(4, 4)
    assert bloom_pixels(band2).sum() == 6  # Otsu


def test_gf_bloom_map_on_the_lake_grid(shared_data, gf_grid):
    solid, spacing, origin, projection = gf_grid
    bloom = read_bloom_map(
        shared_data / GF, projection, solid.shape, spacing, origin, crs="EPSG:32651", solid=solid
    )
    assert bloom.shape == solid.shape and bloom.dtype == bool
    assert not (bloom & solid).any()
    share = bloom.sum() / (~solid).sum()
    assert 0.05 < share < 0.3
    # the bloom is in the north-west (Zhushan / Meiliang bays), not the south-east
    ny, nx = solid.shape
    nw = bloom[ny // 2 :, : nx // 2].sum()
    se = bloom[: ny // 2, nx // 2 :].sum()
    assert nw > 3 * se


def test_bloom_from_outline_and_array(tmp_path):
    p = gis.Projection(120.05, 31.05)
    sq = [[120.0, 31.0], [120.1, 31.0], [120.1, 31.1], [120.0, 31.1], [120.0, 31.0]]
    path = tmp_path / "bloom.geojson"
    path.write_text(json.dumps({"type": "Polygon", "coordinates": [sq]}))
    bloom = read_bloom_map(path, p, (80, 80), 200.0, (-7900.0, -7900.0))
    assert bloom.sum() * 200.0**2 == pytest.approx(0.1 * 0.1 * 111_000 * 95_300, rel=0.03)
    arr = np.zeros((10, 10), bool)
    arr[:5] = True  # north half of an image without georeference
    b2 = read_bloom_map(arr, p, (4, 4), 100.0, (0.0, 0.0))
    assert b2[2:].all() and not b2[:2].any()
    with pytest.raises(GISError, match=r"solid has shape"):
        read_bloom_map(arr, p, (4, 4), 100.0, (0.0, 0.0), solid=np.zeros((3, 3), bool))
    with pytest.raises(GISError, match=r"nope\.png: bloom map not found"):
        read_bloom_map(tmp_path / "nope.png", p, (4, 4), 100.0, (0.0, 0.0))


def test_geoimage_without_transform_pixel_of():
    img = GeoImage(np.zeros((2, 2), np.uint8))
    with pytest.raises(GISError, match=r"has no georeference"):
        img.pixel_of(np.zeros(1), np.zeros(1))


def test_georeferenced_bloom_picture_known_answer(tmp_path):
    # a viridis picture in UTM 51N (100 m pixels): a bloom disc of radius 4 km (index 0.9)
    # on clear water (index 0.2), with a white land strip; the disc's area and centre
    # on a 200 m grid of another projection are the known answer
    import cv2
    import matplotlib

    n, px, x_ul, y_ul = 200, 100.0, 220_000.0, 3_470_000.0
    rows, cols = np.mgrid[0:n, 0:n]
    x, y = x_ul + px * cols, y_ul - px * rows
    cx, cy, r = x_ul + 110 * px, y_ul - 90 * px, 4000.0
    index = np.where(np.hypot(x - cx, y - cy) < r, 0.9, 0.2)
    rgb = (matplotlib.colormaps["viridis"](index)[:, :, :3] * 255).round().astype(np.uint8)
    rgb[:, :20] = 255  # land
    cv2.imwrite(str(tmp_path / "bloom.png"), rgb[:, :, ::-1])
    (tmp_path / "bloom.pgw").write_text(f"{px}\n0\n0\n{-px}\n{x_ul}\n{y_ul}\n")
    lon, lat = pyproj.Transformer.from_crs(32651, 4326, always_xy=True).transform(cx, cy)
    p = gis.Projection(lon, lat)
    shape, spacing, origin = (100, 100), 200.0, (-9900.0, -9900.0)
    bloom = read_bloom_map(tmp_path / "bloom.png", p, shape, spacing, origin, crs=32651)
    assert bloom.sum() * spacing**2 == pytest.approx(np.pi * r**2, rel=0.03)
    j, i = np.nonzero(bloom)
    centre = (origin[0] + spacing * i.mean(), origin[1] + spacing * j.mean())
    assert centre == pytest.approx((0.0, 0.0), abs=spacing / 2)  # north is up, not flipped
    # a black/white RGB mask picture of the same disc: grey, so read as a mask
    mask = np.repeat(np.where(index > 0.5, 255, 0).astype(np.uint8)[:, :, None], 3, axis=2)
    cv2.imwrite(str(tmp_path / "mask.png"), mask)
    (tmp_path / "mask.pgw").write_text((tmp_path / "bloom.pgw").read_text())
    from_mask = read_bloom_map(tmp_path / "mask.png", p, shape, spacing, origin, crs=32651)
    assert np.array_equal(from_mask, bloom)


def test_bloom_map_errors(tmp_path):
    p = gis.Projection(120.05, 31.05)
    colourful = np.zeros((10, 10, 3), np.uint8)
    colourful[:, :, 0] = 255  # pure red: no colour of viridis
    with pytest.raises(GISError, match=r"no pixel has a colour of the colormap 'viridis'"):
        read_bloom_map(colourful, p, (4, 4), 100.0, (0.0, 0.0))
    with pytest.raises(GISError, match=r"threshold='high' must be a number"):
        read_bloom_map(np.zeros((10, 10)), p, (4, 4), 100.0, (0.0, 0.0), threshold="high")
    with pytest.raises(GISError, match=r"read_bloom_map: a grid of 1000000 x 1000000"):
        read_bloom_map(np.zeros((10, 10)), p, (10**6, 10**6), 1.0, (0.0, 0.0))
    with pytest.raises(GISError, match=r"colormap='nope' is not a matplotlib colormap"):
        read_bloom_map(colourful, p, (4, 4), 100.0, (0.0, 0.0), colormap="nope")

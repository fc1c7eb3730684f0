"""gis terrain: DEM readers (ESRI ASCII, SRTM .hgt) and the land surface."""

from __future__ import annotations

import numpy as np
import pytest

import gis
from gis import GISError, Outline, Projection, rasterize, read_dem, terrain
from gis.terrain import MIN_LAND_HEIGHT, synthetic_relief


@pytest.fixture(scope="module")
def osm_grid(shared_data):
    outline = gis.read_outline(shared_data / "taihu_outline.geojson")
    projection = Projection.for_outline(outline)
    solid, spacing, origin = rasterize(outline, projection, cells=300)
    return solid, spacing, origin, projection


@pytest.fixture(scope="module")
def square_grid():
    sq = np.array([[120.0, 31.0], [120.1, 31.0], [120.1, 31.1], [120.0, 31.1]])
    outline = Outline(((sq, ()),), source="square")
    projection = Projection.for_outline(outline)
    return (*rasterize(outline, projection, cells=60, margin=10), projection)


def test_synthetic_relief_rises_from_shore(square_grid):
    solid, spacing, origin, _ = square_grid
    h = synthetic_relief(solid, spacing)
    assert np.all(h[~solid] == 0) and np.all(h[solid] > 0)
    assert np.array_equal(h, synthetic_relief(solid, spacing))  # deterministic
    from scipy import ndimage

    d = ndimage.distance_transform_edt(solid)
    assert h[solid & (d <= 1.5)].mean() < h[solid & (d >= 6)].mean()


def test_terrain_synthetic_surface(square_grid):
    solid, spacing, origin, _ = square_grid
    ny, nx = solid.shape
    grid = terrain(solid, spacing, origin)
    assert grid.dimensions == (nx, ny, 1)
    elevation = grid["elevation"].reshape(ny, nx)
    z = grid.points[:, 2].reshape(ny, nx)
    assert np.array_equal(z, elevation)
    assert np.all(z[~solid] == 0)
    x = grid.points[:, 0].reshape(ny, nx)
    y = grid.points[:, 1].reshape(ny, nx)
    assert x[0, 1] - x[0, 0] == pytest.approx(spacing) and y[1, 0] - y[0, 0] == pytest.approx(
        spacing
    )
    assert (x[0, 0], y[0, 0]) == pytest.approx(origin)
    assert np.array_equal(grid["solid"].reshape(ny, nx).astype(bool), solid)
    tall = terrain(solid, spacing, origin, exaggeration=5.0)
    assert tall.points[:, 2] == pytest.approx(5.0 * grid.points[:, 2])


def test_read_esri_ascii_dem(shared_data):
    dem = read_dem(shared_data / "taihu_dem_aster_20s.asc")
    assert dem.values.shape == (163, 181)
    assert dem.crs.to_epsg() == 4326
    assert (dem.x0, dem.y0) == pytest.approx((119.8, 30.8))
    assert np.isfinite(dem.values).sum() == 19_262
    assert np.nanmax(dem.values) == 463
    # against the file read as SOURCES.md says (row 1 north, lat 31.7): the node at file
    # row r, column c lies at lon 119.8 + c / 180, lat 31.7 - r / 180
    raw = np.loadtxt(shared_data / "taihu_dem_aster_20s.asc", skiprows=6)
    assert np.array_equal(np.isnan(dem.values[::-1]), raw == -9999)
    r, c = np.unravel_index(np.argmax(raw), raw.shape)
    peak = dem.sample(np.array([119.8 + c / 180]), np.array([31.7 - r / 180]))
    assert peak[0] == pytest.approx(463.0)
    # between nodes: bilinear over the nodes that have data
    lon, lat = 119.8 + (c + 0.5) / 180, 31.7 - r / 180
    assert dem.sample(np.array([lon]), np.array([lat]))[0] == pytest.approx(
        np.nanmean(np.where(raw[r, c : c + 2] == -9999, np.nan, raw[r, c : c + 2]))
    )


def test_terrain_from_real_dem(osm_grid, shared_data):
    solid, spacing, origin, projection = osm_grid
    grid = terrain(
        solid,
        spacing,
        origin,
        projection,
        dem=shared_data / "taihu_dem_aster_20s.asc",
        exaggeration=3.0,
    )
    ny, nx = solid.shape
    h = grid["elevation"].reshape(ny, nx)
    assert np.all(np.isfinite(h))  # nodata (the SW corner, other lakes) filled
    assert np.all(h[~solid] == 0) and np.all(h[solid] >= MIN_LAND_HEIGHT)
    assert grid.points[:, 2].max() == pytest.approx(3.0 * h.max())
    # hills on Xishan island and around: well above the plain
    assert 150 < h.max() < 470
    assert np.median(h[solid]) < 20
    x, y = projection.forward(120.27, 31.11)  # Xishan
    i, j = round((x - origin[0]) / spacing), round((y - origin[1]) / spacing)
    assert solid[j, i] and h[j - 3 : j + 4, i - 3 : i + 4].max() > 50


@pytest.mark.parametrize("epsg", [4326, 32651])
def test_terrain_heights_above_the_lake_level(tmp_path, epsg):
    # a tilted plane as an ESRI ASCII grid (row 1 north), in lon/lat or in UTM 51N with a
    # .prj: bilinear sampling is exact on a plane, so each land point's height is the
    # plane at its place minus the lake level, and the water is at z = 0
    import pyproj

    to_dem = pyproj.Transformer.from_crs(4326, epsg, always_xy=True)
    x0, y0 = to_dem.transform(120.0, 31.0)
    step = 0.01 if epsg == 4326 else 1000.0
    slope = np.array([200.0, 300.0]) if epsg == 4326 else np.array([2e-3, 3e-3])

    def plane(x, y):
        return 5 + slope[0] * (x - x0) + slope[1] * (y - y0)

    n = 61
    xs, ys = x0 + step * np.arange(n), y0 + step * np.arange(n)
    z = plane(xs[None, :], ys[::-1, None])
    path = tmp_path / "plane.asc"
    header = f"ncols {n}\nnrows {n}\nxllcenter {x0!r}\nyllcenter {y0!r}\ncellsize {step}\n"
    path.write_text(header + "\n".join(" ".join(f"{v:.9f}" for v in row) for row in z))
    if epsg != 4326:
        path.with_suffix(".prj").write_text(pyproj.CRS.from_epsg(epsg).to_wkt("WKT1_ESRI"))
    sq = np.array([[120.2, 31.2], [120.4, 31.2], [120.4, 31.4], [120.2, 31.4]])
    p = Projection(120.3, 31.3)
    solid, spacing, origin = rasterize(Outline(((sq, ()),)), p, cells=40, margin=6)
    grid = terrain(solid, spacing, origin, p, dem=path, exaggeration=2.0, lake_level=100.0)
    ny, nx = solid.shape
    h = grid["elevation"].reshape(ny, nx)
    gx, gy = grid.points[:, 0].reshape(ny, nx), grid.points[:, 1].reshape(ny, nx)
    truth = plane(*to_dem.transform(*p.inverse(gx, gy))) - 100.0
    land = solid & (truth > MIN_LAND_HEIGHT)
    assert land.sum() > 100 and (solid & ~land).sum() > 10
    assert h[land] == pytest.approx(truth[land], abs=1e-6)
    assert np.all(h[solid & ~land] == MIN_LAND_HEIGHT)
    assert np.all(h[~solid] == 0)
    assert grid.points[:, 2] == pytest.approx(2.0 * h.ravel())


@pytest.mark.parametrize(
    ("origin", "x0", "y0"),
    [
        ("xllcorner 119.9\nyllcorner 30.9\ncellsize 0.1\n", 119.95, 30.95),
        ("xllcenter 119.9\nyllcenter 30.9\ndx 0.1\ndy 0.1\n", 119.9, 30.9),
    ],
    ids=["corner", "centre-dx-dy"],
)
def test_esri_ascii_georeference(tmp_path, origin, x0, y0):
    path = tmp_path / "grid.asc"
    path.write_text(f"ncols 3\nnrows 2\n{origin}NODATA_value -9999\n1.123456789 2 -9999\n4 5 6\n")
    dem = read_dem(path)
    assert (dem.x0, dem.y0, dem.dx, dem.dy) == pytest.approx((x0, y0, 0.1, 0.1))
    assert dem.crs.to_epsg() == 4326 and dem.rotation is None
    assert dem.values.dtype == np.float64 and dem.values.shape == (2, 3)
    assert dem.values[0] == pytest.approx([4, 5, 6])  # row 0 south
    assert dem.values[1, 0] == pytest.approx(1.123456789, abs=1e-12)  # not float32
    assert np.isnan(dem.values[1, 2])


def test_hgt_tile(tmp_path):
    n = 1201  # a 3 arc-second tile: GDAL's SRTMHGT driver opens the sizes SRTM has
    lat = 31 + 1 - np.arange(n) / (n - 1)  # row 0 north
    values = np.repeat((10 + 100 * (lat - 31))[:, None], n, axis=1).astype(">i2")
    values[0, 0] = -32768
    path = tmp_path / "N31E120.hgt"
    values.tofile(path)
    dem = read_dem(path)
    assert (dem.x0, dem.y0, dem.dx, dem.dy) == pytest.approx((120.0, 31.0, 1 / 1200, 1 / 1200))
    assert dem.values.shape == (n, n) and dem.crs.to_epsg() == 4326
    assert np.isnan(dem.values[-1, 0])  # north-west corner
    assert dem.sample(np.array([120.5]), np.array([31.5]))[0] == pytest.approx(60.0, abs=1)
    # south and west tiles are placed by their name too
    south_west = tmp_path / "S05W075.hgt"
    south_west.write_bytes(path.read_bytes())
    assert (read_dem(south_west).x0, read_dem(south_west).y0) == pytest.approx((-75.0, -5.0))
    sq = np.array([[120.4, 31.4], [120.6, 31.4], [120.6, 31.6], [120.4, 31.6]])
    outline = Outline(((sq, ()),), source="sq")
    p = Projection.for_outline(outline)
    solid, spacing, origin = rasterize(outline, p, cells=40, margin=5)
    grid = terrain(solid, spacing, origin, p, dem=path, lake_level=10.0)
    h = grid["elevation"].reshape(solid.shape)
    # north rows higher than south rows (z rises with latitude)
    assert h[-1].mean() > h[0].mean() + 10


def test_dem_errors(tmp_path, square_grid):
    solid, spacing, origin, projection = square_grid
    with pytest.raises(GISError, match=r"nope\.asc: DEM file not found"):
        read_dem(tmp_path / "nope.asc")
    (tmp_path / "bad.asc").write_text("hello world\n1 2 3\n")
    with pytest.raises(GISError, match=r"bad\.asc: not an ESRI ASCII grid"):
        read_dem(tmp_path / "bad.asc")
    (tmp_path / "bad.asc").write_bytes(b"\xff\xfe\x00\x81 binary")
    with pytest.raises(GISError, match=r"bad\.asc: not an ESRI ASCII grid"):
        read_dem(tmp_path / "bad.asc")
    (tmp_path / "short.asc").write_text(
        "ncols 3\nnrows 2\nxllcenter 0\nyllcenter 0\ncellsize 1\nNODATA_value -9999\n1 2 3\n"
    )
    with pytest.raises(GISError, match=r"short\.asc: the header says 2 x 3 values"):
        read_dem(tmp_path / "short.asc")
    (tmp_path / "x.tif").write_bytes(b"II*\x00")
    with pytest.raises(GISError, match=r"x\.tif: cannot read the raster"):
        read_dem(tmp_path / "x.tif")
    # GDAL does not say whether the name or the size is wrong: the message names both
    (tmp_path / "tile.hgt").write_bytes(b"\x00" * 8)
    with pytest.raises(GISError, match=r"tile\.hgt: cannot read .*an SRTM tile must be named"):
        read_dem(tmp_path / "tile.hgt")
    (tmp_path / "N31E120.hgt").write_bytes(b"\x00" * 2 * 121 * 121)
    with pytest.raises(GISError, match=r"N31E120\.hgt: cannot read .*1201 x 1201 or 3601"):
        read_dem(tmp_path / "N31E120.hgt")
    far = tmp_path / "far.asc"
    far.write_text("ncols 2\nnrows 2\nxllcenter 10\nyllcenter 10\ncellsize 1\n1 2\n3 4\n")
    with pytest.raises(GISError, match=r"the DEM has no data on the land"):
        terrain(solid, spacing, origin, projection, dem=far)
    with pytest.raises(GISError, match=r"a DEM needs the grid's projection"):
        terrain(solid, spacing, origin, dem=far)
    with pytest.raises(GISError, match=r"exaggeration=0"):
        terrain(solid, spacing, origin, exaggeration=0)
    with pytest.raises(GISError, match=r"solid must be a bool"):
        terrain(solid.astype(float), spacing, origin)
    (tmp_path / "flat.asc").write_text(
        "ncols 3\nnrows 2\nxllcenter 0\nyllcenter 0\ncellsize 0\n1 2 3\n4 5 6\n"
    )
    with pytest.raises(GISError, match=r"flat\.asc: the header's .*cellsize 0 do not make a grid"):
        read_dem(tmp_path / "flat.asc")


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"spacing": "fine"}, r"terrain: spacing='fine' must be a positive number"),
        ({"exaggeration": "tall"}, r"terrain: exaggeration='tall' must be a finite number"),
        ({"height": -5.0}, r"terrain: height=-5\.0 must be a finite number at least 0"),
        ({"lake_level": float("nan"), "dem": "x"}, r"terrain: lake_level=nan must be"),
        ({"dem": 5}, r"terrain: dem=5 is not a DEM"),
    ],
)
def test_terrain_bad_arguments(square_grid, kwargs, message):
    solid, spacing, origin, projection = square_grid
    args = {"spacing": spacing, "projection": projection, **kwargs}
    with pytest.raises(GISError, match=message):
        terrain(solid, origin=origin, **args)

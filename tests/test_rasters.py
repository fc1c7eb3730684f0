"""Rasters through rasterio: DEMs in any CRS, rotated, with nodata; shapefiles in .zip files."""

from __future__ import annotations

import tomllib
import zipfile

import numpy as np
import pyproj
import pytest
import rasterio
import shapefile
from rasterio.transform import Affine
from test_cli import square_lake

import gis
from app.errors import ScenarioError
from app.scenario import parse_scenario
from app.setup import lake_grid, make_growth
from gis.terrain import land_heights

NODATA = -9999.0


def height(lon, lat):
    """A smooth relief in metres, with a hole of no data north-west of the lake."""
    z = 50.0 + 400.0 * (lon - 119.9) + 300.0 * (lat - 30.9)
    return np.where((lon < 119.98) & (lat > 31.12), np.nan, z)


def write_dem(path, values, transform, crs):
    profile = {
        "driver": "GTiff",
        "width": values.shape[1],
        "height": values.shape[0],
        "count": 1,
        "dtype": "float32",
        "crs": crs,
        "transform": transform,
        "nodata": NODATA,
    }
    with rasterio.open(path, "w", **profile) as dst:
        dst.write(np.where(np.isnan(values), NODATA, values).astype(np.float32)[None])
    return path


def lonlat_dem(path, step=0.004):
    lon = np.arange(119.9, 120.2 + step / 2, step)
    lat = np.arange(31.2, 30.9 - step / 2, -step)  # north first
    values = height(*np.meshgrid(lon, lat))
    transform = Affine(step, 0, lon[0] - step / 2, 0, -step, lat[0] + step / 2)
    return write_dem(path, values, transform, "EPSG:4326")


def rotated_utm_dem(path, angle=25.0, px=250.0, n=160):
    """The same relief on a UTM 51N grid rotated ``angle`` degrees."""
    to_utm = pyproj.Transformer.from_crs(4326, 32651, always_xy=True)
    cx, cy = to_utm.transform(120.05, 31.05)
    half = n * px / 2
    a = np.radians(angle)
    # the upper-left corner, then columns along the rotated x axis and rows down its y axis
    corner = (cx - half * np.cos(a) - half * np.sin(a), cy + half * np.cos(a) - half * np.sin(a))
    transform = Affine(
        px * np.cos(a), px * np.sin(a), corner[0], px * np.sin(a), -px * np.cos(a), corner[1]
    )
    rows, cols = np.mgrid[0:n, 0:n] + 0.5
    x = transform.a * cols + transform.b * rows + transform.c
    y = transform.d * cols + transform.e * rows + transform.f
    lon, lat = to_utm.transform(x, y, direction="INVERSE")
    return write_dem(path, height(lon, lat), transform, "EPSG:32651")


@pytest.fixture(scope="module")
def lake():
    outline = gis.Polygon(
        np.array([[120.0, 31.0], [120.1, 31.0], [120.1, 31.1], [120.0, 31.1], [120.0, 31.0]]), ()
    )
    outline = gis.Outline([outline], "square")
    projection = gis.Projection.for_outline(outline)
    solid, spacing, origin = gis.rasterize(outline, projection, cells=40, margin=12)
    return solid, spacing, origin, projection


def test_a_rotated_utm_dem_with_nodata_gives_the_same_terrain_as_in_lonlat(tmp_path, lake):
    solid, spacing, origin, projection = lake
    utm = gis.read_dem(rotated_utm_dem(tmp_path / "utm.tif"))
    assert utm.crs.to_epsg() == 32651 and utm.rotation is not None
    assert (utm.dx, utm.dy) == pytest.approx((250.0, 250.0))
    a, b = (
        land_heights(solid, spacing, origin, projection, dem, lake_level=0.0)
        for dem in (lonlat_dem(tmp_path / "lonlat.tif"), tmp_path / "utm.tif")
    )
    ny, nx = solid.shape
    x, y = origin[0] + spacing * np.arange(nx), origin[1] + spacing * np.arange(ny)
    lon, lat = projection.inverse(*np.meshgrid(x, y))
    near_hole = (lon < 119.99) & (lat > 31.11)  # filled from the nearest land: grid-dependent
    assert near_hole.any() and (~near_hole).sum() > 1000
    np.testing.assert_allclose(a[~near_hole], b[~near_hole], atol=1.0)  # within 1 m of 150 m
    assert np.ptp(a[solid]) > 100


def test_a_dem_node_sits_where_its_geotransform_says(tmp_path):
    dem = gis.read_dem(rotated_utm_dem(tmp_path / "utm.tif", n=40, px=1000.0))
    to_utm = pyproj.Transformer.from_crs(4326, 32651, always_xy=True)
    x, y = to_utm.transform(np.array([120.03, 120.08]), np.array([31.02, 31.07]))
    np.testing.assert_allclose(
        dem.sample(x, y), height(np.array([120.03, 120.08]), np.array([31.02, 31.07])), atol=0.5
    )
    far = dem.sample(np.array([x[0] + 1e6]), np.array([y[0]]))
    assert np.isnan(far).all()


def test_a_masked_geotiff_image_is_valid_only_where_the_mask_says(tmp_path):
    pixels = np.full((3, 20, 30), 120, np.uint8)
    profile = {
        "driver": "GTiff",
        "width": 30,
        "height": 20,
        "count": 3,
        "dtype": "uint8",
        "crs": "EPSG:32651",
        "transform": Affine(30, 0, 230000, 0, -30, 3460000),
    }
    with (
        rasterio.Env(GDAL_TIFF_INTERNAL_MASK=True),
        rasterio.open(tmp_path / "img.tif", "w", **profile) as dst,
    ):
        dst.write(pixels)
        mask = np.full((20, 30), 255, np.uint8)
        mask[:, :5] = 0
        dst.write_mask(mask)
    image = gis.read_image(tmp_path / "img.tif")
    assert image.crs.to_epsg() == 32651 and image.pixels.shape == (20, 30, 3)
    assert not image.valid[:, :5].any() and image.valid[:, 5:].all()
    assert image.transform == pytest.approx((30, 0, 0, -30, 230015, 3459985))


def test_a_shapefile_inside_a_zip_is_read(tmp_path):
    ring = [(120.0, 31.0), (120.0, 31.1), (120.1, 31.1), (120.1, 31.0), (120.0, 31.0)]
    with shapefile.Writer(str(tmp_path / "lake"), shapeType=shapefile.POLYGON) as w:
        w.field("name", "C")
        w.poly([ring])
        w.record("Square")
    (tmp_path / "lake.prj").write_text(pyproj.CRS(4326).to_wkt("WKT1_ESRI"))
    with zipfile.ZipFile(tmp_path / "lake.zip", "w") as z:
        for suffix in (".shp", ".shx", ".dbf", ".prj"):
            z.write(tmp_path / f"lake{suffix}", f"data/lake{suffix}")
    outline = gis.read_outline(tmp_path / "lake.zip")
    assert outline.bounds == pytest.approx((120.0, 31.0, 120.1, 31.1))
    (tmp_path / "empty.zip").write_bytes(b"")
    with zipfile.ZipFile(tmp_path / "empty.zip", "w") as z:
        z.writestr("readme.txt", "no shapes")
    with pytest.raises(gis.GISError, match=r"empty.zip: holds no shapefile \(.shp\)"):
        gis.read_outline(tmp_path / "empty.zip")


def test_a_utm_growth_geotiff_is_sampled_on_the_lake(tmp_path):
    square_lake(tmp_path / "lake.geojson", size=0.1)
    to_utm = pyproj.Transformer.from_crs(4326, 32651, always_xy=True)
    x0, y0 = to_utm.transform(119.98, 31.08)  # covers the lake's southern part only
    values = np.full((30, 50), 2.0)
    values[-3:, :] = np.nan  # nodata along the south edge
    write_dem(tmp_path / "growth.tif", values, Affine(300, 0, x0, 0, -300, y0), "EPSG:32651")
    toml = f"""duration = "1 h"
[lake]
file = "{tmp_path / "lake.geojson"}"
[grid]
cells = 40
[growth]
raster = "growth.tif"
unit = "m/h"
[terrain]
show = false
"""
    scenario = parse_scenario(tomllib.loads(toml), source="t.toml", base=tmp_path)
    domain, projection, _ = lake_grid(scenario)
    notes = []
    growth = make_growth(scenario, domain, projection, notes)
    water = ~domain.solid
    assert np.isclose(growth[water], 2.0 / 3600).mean() > 0.3
    assert (growth[water] == 0).any()
    [note] = [n for n in notes if "growth.tif" in n and "covers" in n]
    assert "growth 0 is assumed beyond it" in note
    values[5, 7] = 1e6
    write_dem(tmp_path / "growth.tif", values, Affine(300, 0, x0, 0, -300, y0), "EPSG:32651")
    with pytest.raises(
        ScenarioError,
        match=r"growth.tif: the value 1e\+06 \(row 5, column 7\)"
        r" is a growth of 277.778 m/s, beyond any \(1 m/s\)",
    ):
        make_growth(scenario, domain, projection)

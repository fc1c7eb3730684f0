"""gis GeoTIFF reading (rasterio), for images and DEMs, checked against PNG + world file / ASC."""

from __future__ import annotations

import numpy as np
import pytest
import rasterio
from PIL import Image
from rasterio.transform import Affine

import gis
from gis import GISError, read_dem, read_image

GF = "taihu_bloom_ndvi_gf1_20210530.png"


def write_geotiff(path, pixels, *, scale, tie, epsg, geographic=False, point=False, nodata=None):
    """Write a north-up GeoTIFF with rasterio; ``tie`` is the upper-left corner (PixelIsArea)
    or the centre of pixel (0, 0) (``point``, as PixelIsPoint files give it)."""
    del geographic  # the EPSG code says it
    x, y = tie
    if point:
        x, y = x - scale[0] / 2, y + scale[1] / 2
    bands = pixels[None] if pixels.ndim == 2 else np.moveaxis(pixels, -1, 0)
    profile = {
        "driver": "GTiff",
        "width": pixels.shape[1],
        "height": pixels.shape[0],
        "count": bands.shape[0],
        "dtype": pixels.dtype,
        "crs": f"EPSG:{epsg}",
        "transform": Affine(scale[0], 0, x, 0, -scale[1], y),
        "nodata": nodata,
    }
    with rasterio.open(path, "w", **profile) as dst:
        dst.write(bands)


def test_geotiff_image_matches_png_and_world_file(tmp_path, shared_data):
    png = read_image(shared_data / GF, crs="EPSG:32651")
    a, _, _, e, c, f = png.transform
    # PixelIsArea: the tiepoint is the upper-left corner of pixel (0, 0)
    write_geotiff(
        tmp_path / "gf.tif", png.pixels, scale=(a, -e), tie=(c - a / 2, f - e / 2), epsg=32651
    )
    tif = read_image(tmp_path / "gf.tif")
    assert tif.crs.to_epsg() == 32651
    assert tif.transform == pytest.approx(png.transform)
    assert np.array_equal(tif.pixels, png.pixels)
    p = gis.Projection(120.2, 31.2)
    water = gis.segment_water(png)
    s1 = gis.voxelize_geoimage(png, p, (40, 40), 1500.0, (-30000.0, -30000.0), water=water)
    s2 = gis.voxelize_geoimage(tif, p, (40, 40), 1500.0, (-30000.0, -30000.0), water=water)
    assert np.array_equal(s1, s2)


def test_geotiff_dem_matches_ascii(tmp_path, shared_data):
    asc = read_dem(shared_data / "taihu_dem_aster_20s.asc")
    north_up = np.where(np.isnan(asc.values), -9999, asc.values)[::-1].astype(np.float32)
    top = asc.y0 + asc.dy * (asc.values.shape[0] - 1)
    write_geotiff(
        tmp_path / "dem.tif",
        north_up,
        scale=(asc.dx, asc.dy),
        tie=(asc.x0, top),
        epsg=4326,
        geographic=True,
        point=True,
        nodata=-9999,
    )
    tif = read_dem(tmp_path / "dem.tif")
    assert (tif.x0, tif.y0, tif.dx, tif.dy) == pytest.approx((asc.x0, asc.y0, asc.dx, asc.dy))
    assert tif.crs.to_epsg() == 4326
    assert np.array_equal(np.isnan(tif.values), np.isnan(asc.values))
    assert np.nanmax(np.abs(tif.values - asc.values)) == 0


def test_geotiff_errors(tmp_path):
    (tmp_path / "x.tif").write_bytes(b"II*\x00garbage")
    with pytest.raises(GISError, match=r"x\.tif: cannot read the raster"):
        read_dem(tmp_path / "x.tif")
    Image.fromarray(np.zeros((4, 4), np.float32)).save(tmp_path / "plain.tif")
    with pytest.raises(
        GISError,
        match=r"plain\.tif: not a one-band georeferenced DEM .*no "
        r"geotransform",
    ):
        read_dem(tmp_path / "plain.tif")
    img = read_image(tmp_path / "plain.tif")
    assert not img.georeferenced


def test_ndvi_geotiff_bloom_map_with_the_notebooks_threshold(tmp_path):
    # a one-band float NDVI GeoTIFF in UTM 51N (50 m pixels, like the GF-1 scene), land as
    # nodata: the notebook's rule NDVI > -0.025 gives the bloom, a 3 km x 2 km block
    n, px, x_ul, y_ul = 160, 50.0, 230_000.0, 3_460_000.0
    rows, cols = np.mgrid[0:n, 0:n]
    ndvi = np.full((n, n), -0.3, np.float32)
    block = (cols >= 40) & (cols < 100) & (rows >= 60) & (rows < 100)
    ndvi[block] = 0.2
    ndvi[:, :10] = -9999.0  # land
    write_geotiff(
        tmp_path / "ndvi.tif", ndvi, scale=(px, px), tie=(x_ul, y_ul), epsg=32651, nodata=-9999
    )
    image = read_image(tmp_path / "ndvi.tif")
    assert image.valid is not None and not image.valid[:, :10].any()
    import pyproj

    centre = pyproj.Transformer.from_crs(32651, 4326, always_xy=True).transform(
        x_ul + 70 * px, y_ul - 80 * px
    )
    p = gis.Projection(*centre)
    bloom = gis.read_bloom_map(image, p, (80, 80), 100.0, (-3950.0, -3950.0), threshold=-0.025)
    assert bloom.sum() * 100.0**2 == pytest.approx(3000 * 2000, rel=0.05)
    j, i = np.nonzero(bloom)
    assert (-3950 + 100 * i.mean(), -3950 + 100 * j.mean()) == pytest.approx((0, 0), abs=60)

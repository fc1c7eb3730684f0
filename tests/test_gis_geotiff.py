"""gis GeoTIFF reading (Pillow), for images and DEMs, checked against PNG + world file / ASC."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image, TiffImagePlugin, TiffTags

import gis
from gis import GISError, read_dem, read_image

GF = "taihu_bloom_ndvi_gf1_20210530.png"


def write_geotiff(path, pixels, *, scale, tie, epsg, geographic=False, point=False, nodata=None):
    ifd = TiffImagePlugin.ImageFileDirectory_v2()
    ifd[33550] = (float(scale[0]), float(scale[1]), 0.0)
    ifd.tagtype[33550] = TiffTags.DOUBLE
    ifd[33922] = (0.0, 0.0, 0.0, float(tie[0]), float(tie[1]), 0.0)
    ifd.tagtype[33922] = TiffTags.DOUBLE
    ifd[34735] = (
        1,
        1,
        0,
        2,
        1025,
        0,
        1,
        2 if point else 1,
        2048 if geographic else 3072,
        0,
        1,
        epsg,
    )
    ifd.tagtype[34735] = TiffTags.SHORT
    if nodata is not None:
        ifd[42113] = str(nodata)
        ifd.tagtype[42113] = TiffTags.ASCII
    Image.fromarray(pixels).save(path, tiffinfo=ifd)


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
    with pytest.raises(GISError, match=r"x\.tif: cannot read the TIFF"):
        read_dem(tmp_path / "x.tif")
    Image.fromarray(np.zeros((4, 4), np.float32)).save(tmp_path / "plain.tif")
    with pytest.raises(GISError, match=r"plain\.tif: not a one-band, north-up GeoTIFF DEM"):
        read_dem(tmp_path / "plain.tif")
    img = read_image(tmp_path / "plain.tif")
    assert not img.georeferenced

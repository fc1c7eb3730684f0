"""Satellite bloom products as start maps: NOAA CyAN's index with clouds, and index GeoTIFFs."""

from __future__ import annotations

import json
import re
import tomllib

import numpy as np
import pyproj
import pytest
import rasterio
from rasterio.transform import Affine
from test_cli import square_lake

from app.errors import ScenarioError
from app.scenario import parse_scenario
from app.setup import build_case, initial_start, lake_grid
from gis import GISError
from gis.bloom import cyan_index

BASE = """
duration = "1 h"
start = 2021-05-30T08:00:00+08:00
[lake]
file = "lake.geojson"
[grid]
cells = 60
[terrain]
show = false
"""

#: The square lake spans lon 120.0-120.1, lat 31.0-31.1.
BLOCK = (120.02, 120.05, 31.02, 31.05)  # strong bloom, DN 150
WEAK = (120.06, 120.09, 31.02, 31.05)  # weak, DN 50
CLOUD_LAT = 31.07  # clouds north of it: 30 % of the lake


def inside(lon, lat, box):
    return (lon >= box[0]) & (lon < box[1]) & (lat >= box[2]) & (lat < box[3])


def product_tif(path, values_of, dtype="uint8", nodata=None, px=100.0):
    """A GeoTIFF in UTM 51N over the lake, its pixel values a function of lon/lat."""
    to_utm = pyproj.Transformer.from_crs(4326, 32651, always_xy=True)
    x0, y1 = to_utm.transform(119.98, 31.12)
    x1, y0 = to_utm.transform(120.12, 30.98)
    w, h = int((x1 - x0) / px), int((y1 - y0) / px)
    transform = Affine(px, 0, x0, 0, -px, y1)
    rows, cols = np.mgrid[0:h, 0:w] + 0.5
    lon, lat = to_utm.transform(x0 + px * cols, y1 - px * rows, direction="INVERSE")
    profile = {
        "driver": "GTiff",
        "width": w,
        "height": h,
        "count": 1,
        "dtype": dtype,
        "crs": "EPSG:32651",
        "transform": transform,
        "nodata": nodata,
    }
    with rasterio.open(path, "w", **profile) as dst:
        dst.write(values_of(lon, lat).astype(dtype)[None])
    return path


def cyan_dn(lon, lat):
    dn = np.zeros(lon.shape, np.uint8)
    dn[inside(lon, lat, BLOCK)] = 150
    dn[inside(lon, lat, WEAK)] = 50
    dn[lat >= CLOUD_LAT] = 253
    dn[~inside(lon, lat, (120.0, 120.1, 31.0, 31.1))] = 254  # land
    return dn


def scenario(tmp_path, seed_map: str):
    square_lake(tmp_path / "lake.geojson", size=0.1, island=0.003, island_at=(0.4, -0.4))
    toml = BASE + "[seed_map]\n" + seed_map
    return parse_scenario(tomllib.loads(toml), source="t.toml", base=tmp_path)


def start_of(tmp_path, seed_map):
    s = scenario(tmp_path, seed_map)
    domain, projection, _ = lake_grid(s)
    phi, bloom = initial_start(s, domain, projection)
    return phi, bloom, domain, projection


def box_area(box):
    geod = pyproj.Geod(ellps="WGS84")
    lons = [box[0], box[1], box[1], box[0]]
    lats = [box[2], box[2], box[3], box[3]]
    return abs(geod.polygon_area_perimeter(lons, lats)[0])


def test_cyan_index_decodes_the_8_bit_values():
    ci = cyan_index(np.array([0, 1, 100, 249, 250, 253, 254, 255]))
    np.testing.assert_allclose(ci[:4], [0.0, 10 ** (3 / 250 - 4.2), 10**-3.0, 10 ** (2.988 - 4.2)])
    assert np.isnan(ci[4:]).all()


def test_a_cyan_map_with_clouds_gives_the_start_and_the_cloud_share(tmp_path):
    product_tif(tmp_path / "cyan.tif", cyan_dn)
    phi, bloom, domain, projection = start_of(
        tmp_path, 'file = "cyan.tif"\nproduct = "cyan"\nthreshold = 0.001\nmin_patch = "0 m"\n'
    )
    assert bloom.cloud_share == pytest.approx(0.3, abs=0.04)
    assert not bloom.cloud_filled
    assert bloom.area_m2 == pytest.approx(box_area(BLOCK), rel=0.08)  # the weak patch is not
    x, y = domain.coordinates()
    lon, lat = projection.inverse(*np.meshgrid(x, y))
    covered = phi <= 0
    assert inside(lon[covered], lat[covered], (120.015, 120.055, 31.015, 31.055)).all()
    case = build_case(
        scenario(
            tmp_path, 'file = "cyan.tif"\nproduct = "cyan"\nthreshold = 0.001\nmin_patch = "0 m"\n'
        )
    )
    [note] = [n for n in case.notes if "clouded" in n]
    assert re.search(r"cyan.tif is clouded over (29|30)\.\d% of the lake's water; left out", note)


def test_clouds_are_filled_from_a_prior_map(tmp_path):
    product_tif(tmp_path / "cyan.tif", cyan_dn)
    prior = (120.02, 120.04, 31.08, 31.095)  # under today's clouds
    ring = [
        [prior[0], prior[2]],
        [prior[1], prior[2]],
        [prior[1], prior[3]],
        [prior[0], prior[3]],
        [prior[0], prior[2]],
    ]
    (tmp_path / "yesterday.geojson").write_text(
        json.dumps({"type": "Polygon", "coordinates": [ring]})
    )
    _, bloom, _, _ = start_of(
        tmp_path,
        'file = "cyan.tif"\nproduct = "cyan"\nthreshold = 0.001\nmin_patch = "0 m"\n'
        'prior = "yesterday.geojson"\n',
    )
    assert bloom.cloud_filled
    assert bloom.area_m2 == pytest.approx(box_area(BLOCK) + box_area(prior), rel=0.08)


def test_an_index_geotiff_with_a_valid_range(tmp_path):
    def ndvi(lon, lat):
        values = np.where(inside(lon, lat, BLOCK), 0.3, -0.2)
        return np.where(lat > CLOUD_LAT, -9999.0, values)  # an undeclared fill value

    product_tif(tmp_path / "ndvi.tif", ndvi, dtype="float32")
    _, bloom, _, _ = start_of(
        tmp_path,
        'file = "ndvi.tif"\nvalid_range = [-1, 1]\nthreshold = 0.1\nmin_patch = "0 m"\n',
    )
    assert bloom.area_m2 == pytest.approx(box_area(BLOCK), rel=0.08)
    assert bloom.cloud_share is None


@pytest.mark.parametrize(
    ("seed_map", "match"),
    [
        (
            'file = "m.tif"\nproduct = "olci"\n',
            r'seed_map.product = \'olci\'; the one known is "cyan"',
        ),
        (
            'file = "m.tif"\nvalid_range = [0, 1]\n',
            r"valid_range = \[0.0, 1.0\] needs .*threshold",
        ),
        ('file = "m.tif"\nprior = "p.tif"\n', r"seed_map.prior fills a product's clouds"),
    ],
)
def test_bad_product_settings(tmp_path, seed_map, match):
    with pytest.raises(ScenarioError, match=match):
        scenario(tmp_path, seed_map)


def test_a_map_that_is_not_cyan_is_refused(tmp_path):
    product_tif(tmp_path / "f.tif", lambda lon, lat: lon * 0 + 0.5, dtype="float32")
    with pytest.raises(GISError, match=r"f.tif: not a CyAN map \(8-bit values"):
        start_of(tmp_path, 'file = "f.tif"\nproduct = "cyan"\n')


def test_clouds_are_filled_from_an_earlier_cyan_map(tmp_path):
    product_tif(tmp_path / "cyan.tif", cyan_dn)
    earlier = (120.02, 120.04, 31.075, 31.095)

    def yesterday(lon, lat):
        dn = np.zeros(lon.shape, np.uint8)
        dn[inside(lon, lat, earlier)] = 200
        dn[~inside(lon, lat, (120.0, 120.1, 31.0, 31.1))] = 254
        return dn

    product_tif(tmp_path / "yesterday.tif", yesterday)
    _, bloom, _, _ = start_of(
        tmp_path,
        'file = "cyan.tif"\nproduct = "cyan"\nthreshold = 0.001\nmin_patch = "0 m"\n'
        'prior = "yesterday.tif"\n',
    )
    assert bloom.cloud_filled
    assert bloom.area_m2 == pytest.approx(box_area(BLOCK) + box_area(earlier), rel=0.08)

"""The CF-NetCDF writer: xarray and GDAL read back the values, the times and the place."""

from __future__ import annotations

from datetime import datetime, timedelta, timezone

import numpy as np
import pyproj
import pytest
import rasterio
import xarray as xr

import gis
from app.outputs.netcdf import write_grid_series

PROJECTION = gis.Projection(120.2, 31.2)
START = datetime(2021, 5, 30, 8, 0, tzinfo=timezone(timedelta(hours=8)))


@pytest.fixture
def written(tmp_path):
    values = np.arange(2 * 4 * 5, dtype=float).reshape(2, 4, 5)
    values[0, 1, 2] = np.nan
    path = tmp_path / "f.nc"
    write_grid_series(path, {"phi": (values, {"units": "m", "long_name": "level set"})},
                      projection=PROJECTION, spacing=(100.0, 200.0), origin=(-200.0, -300.0),
                      times_s=np.array([0.0, 5400.0]), start=START, title="test")
    return path, values


def test_xarray_reads_values_times_and_coordinates(written):
    path, values = written
    with xr.open_dataset(path) as ds:
        np.testing.assert_array_equal(ds["phi"].values, values.astype(np.float32))
        # CF time in UTC: 08:00 at +08:00 is midnight, then 01:30
        assert list(ds["time"].values.astype("datetime64[m]").astype(str)) == [
            "2021-05-30T00:00", "2021-05-30T01:30"]
        assert ds["x"].values.tolist() == [-200.0, -100.0, 0.0, 100.0, 200.0]
        assert ds["y"].values.tolist() == [-300.0, -100.0, 100.0, 300.0]
        lon, lat = PROJECTION.inverse(np.array([100.0]), np.array([-100.0]))
        assert float(ds["lon"][1, 3]) == pytest.approx(float(lon[0]), abs=1e-12)
        assert float(ds["lat"][1, 3]) == pytest.approx(float(lat[0]), abs=1e-12)
        assert pyproj.CRS.from_cf(ds["crs"].attrs).equals(PROJECTION.crs)
        assert ds.attrs["Conventions"] == "CF-1.8"


def test_gdal_places_the_grid_in_the_lake_projection(written):
    path, _ = written
    with rasterio.open(f"netcdf:{path}:phi") as src:
        assert pyproj.CRS.from_wkt(src.crs.to_wkt()).equals(PROJECTION.crs)
        assert tuple(src.bounds) == pytest.approx((-250.0, -400.0, 250.0, 400.0))
        assert src.count == 2

"""fields.nc: every run's phi, covered and arrival time at the output times, as CF-NetCDF."""

from __future__ import annotations

import tomllib

import numpy as np
import pandas as pd
import pyproj
import pytest
import pyvista as pv
import xarray as xr

from app.run import run_case
from app.scenario import parse_scenario
from app.setup import build_case

SCENARIO = """
duration = "3 h"
start = 2021-05-30T08:00:00+08:00
[lake]
lake_at = [120.2, 31.2]
[grid]
cells = 40
[[seeds]]
lon = 120.2
lat = 31.2
radius = "3 km"
[growth]
speed = "500 m/h"
[output]
every = "1 h"
[terrain]
show = false
"""


def test_fields_nc_reopens_with_the_right_times_crs_and_values(tmp_path):
    case = build_case(parse_scenario(tomllib.loads(SCENARIO)))
    run_case(case, tmp_path / "out", frames=False, quiet=True)
    with xr.open_dataset(tmp_path / "out" / "fields.nc") as fields:
        expected = pd.date_range("2021-05-30T00:00", periods=4, freq="1h")  # UTC
        np.testing.assert_array_equal(fields.time.values, expected.values)
        assert fields.phi.dims == ("time", "y", "x")
        assert fields.phi.shape == (4, *case.domain.shape)
        crs = pyproj.CRS.from_wkt(fields.crs.attrs["crs_wkt"])
        assert crs.equals(case.projection.crs)
        assert fields.phi.attrs["grid_mapping"] == "crs"
        # the last phi is the run's final state, as phi_final.vti holds it
        final = pv.read(tmp_path / "out" / "phi_final.vti")
        ny, nx = case.domain.shape
        np.testing.assert_allclose(
            fields.phi[-1].values, final["phi"].reshape(ny, nx), rtol=1e-5, atol=1e-3
        )
        water = ~case.domain.solid
        covered = fields.covered.values
        assert np.all(np.isnan(covered[:, ~water]))
        cell = float(np.prod(case.domain.spacing))
        areas = np.nansum(covered, axis=(1, 2)) * cell
        assert np.all(np.diff(areas) > 0)  # growing
        assert areas[-1] == pytest.approx(case.simulation.covered_area(), rel=0.05)
        arrival = fields.arrival_time.values  # hours, known by each output time
        assert np.nanmax(arrival[1]) <= 1.0 + 1e-6 and np.nanmax(arrival[-1]) > 2.0
        first = np.where(
            np.isfinite(case.simulation.arrival) & water, case.simulation.arrival / 3600.0, np.nan
        )
        np.testing.assert_allclose(arrival[-1], first, rtol=1e-5, equal_nan=True)
        assert fields.lon.shape == (ny, nx) and 120.0 < float(fields.lon.mean()) < 120.4


def test_a_long_series_is_kept_on_a_temporary_file(tmp_path, monkeypatch):
    import app.outputs.results

    monkeypatch.setattr(app.outputs.results, "FIELDS_IN_MEMORY", 0)  # every series on disk
    case = build_case(parse_scenario(tomllib.loads(SCENARIO.replace('"3 h"', '"1 h"'))))
    run_case(case, tmp_path / "out", frames=False, quiet=True)
    with xr.open_dataset(tmp_path / "out" / "fields.nc") as fields:
        assert fields.phi.shape == (2, *case.domain.shape)
        np.testing.assert_allclose(fields.phi[-1].values, case.simulation.phi, atol=1e-3)

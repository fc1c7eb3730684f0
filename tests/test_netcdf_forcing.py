"""CF-NetCDF currents and winds (xarray): found by CF names, in their units, on any grid."""

from __future__ import annotations

import tomllib

import numpy as np
import pandas as pd
import pytest
import xarray as xr
from test_cli import square_lake

from app import forcing
from app.errors import ScenarioError
from app.scenario import parse_scenario
from app.setup import build_case, grid_lonlat

#: The square lake spans lon 120.0-120.2, lat 31.0-31.2; 2021-05-30T08:00+08:00 is 00:00 UTC.
BASE = """
duration = "2 h"
start = 2021-05-30T08:00:00+08:00
[lake]
file = "lake.geojson"
[grid]
cells = 40
[[seeds]]
lon = 120.06
lat = 31.1
radius = "2 km"
[terrain]
show = false
"""


def scenario(tmp_path, drift: str):
    square_lake(tmp_path / "lake.geojson", size=0.2, island=0.01, island_at=(0.35, 0.35))
    return parse_scenario(tomllib.loads(BASE + drift), source="t.toml", base=tmp_path)


def write(tmp_path, name, variables, coords, **attrs):
    dataset = xr.Dataset(variables, coords=coords, attrs=attrs)
    encoding = {k: {"_FillValue": np.float32(-9999.0)} for k in variables}
    dataset.to_netcdf(tmp_path / name, engine="netcdf4", encoding=encoding)
    return tmp_path / name


def rotated_grid(angle=30.0, n=24, step=0.02, centre=(120.1, 31.1)):
    """2-D lon/lat of a grid whose rows run ``angle`` degrees from east (a curvilinear grid)."""
    a = np.radians(angle)
    j, i = np.mgrid[0:n, 0:n] - (n - 1) / 2
    east, north = step * (i * np.cos(a) - j * np.sin(a)), step * (i * np.sin(a) + j * np.cos(a))
    return centre[0] + east / np.cos(np.radians(centre[1])), centre[1] + north


def curvilinear_current(tmp_path, u, v, unit="cm s-1", times=None, name="currents.nc"):
    lon, lat = rotated_grid()
    dims = ("eta", "xi") if times is None else ("time", "eta", "xi")
    coords = {
        "lon": (("eta", "xi"), lon, {"standard_name": "longitude", "units": "degrees_east"}),
        "lat": (("eta", "xi"), lat, {"standard_name": "latitude", "units": "degrees_north"}),
    }
    if times is not None:
        coords["time"] = ("time", pd.to_datetime(times))
    shape = lon.shape if times is None else (len(times), *lon.shape)
    variables = {
        "U": (
            dims,
            np.broadcast_to(u, shape).astype("f4"),
            {"standard_name": "eastward_sea_water_velocity", "units": unit},
        ),
        "V": (
            dims,
            np.broadcast_to(v, shape).astype("f4"),
            {"standard_name": "northward_sea_water_velocity", "units": unit},
        ),
    }
    return write(tmp_path, name, variables, coords)


def drift_at(case, t=0.0):
    """The drift (ux, uy) on the lake's water at ``t``, steady or not."""
    sim, water = case.simulation, ~case.domain.solid
    ux, uy = sim._drift_fn(t) if sim._drift is None else (sim._drift.ux, sim._drift.uy)
    return np.broadcast_to(ux, water.shape)[water], np.broadcast_to(uy, water.shape)[water]


def centroid_x(simulation):
    x, _ = simulation.domain.coordinates()
    inside = simulation.phi <= 0
    return float((np.broadcast_to(x, inside.shape)[inside]).mean())


def test_a_curvilinear_current_in_cm_per_s_moves_a_patch_east(tmp_path):
    curvilinear_current(tmp_path, 10.0, 0.0)
    case = build_case(scenario(tmp_path, '[drift]\nfield = "currents.nc"\n'))
    ux, uy = drift_at(case)
    np.testing.assert_allclose(ux, 0.1, atol=1e-6)
    np.testing.assert_allclose(uy, 0.0, atol=1e-6)
    before = centroid_x(case.simulation)
    case.simulation.advance(7200.0)
    assert centroid_x(case.simulation) - before == pytest.approx(720.0, abs=120.0)


def test_masked_cells_stay_missing(tmp_path):
    lon, _ = rotated_grid()
    u = np.where(lon > 120.13, np.nan, 10.0)  # the lake's east side is masked
    curvilinear_current(tmp_path, u, 0.0)
    case = build_case(scenario(tmp_path, '[drift]\nfield = "currents.nc"\n'))
    ux = np.asarray(case.simulation._drift.ux)
    lon_grid, _ = grid_lonlat(case.domain, case.projection)
    water = ~case.domain.solid
    np.testing.assert_allclose(ux[water & (lon_grid < 120.1)], 0.1, atol=1e-6)  # not diluted
    assert np.all(ux[water & (lon_grid > 120.16)] == 0.0)
    [note] = [n for n in case.notes if "currents.nc: U has no data" in n]
    assert "no current is assumed there" in note


def test_a_time_varying_current_is_interpolated_in_time(tmp_path):
    u = np.array([0.0, 20.0])[:, None, None]
    curvilinear_current(tmp_path, u, 0.0, times=["2021-05-30T00:00", "2021-05-30T02:00"])
    case = build_case(scenario(tmp_path, '[drift]\nfield = "currents.nc"\n'))
    for t, expected in ((0.0, 0.0), (3600.0, 0.1), (7200.0, 0.2)):
        np.testing.assert_allclose(drift_at(case, t)[0], expected, atol=1e-6)


def test_a_current_that_misses_the_lake_or_the_period_is_refused(tmp_path):
    curvilinear_current(tmp_path, 10.0, 0.0, name="far.nc")
    far = xr.open_dataset(tmp_path / "far.nc").load()
    far = far.assign_coords(lon=far.lon + 30.0)
    far.to_netcdf(tmp_path / "moved.nc")
    with pytest.raises(ScenarioError, match=r"moved.nc: the grid \(lon 14\d.*does not overlap"):
        build_case(scenario(tmp_path, '[drift]\nfield = "moved.nc"\n'))
    curvilinear_current(tmp_path, 10.0, 0.0, times=["2020-01-01T00:00", "2020-01-02T00:00"])
    with pytest.raises(
        ScenarioError,
        match=r"currents.nc runs from 2020-01-01T00:00:00 to "
        r"2020-01-02T00:00:00, outside the run",
    ):
        build_case(scenario(tmp_path, '[drift]\nfield = "currents.nc"\n'))


def era5(tmp_path, u10=10.0, v10=0.0):
    """An ERA5-like file: lat decreasing, lon 0-360, hours since 1900, float32 u10/v10."""
    lon, lat = np.arange(119.5, 120.76, 0.25), np.arange(31.75, 30.49, -0.25)
    shape = (3, lat.size, lon.size)
    hours = (pd.Timestamp("2021-05-29T23:00") - pd.Timestamp("1900-01-01")) / pd.Timedelta("1h")
    coords = {
        "longitude": ("longitude", lon, {"units": "degrees_east"}),
        "latitude": ("latitude", lat, {"units": "degrees_north"}),
        "time": (
            "time",
            hours + np.arange(3.0) * 1.5,
            {"units": "hours since 1900-01-01 00:00:00.0", "calendar": "gregorian"},
        ),
    }
    variables = {
        "u10": (
            ("time", "latitude", "longitude"),
            np.full(shape, u10, "f4"),
            {"units": "m s**-1", "long_name": "10 metre U wind component"},
        ),
        "v10": (
            ("time", "latitude", "longitude"),
            np.full(shape, v10, "f4"),
            {"units": "m s**-1", "long_name": "10 metre V wind component"},
        ),
    }
    return write(tmp_path, "era5.nc", variables, coords)


def test_an_era5_wind_with_factor_and_deflection_gives_the_expected_drift(tmp_path):
    era5(tmp_path, u10=10.0)  # a 10 m/s west wind
    case = build_case(
        scenario(
            tmp_path, '[drift]\nwind_field = "era5.nc"\nwind_factor = 0.03\nwind_deflection = 30\n'
        )
    )
    ux, uy = drift_at(case, 3600.0)  # 0.3 m/s towards 90 + 30 degrees clockwise from north
    np.testing.assert_allclose(ux, 0.3 * np.sin(np.radians(120)), atol=1e-6)
    np.testing.assert_allclose(uy, 0.3 * np.cos(np.radians(120)), atol=1e-6)


def test_a_wind_and_a_current_add_up(tmp_path):
    era5(tmp_path, u10=0.0, v10=10.0)  # from the south: 0.3 m/s north
    curvilinear_current(tmp_path, 10.0, 0.0)
    case = build_case(
        scenario(tmp_path, '[drift]\nfield = "currents.nc"\nwind_field = "era5.nc"\n')
    )
    ux, uy = drift_at(case, 1800.0)
    np.testing.assert_allclose(ux, 0.1, atol=1e-6)
    np.testing.assert_allclose(uy, 0.3, atol=1e-6)
    (tmp_path / "wind.csv").write_text(
        "time,speed,direction\n2021-05-30T08:00+08:00,10,270\n2021-05-30T10:00+08:00,10,270\n"
    )
    case = build_case(
        scenario(
            tmp_path,
            '[drift]\nfield = "currents.nc"\nstation = "wind.csv"\nwind_deflection = -90\n',
        )
    )
    ux, uy = drift_at(case, 3600.0)
    np.testing.assert_allclose(ux, 0.1, atol=1e-6)  # a west wind, turned 90 degrees left
    np.testing.assert_allclose(uy, 0.3, atol=1e-6)


def test_level_names_and_units_from_the_scenario_and_the_file(tmp_path):
    lon, lat = np.linspace(119.9, 120.3, 5), np.linspace(30.9, 31.3, 5)
    u = np.stack([np.full((5, 5), 0.2), np.full((5, 5), 0.1)])
    coords = {"lon": ("lon", lon), "lat": ("lat", lat), "depth": ("depth", [0.5, 5.0])}
    variables = {
        "UU": (("depth", "lat", "lon"), u, {"units": "knots"}),
        "VV": (("depth", "lat", "lon"), 0 * u, {"units": "knots"}),
    }
    write(tmp_path, "model.nc", variables, coords)
    with pytest.raises(
        ScenarioError,
        match=r"model.nc: no eastward current variable .*"
        r"name it with drift.u \(the file holds UU, VV\)",
    ):
        build_case(scenario(tmp_path, '[drift]\nfield = "model.nc"\n'))
    drift = '[drift]\nfield = "model.nc"\nu = "UU"\nv = "VV"\n'
    with pytest.raises(
        ScenarioError,
        match=r"UU has 2 levels along 'depth'; choose one with "
        r"drift.level",
    ):
        build_case(scenario(tmp_path, drift))
    case = build_case(scenario(tmp_path, drift + "level = 1\n"))
    np.testing.assert_allclose(drift_at(case)[0], 0.1 * 1852 / 3600)
    with pytest.raises(ScenarioError, match=r"drift.level = 2, but 'depth' has 2 levels"):
        build_case(scenario(tmp_path, drift + "level = 2\n"))


@pytest.mark.parametrize(
    ("unit", "value", "match"),
    [
        (
            "m s-1",
            1e4,
            r"currents.nc: U = 10000 m s-1 \(lon .*\) is a current of 10000 m/s, "
            r"beyond any \(10 m/s\)",
        ),
        ("furlongs", 1.0, r"currents.nc: U units = 'furlongs' is not a speed unit"),
    ],
)
def test_impossible_currents_and_unknown_units_are_refused(tmp_path, unit, value, match):
    curvilinear_current(tmp_path, value, 0.0, unit=unit)
    with pytest.raises(ScenarioError, match=match):
        build_case(scenario(tmp_path, '[drift]\nfield = "currents.nc"\n'))


def test_unreadable_and_missing_files_name_the_file(tmp_path):
    (tmp_path / "bad.nc").write_text("not netcdf")
    with pytest.raises(ScenarioError, match=r"cannot read NetCDF file '.*bad.nc'"):
        build_case(scenario(tmp_path, '[drift]\nfield = "bad.nc"\n'))
    with pytest.raises(ScenarioError, match=r"NetCDF file '.*nope.nc' not found"):
        build_case(scenario(tmp_path, '[drift]\nwind_field = "nope.nc"\n'))


def test_cf_unit_strings():
    assert forcing.cf_speed_unit("m s-1") == "m/s"
    assert forcing.cf_speed_unit("cm s**-1") == "cm/s"
    assert forcing.cf_speed_unit("knots") == "knots"


def test_times_that_are_not_cf_times_are_refused(tmp_path):
    lon, lat = np.linspace(119.9, 120.3, 5), np.linspace(30.9, 31.3, 5)
    coords = {
        "lon": ("lon", lon),
        "lat": ("lat", lat),
        "time": ("time", [0.0, 3600.0], {"units": "seconds"}),
    }
    u = np.full((2, 5, 5), 0.1)
    variables = {
        "uo": (("time", "lat", "lon"), u, {"units": "m/s"}),
        "vo": (("time", "lat", "lon"), u, {"units": "m/s"}),
    }
    write(tmp_path, "c.nc", variables, coords)
    with pytest.raises(
        ScenarioError,
        match=r"c.nc: the times along 'time' are not CF times "
        r"\(units 'seconds'\); give them units such as",
    ):
        build_case(scenario(tmp_path, '[drift]\nfield = "c.nc"\n'))


def test_an_unstructured_mesh_current_is_interpolated_on_its_triangles(tmp_path):
    rng = np.random.default_rng(3)
    lon, lat = rng.uniform(119.95, 120.25, 400), rng.uniform(30.95, 31.25, 400)
    far_lon, far_lat = rng.uniform(100.0, 101.0, 50), rng.uniform(20.0, 21.0, 50)
    lon, lat = np.concatenate([lon, far_lon]), np.concatenate([lat, far_lat])
    coords = {
        "lon": ("node", lon, {"standard_name": "longitude", "units": "degrees_east"}),
        "lat": ("node", lat, {"standard_name": "latitude", "units": "degrees_north"}),
    }
    u = 0.05 + 0.5 * (lon - 120.0)  # linear in lon: exact on triangles
    variables = {
        "u": (("node",), u, {"units": "m s-1"}),
        "v": (("node",), 0 * u, {"units": "m s-1"}),
    }
    write(tmp_path, "mesh.nc", variables, coords)
    case = build_case(scenario(tmp_path, '[drift]\nfield = "mesh.nc"\n'))
    lon_grid, _ = grid_lonlat(case.domain, case.projection)
    ux, _ = drift_at(case)
    np.testing.assert_allclose(ux, 0.05 + 0.5 * (lon_grid[~case.domain.solid] - 120.0), atol=1e-6)


def test_a_regular_grid_far_from_the_lake_is_refused_as_not_overlapping(tmp_path):
    lon, lat = np.array([20.0, 20.2, 20.4]), np.array([11.0, 11.2, 11.4])
    write(tmp_path, "far.nc",
          {"u": (("lat", "lon"), np.full((3, 3), 0.1), {"units": "m s-1"}),
           "v": (("lat", "lon"), np.zeros((3, 3)), {"units": "m s-1"})},
          {"lat": ("lat", lat, {"units": "degrees_north"}),
           "lon": ("lon", lon, {"units": "degrees_east"})})
    with pytest.raises(ScenarioError, match=r"far.nc: the grid \(.*\) does not overlap the lake"):
        build_case(scenario(tmp_path, '[drift]\nfield = "far.nc"\n'))

from __future__ import annotations

from datetime import datetime, timedelta, timezone

import numpy as np
import pytest

from app import forcing
from app.errors import ScenarioError

CSV = """# station: Taihu Meiliang buoy (synthetic)
time,speed,direction
2021-05-30T08:00:00+08:00,4.0,180
2021-05-30T09:00:00+08:00,,90
2021-05-30T10:00:00+08:00,2.0,270
"""


def test_towards_and_wind_conventions():
    ux, uy = forcing.towards_vector(1.0, 90.0)  # towards the east
    assert (ux, uy) == pytest.approx((1.0, 0.0), abs=1e-12)
    ux, uy = forcing.wind_drift(10.0, 180.0, 0.03)  # wind from the south drifts north
    assert (ux, uy) == pytest.approx((0.0, 0.3), abs=1e-12)
    ux, uy = forcing.wind_drift(10.0, 225.0, 0.03)  # south-west wind drifts north-east
    assert ux == pytest.approx(uy) and ux > 0


def test_station_series_interpolates_components(tmp_path):
    path = tmp_path / "wind.csv"
    path.write_text(CSV)
    series = forcing.read_station_csv(path)
    assert len(series.times) == 2  # the row with no speed is a sensor gap
    start = datetime(2021, 5, 30, 8, tzinfo=timezone(timedelta(hours=8)))
    drift = forcing.StationDrift(series, start, factor=0.03)
    assert drift(0.0) == pytest.approx((0.0, 0.12), abs=1e-12)  # from the south
    assert drift(-100.0) == pytest.approx(drift(0.0))  # held before the first sample
    assert drift(7200.0) == pytest.approx((0.06, 0.0), abs=1e-12)  # from the west
    assert drift(3600.0) == pytest.approx((0.03, 0.06), abs=1e-12)  # halfway, by components
    assert drift(1e6) == pytest.approx(drift(7200.0))


def test_station_naive_times_take_the_start_zone(tmp_path):
    path = tmp_path / "wind.csv"
    path.write_text("timestamp,WS (km/h),WD\n2021-05-30 08:00,36,0\n2021-05-30 09:00,36,0\n")
    series = forcing.read_station_csv(path)
    assert series.speed == pytest.approx([10.0, 10.0])  # the unit in the header
    start = datetime(2021, 5, 30, 7, tzinfo=timezone(timedelta(hours=8)))
    drift = forcing.StationDrift(series, start, 0.03)
    np.testing.assert_allclose(drift.t, [3600.0, 7200.0])


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("time,speed\n2021-05-30T08:00,1\n", r"no direction column.*one of direction"),
        ("time,speed,direction\nyesterday,1,2\n", r"line 2: time 'yesterday' is not an ISO"),
        ("time,speed,direction\n", r"no data rows"),
        ("time,speed,direction\n2021-05-30T08:00,x,y\n", r"no row has a usable speed"),
        (
            "time,speed,direction\n2021-05-30T09:00,1,2\n2021-05-30T08:00,1,2\n",
            r"line 3: time 2021-05-30T08:00:00 comes before line 2's .*sort the rows by time",
        ),
        ("time,speed (furlongs/h),direction\n2021-05-30T08:00,1,2\n", r"unknown speed unit"),
    ],
)
def test_station_errors(tmp_path, text, match):
    path = tmp_path / "wind.csv"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=match):
        forcing.read_station_csv(path)


def test_station_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match=r"wind station file '.*nope.csv' not found"):
        forcing.read_station_csv(tmp_path / "nope.csv")


def test_asc_grid_reads_north_first(tmp_path):
    path = tmp_path / "g.asc"
    path.write_text(
        "ncols 3\nnrows 2\nxllcenter 120.0\nyllcenter 31.0\ncellsize 0.5\n"
        "NODATA_value -9999\n1 2 3\n4 5 -9999\n"
    )
    grid = forcing.read_lonlat_grid(path)
    np.testing.assert_allclose(grid.lon, [120.0, 120.5, 121.0])
    np.testing.assert_allclose(grid.lat, [31.0, 31.5])
    assert grid.values["value"][1, 0] == 1.0  # the first row is the north one
    assert np.isnan(grid.values["value"][0, 2])
    out = forcing.sample_lonlat_grid(
        grid, "value", np.array([120.25, 119.0]), np.array([31.25, 31.5])
    )
    np.testing.assert_allclose(out, [3.0, 1.0])  # bilinear; outside: the nearest edge


def test_npz_time_varying_field(tmp_path):
    path = tmp_path / "field.npz"
    u = np.stack([np.zeros((2, 3)), np.ones((2, 3))])
    np.savez(path, lon=[120.0, 120.5, 121.0], lat=[31.0, 31.5], u=u, v=-u, time_s=[0.0, 100.0])
    grid = forcing.read_lonlat_grid(path)
    ux = forcing.sample_lonlat_grid(grid, "u", np.full((4, 5), 120.2), np.full((4, 5), 31.2))
    assert ux.shape == (2, 4, 5)
    drift = forcing.GriddedDrift(ux, -ux, grid.time_s)
    assert drift.steady is None
    a, b = drift(25.0)
    assert a.shape == (4, 5) and a[0, 0] == pytest.approx(0.25) and b[0, 0] == pytest.approx(-0.25)
    assert drift(500.0)[0][0, 0] == pytest.approx(1.0)


def test_a_field_with_one_time_is_steady():
    ux = np.full((1, 3, 4), 0.2)
    drift = forcing.GriddedDrift(ux, -ux, np.array([0.0]))
    a, b = drift.steady
    assert a.shape == (3, 4) and a[0, 0] == 0.2 and b[0, 0] == -0.2
    assert drift(1e4)[0][0, 0] == 0.2


@pytest.mark.parametrize(
    ("name", "payload", "match"),
    [
        ("bad.npz", {"lon": [1.0, 2.0], "u": np.zeros((2, 2))}, r"needs 1-D arrays lon and lat"),
        (
            "bad.npz",
            {"lon": [1.0, 2.0], "lat": [1.0, 2.0], "u": np.zeros((3, 2))},
            r"u has shape \(3, 2\), expected \(2, 2\)",
        ),
        (
            "bad.npz",
            {"lon": [2.0, 1.0], "lat": [1.0, 2.0], "u": np.zeros((2, 2))},
            r"must increase",
        ),
    ],
)
def test_grid_errors(tmp_path, name, payload, match):
    path = tmp_path / name
    np.savez(path, **payload)
    with pytest.raises(ScenarioError, match=match):
        forcing.read_lonlat_grid(path)


def test_grid_files_that_are_not_grids(tmp_path):
    (tmp_path / "empty.asc").write_text("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n")
    with pytest.raises(ScenarioError, match=r"empty.asc: the header says 2 x 2 values"):
        forcing.read_lonlat_grid(tmp_path / "empty.asc")  # and no numpy warning
    (tmp_path / "text.npz").write_text("not a zip")
    with pytest.raises(ScenarioError, match=r"text.npz: not a NumPy .npz file"):
        forcing.read_lonlat_grid(tmp_path / "text.npz")


def test_grid_missing_and_unknown_format(tmp_path):
    with pytest.raises(ScenarioError, match=r"not found"):
        forcing.read_lonlat_grid(tmp_path / "nope.asc")
    (tmp_path / "x.tif").write_text("")
    with pytest.raises(ScenarioError, match=r"unknown grid format; use .asc or .npz"):
        forcing.read_lonlat_grid(tmp_path / "x.tif")


def test_station_compass_points_and_calm_rows(tmp_path):
    path = tmp_path / "wind.csv"
    path.write_text(
        "time,speed,direction\n2021-05-30T08:00,3,NE\n2021-05-30T09:00,0,calm\n"
        "2021-05-30T10:00,2,ssw\n"
    )
    series = forcing.read_station_csv(path)
    np.testing.assert_allclose(series.direction, [45.0, 202.5])
    assert forcing.COMPASS["W"] == 270.0


def test_asc_grid_in_projected_metres_is_refused(tmp_path):
    import pyproj

    path = tmp_path / "utm.asc"
    path.write_text(
        "ncols 2\nnrows 2\nxllcenter 200000\nyllcenter 3400000\ncellsize 1000\n1 2\n3 4\n"
    )
    path.with_suffix(".prj").write_text(pyproj.CRS.from_epsg(32651).to_wkt(version="WKT1_ESRI"))
    with pytest.raises(ScenarioError, match=r"utm.asc: the grid is in .*51N.*lon/lat degrees"):
        forcing.read_lonlat_grid(path)

"""Forcing that would hang a run or silently drive it wrong: refused in one line, or noted."""

from __future__ import annotations

import re
import tomllib

import numpy as np
import pytest

from app import forcing
from app.cli import main
from app.errors import ScenarioError
from app.scenario import parse_scenario
from app.setup import build_case

BASE = """
duration = "1 h"
start = 2021-05-30T08:00:00+08:00
[lake]
lake_at = [120.2, 31.2]
[grid]
cells = 40
[terrain]
show = false
"""

#: Taihu lies within lon 119.9-120.7, lat 30.9-31.6.
LON, LAT = [119.5, 121.0], [30.5, 32.0]


def scenario(extra: str, tmp_path, base: str = BASE):
    return parse_scenario(tomllib.loads(base + extra), source="t.toml", base=tmp_path)


def station(tmp_path, rows: str, name: str = "wind.csv"):
    (tmp_path / name).write_text("time,speed,direction\n" + rows)
    return tmp_path / name


# -- station series ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("value", "match"),
    [
        ("1e6", r"line 3: speed 1e6 is not a wind speed \(0 to 75 m/s\).*leave the cell empty"),
        ("-9999", r"line 3: speed -9999 is not a wind speed"),
        ("9999", r"line 3: speed 9999 is not a wind speed"),
        ("1e30", r"line 3: speed 1e30 is not a wind speed"),
    ],
)
def test_station_fill_values_and_impossible_speeds_are_refused(tmp_path, value, match):
    path = station(
        tmp_path, f"2021-05-30T08:00,3,90\n2021-05-30T09:00,{value},90\n2021-05-30T10:00,3,90\n"
    )
    with pytest.raises(ScenarioError, match=match):
        forcing.read_station_csv(path)


def test_station_direction_fill_value_is_refused(tmp_path):
    path = station(tmp_path, "2021-05-30T08:00,3,90\n2021-05-30T09:00,3,-9999\n")
    with pytest.raises(ScenarioError, match=r"line 3: direction -9999 is not a direction"):
        forcing.read_station_csv(path)


def test_near_duplicate_station_times_are_merged_with_a_note(tmp_path):
    path = station(
        tmp_path,
        "2021-05-30T08:00:00,3,90\n2021-05-30T08:00:00.000001,3,90\n"
        "2021-05-30T09:00:00,4,90\n2021-05-30T09:00:01,4,90\n2021-05-30T10:00:00,5,90\n",
    )
    series = forcing.read_station_csv(path)
    assert len(series.times) == 3
    np.testing.assert_allclose(series.speed, [3.0, 4.0, 5.0])
    assert len(series.notes) == 1 and "merged 2 row(s)" in series.notes[0]
    assert "line 3, 5" in series.notes[0]
    # the step limit is half the real interval, not half a microsecond
    case = build_case(scenario('[drift]\nstation = "wind.csv"\n', tmp_path))
    assert case.simulation.max_dt == pytest.approx(1800.0)
    assert any("merged 2 row(s)" in note for note in case.notes)


def test_unsorted_station_rows_name_the_row(tmp_path):
    path = station(
        tmp_path, "2021-05-30T08:00,3,90\n2021-05-30T10:00,3,90\n2021-05-30T09:00,3,90\n"
    )
    with pytest.raises(ScenarioError, match=r"line 4: time 2021-05-30T09:00:00 comes before"):
        forcing.read_station_csv(path)


def test_a_station_of_another_year_is_refused(tmp_path):
    station(tmp_path, "2019-05-30T08:00,3,90\n2019-05-30T09:00,3,90\n")
    with pytest.raises(
        ScenarioError,
        match=r"wind.csv runs from 2019-05-30T08:00:00 .* outside "
        r"the run",
    ):
        build_case(scenario('[drift]\nstation = "wind.csv"\n', tmp_path))


def test_a_station_covering_part_of_the_run_is_noted(tmp_path):
    station(tmp_path, "2021-05-30T08:00+08:00,3,90\n2021-05-30T08:30+08:00,3,90\n")
    case = build_case(scenario('[drift]\nstation = "wind.csv"\n', tmp_path))
    [note] = [n for n in case.notes if "wind.csv" in n]
    assert "covers only part of the run" in note and "last sample is held for the 30 min" in note


# -- gridded fields ------------------------------------------------------------------------


def field(tmp_path, name: str = "f.npz", lon=LON, lat=LAT, **arrays):
    shape = (len(lat), len(lon))
    payload = {"u": np.full(shape, 0.1), "v": np.zeros(shape), **arrays}
    np.savez(tmp_path / name, lon=lon, lat=lat, **payload)
    return tmp_path / name


@pytest.mark.parametrize("fill", [-9999.0, 9999.0, 1e30])
def test_currents_with_fill_values_are_refused_naming_the_cell(tmp_path, fill):
    u = np.full((2, 2), 0.1)
    u[1, 0] = fill
    field(tmp_path, u=u)
    with pytest.raises(
        ScenarioError,
        match=rf"f.npz: u\[1, 0\] = {re.escape(f'{fill:g}')} \(lon 119.5, lat 32\)"
        r".*beyond any \(10 m/s\).*mark missing data as NaN",
    ):
        build_case(scenario('[drift]\nfield = "f.npz"\n', tmp_path))


@pytest.mark.parametrize(
    ("payload", "match"),
    [
        ({"lon": [119.5, np.nan]}, r"f.npz: lon holds nan at index 1"),
        ({"lat": [np.nan, 32.0]}, r"f.npz: lat holds nan at index 0"),
        (
            {"time_s": np.zeros((2, 1)), "u": np.zeros((2, 2, 2)), "v": np.zeros((2, 2, 2))},
            r"f.npz: time_s must be 1-D .*got shape \(2, 1\)",
        ),
        (
            {"time_s": [0.0, np.nan], "u": np.zeros((2, 2, 2)), "v": np.zeros((2, 2, 2))},
            r"f.npz: time_s holds nan at index 1",
        ),
        (
            {"time_s": [0.0, 0.0], "u": np.zeros((2, 2, 2)), "v": np.zeros((2, 2, 2))},
            r"f.npz: time_s must increase; time_s\[1\] = 0 follows 0",
        ),
    ],
)
def test_bad_axes_name_the_file_and_key(tmp_path, payload, match):
    field(tmp_path, **payload)
    with pytest.raises(ScenarioError, match=match):
        forcing.read_lonlat_grid(tmp_path / "f.npz")


def test_a_field_far_from_the_lake_is_refused(tmp_path):
    field(tmp_path, lon=[20.0, 21.0], lat=[30.5, 32.0])
    with pytest.raises(
        ScenarioError,
        match=r"f.npz: the grid \(lon 20 to 21.*\) does not "
        r"overlap the lake \(lon 1[12]\d",
    ):
        build_case(scenario('[drift]\nfield = "f.npz"\n', tmp_path))


def test_all_nan_currents_are_refused(tmp_path):
    field(tmp_path, u=np.full((2, 2), np.nan), v=np.full((2, 2), np.nan))
    with pytest.raises(ScenarioError, match=r"f.npz: u has no data .* anywhere on the lake"):
        build_case(scenario('[drift]\nfield = "f.npz"\n', tmp_path))


def test_a_field_covering_part_of_the_lake_is_noted(tmp_path):
    field(tmp_path, lon=[120.2, 121.0])
    case = build_case(scenario('[drift]\nfield = "f.npz"\n', tmp_path))
    [note] = [n for n in case.notes if "f.npz" in n]
    assert "% of the lake's water; beyond it the nearest edge value is held" in note


def test_a_field_in_0_to_360_longitudes_drives_a_lake_west_of_greenwich(tmp_path):
    from app.setup import grid_lonlat, lake_grid

    domain, projection, _ = lake_grid(scenario("", tmp_path))
    lon, lat = grid_lonlat(domain, projection)
    grid = forcing.LonLatGrid(
        np.array([0.0, 359.0]), np.array([30.0, 32.0]), {"u": np.array([[1.0, 2.0]] * 2)}
    )
    out = forcing.sample_lonlat_grid(grid, "u", np.array([-1.0, 179.5 - 360]), np.array([31, 31]))
    np.testing.assert_allclose(out, [2.0, 1.5])
    assert lon.min() > 119  # the Taihu grid itself stays in -180..180


def test_a_time_varying_field_of_another_period_is_refused(tmp_path):
    u = np.full((2, 2, 2), 0.1)
    field(tmp_path, u=u, v=0 * u, time_s=[1e7, 1e7 + 3600])
    with pytest.raises(ScenarioError, match=r"f.npz runs from 1e\+07 s .* outside the run"):
        build_case(scenario('[drift]\nfield = "f.npz"\n', tmp_path))


def test_speed_unit_applies_to_the_field(tmp_path):
    field(tmp_path, u=np.full((2, 2), 3.6))
    case = build_case(scenario('[drift]\nfield = "f.npz"\nspeed_unit = "km/h"\n', tmp_path))
    np.testing.assert_allclose(case.simulation._drift.ux, 1.0)


# -- growth rasters ------------------------------------------------------------------------

ASC = "ncols 2\nnrows 2\nxllcenter 119.5\nyllcenter 30.5\ncellsize 1.5\n"


def test_growth_raster_nodata_is_missing_and_noted(tmp_path):
    # 0.5 degree cells over Taihu (119.9-120.6 E, 30.9-31.55 N)
    (tmp_path / "g.asc").write_text(
        "ncols 4\nnrows 4\nxllcenter 119.5\nyllcenter 30.5\ncellsize 0.5\nNODATA_value -9999\n"
        "36 36 36 36\n36 -9999 -9999 36\n36 -9999 -9999 36\n36 36 36 36\n"
    )
    case = build_case(scenario('[growth]\nraster = "g.asc"\nunit = "m/h"\n', tmp_path))
    growth = case.simulation._growth
    # the cell 120-120.5 E, 31-31.5 N has no data at any corner: growth 0 there; around
    # it, the corners with data give their value (renormalised), not a blank
    water = ~case.domain.solid
    assert np.nanmax(growth) == pytest.approx(0.01)
    assert 0 < np.count_nonzero(growth[water] == 0) < np.count_nonzero(water)
    assert np.all((growth[water] == 0) | np.isclose(growth[water], 0.01))
    assert any(
        "g.asc: value has no data over" in n and "growth 0 is assumed" in n for n in case.notes
    )


def test_growth_raster_with_an_undeclared_fill_value_names_the_cell(tmp_path):
    (tmp_path / "g.asc").write_text(ASC + "36 -9999\n36 36\n")
    with pytest.raises(
        ScenarioError,
        match=r"g.asc: value\[1, 1\] = -9999 \(lon 121, lat 32\)"
        r".*growth of 2.77.* m/s, beyond any \(1 m/s\).*NODATA_value",
    ):
        build_case(scenario('[growth]\nraster = "g.asc"\nunit = "m/h"\n', tmp_path))


def test_growth_raster_with_no_data_at_all_is_refused(tmp_path):
    (tmp_path / "g.asc").write_text(ASC + "NODATA_value -9999\n-9999 -9999\n-9999 -9999\n")
    with pytest.raises(ScenarioError, match=r"g.asc: value has no data"):
        build_case(scenario('[growth]\nraster = "g.asc"\n', tmp_path))


def test_growth_raster_far_away_is_refused(tmp_path):
    (tmp_path / "g.asc").write_text(ASC.replace("119.5", "19.5") + "1 1\n1 1\n")
    with pytest.raises(ScenarioError, match=r"g.asc: the grid .* does not overlap the lake"):
        build_case(scenario('[growth]\nraster = "g.asc"\nunit = "m/h"\n', tmp_path))


# -- bounds on the work a run asks for ------------------------------------------------------


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (
            '[output]\nevery = "1e-6 s"\n',
            r"output.every = 1e-06 s over 1 h asks for 3.6e\+09 "
            r"output times; a run records at most 5000",
        ),
        ('[output]\nevery = "0.001 s"\n', r"output.every = 0.001 s .* at most 5000"),
        ("[output]\nframes = 100000\n", r"output.frames = 100000 is out of range.*<= 5000"),
        (
            '[solver]\nmax_dt = "1e-300 s"\n',
            r"solver.max_dt = 1e-300 s asks for about 3.6e\+303 "
            r"steps .*a run takes at most 1,000,000: give a longer max_dt",
        ),
    ],
)
def test_runaway_output_and_step_requests_are_refused(tmp_path, extra, match):
    with pytest.raises(ScenarioError, match=match):
        build_case(scenario(extra, tmp_path))


def test_a_duration_of_millennia_is_refused(tmp_path):
    s = scenario("", tmp_path, base=BASE.replace('"1 h"', '"1e12 s"'))
    with pytest.raises(
        ScenarioError,
        match=r"t.toml: duration = .* asks for about 2.78e\+08 "
        r"steps of 3.6e\+03 s .*shorten the duration",
    ):
        build_case(s)


def test_cli_frames_bound_names_the_option(tmp_path, capsys):
    assert main(["run", "--frames", "100000", "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("bloomfront: error: --frames 100000")
    assert not (tmp_path / "o").exists()


def test_cli_station_fill_value_is_one_line(tmp_path, capsys):
    station(tmp_path, "2021-05-30T08:00,3,90\n2021-05-30T09:00,-9999,90\n")
    (tmp_path / "s.toml").write_text(BASE + '[drift]\nstation = "wind.csv"\n')
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "o"), "--quiet"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "line 3: speed -9999 is not a wind speed" in err[0]
    assert not (tmp_path / "o").exists()


def test_terrain_off_with_a_dem_is_noted(tmp_path):
    (tmp_path / "dem.asc").write_text(ASC + "1 2\n3 4\n")
    case = build_case(scenario('dem = "dem.asc"\n', tmp_path))
    assert case.terrain is None
    assert any(
        "terrain.show = false: the DEM" in n and "not read or drawn" in n for n in case.notes
    )

"""Names and clocks: a built-in lake by its gazetteer name, the lake's own time zone."""

from __future__ import annotations

import csv
from datetime import UTC, datetime, timedelta, timezone
from types import SimpleNamespace

import pytest

import gis
from app.cli import build_parser, main, scenario_from_args
from app.scenario import DEFAULT_START
from app.scene import caption
from app.setup import build_case, local_start
from gis.gazetteer import LAKES, lake_name, time_zone


def case_from(argv):
    return build_case(scenario_from_args(build_parser().parse_args(argv)))


@pytest.mark.parametrize(
    ("lon", "lat", "name"),
    [
        (120.2, 31.2, "Lake Tai (Taihu)"),
        (6.5, 46.45, "Lake Geneva"),
        (-81.2, 42.2, "Lake Erie"),
        (-80.8, 26.95, "Lake Okeechobee"),
        (33.0, -1.0, "Lake Victoria"),
        (108.1, 53.5, "Lake Baikal"),
        # GSHHG joins Superior, Michigan and Huron: named after the one pointed at
        (-87.5, 47.7, "Lake Superior"),
        (-87.0, 44.0, "Lake Michigan"),
        (-82.4, 44.8, "Lake Huron"),
    ],
)
def test_built_in_lakes_are_named_by_the_gazetteer(lon, lat, name):
    outline = gis.lake_at(lon, lat)
    assert lake_name(outline.bounds, gis.geodesic_area(outline), (lon, lat)) == name


def test_the_gazetteer_names_only_a_lake_of_its_place_and_size():
    assert 40 <= len(LAKES) <= 80 and len({lake.name for lake in LAKES}) == len(LAKES)
    geneva = (6.1, 46.2, 6.95, 46.55)
    assert lake_name(geneva, 560e6) == "Lake Geneva"
    assert lake_name(geneva, 20e6) is None  # a small lake in Geneva's box is not Geneva
    assert lake_name((10.0, 10.0, 10.1, 10.1), 5e6) is None  # no lake of the gazetteer
    assert lake_name((float("nan"), 0.0, 1.0, 1.0), 1e6) is None
    assert lake_name(geneva, 0.0) is None
    # a box across the antimeridian (west > east) still holds its points
    assert lake_name((175.0, -39.5, -179.0, -38.0), 616e6) == "Lake Taupō"


def test_a_lake_at_run_is_titled_by_its_name_and_its_clock_is_elapsed(tmp_path):
    case = case_from(["run", "--lake-at", "6.5,46.45", "--cells", "40", "--duration", "1 h"])
    assert case.name == "Lake Geneva" and not case.dated
    assert case.start == DEFAULT_START and case.start.utcoffset() == timedelta(0)
    lines = caption(case, 5400.0, 1e6).splitlines()
    assert lines[:2] == ["Lake Geneva", "+1 h 30 min"]  # no invented date


def test_time_zone_of_a_place():
    assert str(time_zone(120.2, 31.2)) == "Asia/Shanghai"
    assert str(time_zone(6.5, 46.45)) in ("Europe/Zurich", "Europe/Paris")
    assert str(time_zone(-80.8, 26.95)) == "America/New_York"
    assert str(time_zone(-81.2 + 360.0, 42.2)) in ("America/Toronto", "America/New_York")
    assert time_zone(float("nan"), 0.0) is None and time_zone(0.0, 95.0) is None


def okeechobee(tmp_path, start):
    text = f'duration = "2 h"\n{start}[lake]\nlake_at = [-80.8, 26.95]\n[grid]\ncells = 40\n'
    (tmp_path / "s.toml").write_text(text)
    return tmp_path / "s.toml"


@pytest.mark.parametrize(
    ("start", "shown"),
    [
        ("start = 2021-07-01T12:00:00\n", "2021-07-01T12:00:00-04:00"),  # local wall time
        ("start = 2021-07-01T16:00:00Z\n", "2021-07-01T12:00:00-04:00"),  # the same instant
    ],
)
def test_a_start_is_shown_in_the_lakes_zone(tmp_path, start, shown):
    out = tmp_path / "out"
    argv = ["run", str(okeechobee(tmp_path, start)), "--out", str(out), "--frames", "3"]
    assert main([*argv, "--size", "64x48", "--quiet"]) == 0
    with (out / "area.csv").open() as handle:
        times = [row["time"] for row in csv.DictReader(handle)]
    assert times[0] == shown and times[-1] == shown.replace("T12", "T14")
    case = build_case(scenario_from_args(build_parser().parse_args(argv[:2])))
    assert caption(case, 3600.0, 0.0).splitlines()[1] == (
        "2021-07-01 13:00 EDT (UTC-04:00)   +1 h 00 min"
    )


def test_a_run_across_a_change_of_summer_time_keeps_the_instants():
    lake = SimpleNamespace(lake=SimpleNamespace(image=None, center=None, width=None))
    projection = gis.Projection(6.5, 46.45)
    start = local_start(lake, datetime(2021, 3, 27, 12, tzinfo=UTC), projection)
    assert start.isoformat() == "2021-03-27T13:00:00+01:00"
    later = start + timedelta(hours=24)  # summer time began in between: the instant is kept
    assert later.astimezone(UTC) == datetime(2021, 3, 28, 12, tzinfo=UTC)
    assert local_start(lake, DEFAULT_START, projection) is DEFAULT_START
    fixed = datetime(2021, 5, 30, 8, tzinfo=timezone(timedelta(hours=8)))
    assert local_start(lake, fixed, gis.Projection(120.2, 31.2)).tzname() == "CST"

"""Titles and options: a built-in lake by its place, never an id; --name and --camera."""

from __future__ import annotations

import json

import pytest

from app.cli import build_parser, main, scenario_from_args
from app.scene import caption
from app.setup import build_case, place_name


def case_from(argv):
    return build_case(scenario_from_args(build_parser().parse_args(argv)))


def test_place_name():
    assert place_name(6.5, 46.45, 538.1e6) == "lake at 6.50 E 46.45 N, 538 km\u00b2"
    assert place_name(-81.0, -26.9, 1.9e9) == "lake at 81.00 W 26.90 S, 1,900 km\u00b2"


def test_a_lake_at_is_titled_by_its_name_and_the_area_of_its_caption():
    case = case_from(["run", "--lake-at", "6.5,46.45", "--cells", "40", "--duration", "1 h"])
    km2 = case.lake_area_m2 / 1e6
    assert case.name == "Lake Geneva"  # the gazetteer's (tests/test_gazetteer.py)
    assert 450 < km2 < 620  # Lake Geneva: about 580 km^2
    # the caption's "% of the lake" divides by the same area
    text = caption(case, 0.0, 0.1 * case.lake_area_m2)
    assert case.name in text and "(10.0 % of the lake)" in text


@pytest.mark.parametrize("name", ["Lac Test", None])
def test_an_outline_file_is_titled_by_its_name_or_its_place(tmp_path, name):
    ring = [[6.0, 46.0], [6.1, 46.0], [6.1, 46.08], [6.0, 46.08], [6.0, 46.0]]
    feature = {
        "type": "Feature",
        "geometry": {"type": "Polygon", "coordinates": [ring]},
        "properties": {} if name is None else {"name": name},
    }
    path = tmp_path / "lake.geojson"
    path.write_text(json.dumps(feature))
    case = case_from(["run", "--lake", str(path), "--cells", "40", "--duration", "1 h"])
    assert case.name == (name or place_name(6.05, 46.04, case.lake_area_m2))


def test_name_and_camera_options():
    args = ["run", "--lake-at", "6.5,46.45", "--name", "Léman", "--camera", "top"]
    scenario = scenario_from_args(build_parser().parse_args(args))
    assert scenario.name == "Léman" and scenario.render.camera == "top"
    size = scenario_from_args(build_parser().parse_args(["run", "--size", "640x480"]))
    assert size.render.size == (640, 480) and size.render.camera == "oblique"


def test_a_bad_camera_is_a_command_line_mistake(capsys):
    assert main(["run", "--camera", "side"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("bloomfront: error:") and "--camera" in err[0]


@pytest.mark.parametrize("name", ["", "   "])
def test_a_blank_name_is_a_command_line_mistake(tmp_path, capsys, name):
    out = tmp_path / "out"
    assert main(["run", "--lake-at", "6.5,46.45", "--name", name, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("bloomfront: error: --name") and "blank" in err[0]
    assert not out.exists()


def test_a_clock_zone_is_its_name_and_its_offset_to_the_minute():
    from datetime import UTC, datetime, timedelta, timezone
    from zoneinfo import ZoneInfo

    from app.scene import _zone

    assert _zone(datetime(2021, 5, 30, 8)) == ""
    assert _zone(datetime(2021, 5, 30, tzinfo=UTC)) == " UTC"
    assert _zone(datetime(2021, 5, 30, 8, tzinfo=ZoneInfo("Asia/Shanghai"))) == " CST (UTC+08:00)"
    assert _zone(datetime(2021, 5, 30, tzinfo=ZoneInfo("Asia/Kathmandu"))) == " UTC+05:45"
    assert _zone(datetime(2021, 5, 30, tzinfo=timezone(-timedelta(hours=3.5)))) == " UTC-03:30"
    # Shanghai's local mean time before 1901 is 8:05:43 ahead: shown to the minute
    assert _zone(datetime(1890, 5, 30, tzinfo=ZoneInfo("Asia/Shanghai"))) == " LMT (UTC+08:06)"

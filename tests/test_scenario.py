from __future__ import annotations

import tomllib
from datetime import datetime
from pathlib import Path

import numpy as np
import pytest

from app.errors import ScenarioError
from app.scenario import (
    DEFAULT_TOML,
    OutputSpec,
    RenderSpec,
    default_scenario,
    load_scenario,
    parse_scenario,
    parse_size,
)

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

MINIMAL = """
duration = "12 h"
[lake]
lake_at = [120.2, 31.2]
[[seeds]]
lon = 120.2
lat = 31.45
radius = "2 km"
"""


def scenario(extra: str = "", base: str = MINIMAL):
    top = extra if not extra.lstrip().startswith("[") else ""
    rest = extra if not top else ""
    return parse_scenario(tomllib.loads(top + base + rest), source="test.toml")


def test_minimal_defaults():
    s = scenario()
    assert s.duration == 12 * 3600
    assert s.lake.lake_at == (120.2, 31.2)
    assert s.seeds[0].radius == 2000.0
    assert s.growth.speed == 0.0
    assert s.drift.kind == "none"
    assert s.grid.cells == 600  # AUTO_CELLS
    assert s.start is None
    np.testing.assert_allclose(s.output_times, np.linspace(0, 12 * 3600, 25))


def test_default_scenario_matches_example():
    s = default_scenario()
    assert s.duration == 2 * 86400
    assert len(s.seeds) == 3
    assert s.start == datetime.fromisoformat("2021-05-30T08:00:00+08:00")
    assert s.drift.kind == "wind"
    example = load_scenario(EXAMPLES / "taihu.toml")
    assert example.replace(source="built-in default") == s
    assert (EXAMPLES / "taihu.toml").read_text() == DEFAULT_TOML


def test_a_start_date_is_midnight():
    assert scenario("start = 2021-05-30\n").start == datetime(2021, 5, 30)


def test_units_are_converted():
    s = scenario('[growth]\nspeed = "-0.5 m/h"\n[drift]\nspeed = "1.8 km/h"\ntowards = 90\n')
    assert s.growth.speed == pytest.approx(-0.5 / 3600)
    assert s.drift.speed == pytest.approx(0.5)
    assert s.drift.kind == "constant"


def test_output_every_and_times():
    assert list(OutputSpec(every=5 * 3600.0).times_for(12 * 3600.0)) == [
        0,
        5 * 3600,
        10 * 3600,
        12 * 3600,
    ]
    s = scenario('[output]\ntimes = ["6 h", "1 h"]\n')
    assert list(s.output_times) == [0, 3600, 6 * 3600, 12 * 3600]


def test_output_times_after_the_duration():
    with pytest.raises(
        ScenarioError, match=r"output.times has 1 day, after the duration \(12 h\)"
    ):
        scenario('[output]\ntimes = ["6 h", "1 day"]\n')


def test_relative_paths_resolve_against_the_scenario_folder(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(MINIMAL + '[drift]\nstation = "wind.csv"\n')
    s = load_scenario(path)
    assert s.drift.station == tmp_path / "wind.csv"
    assert s.source == str(path)


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        ("durration = 3\n", r"test.toml: unknown key 'durration'; did you mean 'duration'\?"),
        ("[grid]\ncell = 100\n", r"\[grid\]: unknown key 'cell'; did you mean 'cells'\?"),
        ("[drift]\nwind_form = 90\n", r"unknown key 'wind_form'; did you mean 'wind_from'\?"),
        ("[growth]\nsped = 1\n", r"unknown key 'sped'; did you mean 'speed'\?"),
        ("[render]\nzzz = 1\n", r"unknown key 'zzz'; valid keys are"),
        ('[growth]\nspeed = "2 furlongs/h"\n', r"growth\.speed = '2 furlongs/h'.*unknown"),
        ("[grid]\ncells = 3\n", r"grid\.cells = 3 is out of range \(must be >= 16"),
        ("[grid]\ncells = 1.5\n", r"grid\.cells = 1.5 is not a whole number"),
        ("[drift]\nspeed = '1 m/s'\n", r"speed and towards go together"),
        (
            "[drift]\nspeed = '1 m/s'\ntowards = 0\nfield = 'c.nc'\n",
            r"gives speed and field; give only one of speed, field",
        ),
        (
            "[drift]\nwind_speed = 1\nwind_from = 0\nstation = 'w.csv'\n",
            r"give only one of wind_speed, station, wind_field",
        ),
        ("[drift]\nwind_u = 'U10'\n", r"wind_u names a variable of wind_field; give wind_field"),
        ("[drift]\nwind_deflection = 120\n", r"drift\.wind_deflection = 120 is out of range"),
        ("[drift]\nwind_factor = 3\n", r"drift\.wind_factor = 3 is out of range"),
        ("[render]\nsize = '640by480'\n", r"render\.size = '640by480' is not a frame size"),
        ("[render]\ncamera = 'side'\n", r"render\.camera = 'side'"),
        ("[render]\nbloom_color = 'green'\n", r"render\.bloom_color = 'green' is not a colour"),
        ("[output]\nmovie = 'out.avi'\n", r"must end in \.mp4 or \.gif"),
        ("start = 'yesterday'\n", r"start = 'yesterday' is not a date and time"),
        ("start = 08:00:00\n", r"start = 08:00:00 is not a date and time"),
        ("[output]\ntimes = 5\n", r"^test\.toml: output\.times = 5 is not a list"),
        (
            '[output]\ntimes = ["-1 h"]\n',
            r"output\.times = -3600 s is out of range \(must be >= 0",
        ),
        ('[output]\ntimes = ["soon"]\n', r"output\.times = 'soon' is not a time"),
        ("grid = 5\n", r"\[grid\] must be a table"),
    ],
)
def test_bad_values(extra, match):
    with pytest.raises(ScenarioError, match=match):
        scenario(extra)


def test_bad_seed_entries():
    with pytest.raises(ScenarioError, match=r"seeds\.radius = -1 m is out of range"):
        scenario("[[seeds]]\nlon = 120\nlat = 31\nradius = '-1 m'\n")
    with pytest.raises(ScenarioError, match=r"needs lon and lat"):
        scenario("[[seeds]]\nlon = 120\n")


def test_required_parts():
    with pytest.raises(ScenarioError, match=r"no \[lake\]"):
        parse_scenario({"duration": "1 h"}, source="x.toml")
    with pytest.raises(ScenarioError, match=r"no duration"):
        parse_scenario({"lake": {"lake_at": [1, 2]}}, source="x.toml")
    assert parse_scenario({"duration": "1 h", "lake": {"lake_at": [1, 2]}}).seeds == ()
    with pytest.raises(ScenarioError, match=r"\[lake\] needs one of file, lake_at, image"):
        parse_scenario({"duration": "1 h", "lake": {}}, source="x.toml")
    with pytest.raises(ScenarioError, match=r"duration = 'soon' is not a time"):
        parse_scenario({"duration": "soon", "lake": {"lake_at": [1, 2]}}, source="x.toml")


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ScenarioError, match=r"scenario file '.*nope.toml' not found"):
        load_scenario(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("duration = \n")
    with pytest.raises(ScenarioError, match=r"bad.toml: not valid TOML"):
        load_scenario(bad)
    with pytest.raises(ScenarioError, match=r"cannot read scenario file"):
        load_scenario(tmp_path)


def test_sizes_and_render_options():
    assert parse_size("640x480") == (640, 480)
    assert parse_size([320, 240]) == (320, 240)
    with pytest.raises(ScenarioError):
        parse_size("4x4")
    opts = RenderSpec(size="320x240", bloom_color="#ff0000", camera="top")
    assert opts.size == (320, 240)
    assert opts.bloom_color == (1.0, 0.0, 0.0)
    assert opts.camera == "top"
    assert opts.bloom_opacity == 0.85 and opts.front_color == (0.95, 0.85, 0.1)  # defaults


def test_seed_map_min_patch_is_a_length_with_a_default():
    base = 'duration = "1 h"\n[lake]\nlake_at = [120.2, 31.2]\n[seed_map]\nfile = "b.png"\n'

    def load(extra=""):
        return parse_scenario(tomllib.loads(base + extra), source="t.toml")

    assert load().seed_map.min_patch == 500.0
    assert load('min_patch = "0.25 km"\n').seed_map.min_patch == 250.0
    assert load('min_patch = "0 m"\n').seed_map.min_patch == 0.0
    with pytest.raises(ScenarioError, match=r"seed_map\.min_patch = -10 m is out of range"):
        load('min_patch = "-10 m"\n')
    with pytest.raises(
        ScenarioError, match=r"seed_map\.min_patch = '5 s': unknown length unit 's'"
    ):
        load('min_patch = "5 s"\n')
    with pytest.raises(ScenarioError, match=r"unknown key 'min_patches'; did you mean"):
        load('min_patches = "5 m"\n')


def test_solver_walls_picks_the_wall_model():
    base = 'duration = "1 h"\n[lake]\nlake_at = [120.2, 31.2]\n'

    def load(extra=""):
        return parse_scenario(tomllib.loads(base + extra), source="t.toml")

    assert "walls" not in load().solver.kwargs()  # the solver's default: congestion
    assert load('[solver]\nwalls = "paper"\n').solver.kwargs() == {"walls": "paper"}
    with pytest.raises(ScenarioError, match=r'solver\.walls = .sticky.; use "congestion"'):
        load('[solver]\nwalls = "sticky"\n')


@pytest.mark.parametrize(
    ("extra", "section", "key", "expected"),
    [
        ('[growth]\nspeed = 2\nunit = "m/h"\n', "growth", "speed", 2 / 3600),
        ('[growth]\nspeed = "2"\nunit = "km/day"\n', "growth", "speed", 2000 / 86400),
        ('[drift]\nspeed = 2\ntowards = 90\nspeed_unit = "km/h"\n', "drift", "speed", 2 / 3.6),
        (
            '[drift]\nwind_speed = 10\nwind_from = 0\nspeed_unit = "knots"\n',
            "drift",
            "wind_speed",
            10 * 1852 / 3600,
        ),
    ],
)
def test_a_unit_key_applies_to_the_bare_numbers_beside_it(extra, section, key, expected):
    s = scenario(extra)
    assert getattr(getattr(s, section), key) == pytest.approx(expected)


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (
            '[growth]\nspeed = "2 m/h"\nunit = "m/h"\n',
            r"growth.unit = 'm/h' applies to nothing here \(it is the unit of speed written as a "
            r"bare number, and of the raster file's values\); drop it",
        ),
        (
            '[drift]\nwind_speed = "3 m/s"\nwind_from = 0\nspeed_unit = "knots"\n',
            r"drift.speed_unit = 'knots' applies to nothing here .*station or field",
        ),
        (
            '[growth]\nspeed = 2\nunit = "furlongs/h"\n',
            r"growth.unit = 'furlongs/h' is not a speed",
        ),
        ('[growth]\nspeed = 5000\nunit = "m/h"\n', r"growth.speed = 1.38889 m/s is out of range"),
        ('[drift]\nspeed = "1e6 m/s"\ntowards = 0\n', r"drift.speed = 1e\+06 m/s is out of range"),
        (
            "[drift]\nwind_speed = 80\nwind_from = 0\n",
            r"drift.wind_speed = 80 m/s is out of range",
        ),
    ],
)
def test_unit_keys_and_physical_limits(extra, match):
    with pytest.raises(ScenarioError, match=match):
        scenario(extra)


def test_a_utf8_bom_is_accepted(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + MINIMAL.encode())
    assert load_scenario(path).duration == 12 * 3600


def test_a_latin1_file_says_save_it_as_utf8(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(('name = "Lac Léman"\n' + MINIMAL).encode("latin-1"))
    with pytest.raises(
        ScenarioError,
        match=r"latin1.toml, line 1: the file is not UTF-8 "
        r"\(byte 0xe9\); save it as UTF-8",
    ):
        load_scenario(path)


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (
            "[seed_map]\nfile = 'm.png'\nthreshold = nan\n",
            r"seed_map.threshold = nan is not a "
            r"number here",
        ),
        (
            "[lake]\nimage = 'l.png'\nwidth = '5 km'\ncenter = [nan, 31.0]\n",
            r"lake.center = nan is not a number here",
        ),
        ("[lake]\nlake_at = [nan, 31.0]\n", r"lake.lake_at = nan is not a number here"),
        ("[output]\ntimes = [nan]\n", r"output.times = nan is not a number here"),
    ],
)
def test_nan_is_reported_as_nan(extra, match):
    base = (
        MINIMAL.replace("[lake]\nlake_at = [120.2, 31.2]\n", "") if "[lake]" in extra else MINIMAL
    )
    with pytest.raises(ScenarioError, match=match):
        scenario(extra, base=base)


def test_nan_duration_is_reported_as_nan():
    with pytest.raises(ScenarioError, match=r"duration = nan is not a number here"):
        scenario(base=MINIMAL.replace('"12 h"', "nan"))


def test_output_every_is_bounded_before_any_allocation():
    with pytest.raises(
        ScenarioError,
        match=r"output.every = 1e-06 s over 12 h asks for 4.32e\+10 "
        r"output times; a run records at most 5000",
    ):
        scenario('[output]\nevery = "1e-6 s"\n')
    with pytest.raises(ScenarioError, match=r"at most 5000"):
        OutputSpec(every=1e-6).times_for(86400.0)

"""bloomfront calibrate: fit growth and drift to an observed map (a twin experiment)."""

from __future__ import annotations

import json
import tomllib
from datetime import timedelta

import pytest

from app import export
from app.cli import main
from app.errors import AppError
from app.outputs.calibrate import scenario_text_with
from app.scenario import load_scenario
from app.setup import build_case

LAKE = {
    "type": "Polygon",
    "coordinates": [[[120.0, 31.0], [120.1, 31.0], [120.1, 31.06], [120.0, 31.06], [120.0, 31.0]]],
}
TRUE_GROWTH = 300.0  # m/h
TRUE_FACTOR = 0.03


def scenario_text(growth: float, factor: float) -> str:
    return f"""# a tiny rectangular lake; a patch grows and a west wind pushes it east
name = "twin"
start = 2021-05-30T08:00:00+08:00
duration = "3 h"

[lake]
file = "lake.geojson"

[grid]
cells = 50

[[seeds]]
lon = 120.035
lat = 31.03
radius = "1 km"

[growth]
speed = "{growth} m/h"   # the edge's normal speed

[drift]
wind_speed = "5 m/s"
wind_from = 270
wind_factor = {factor}

[terrain]
show = false
"""


@pytest.fixture(scope="module")
def twin(tmp_path_factory):
    """A truth run's state at 3 h as a GeoJSON map, and a scenario with wrong values."""
    root = tmp_path_factory.mktemp("twin")
    scen = root / "scenarios"
    scen.mkdir()
    (scen / "lake.geojson").write_text(json.dumps(LAKE), encoding="utf-8")
    (scen / "truth.toml").write_text(scenario_text(TRUE_GROWTH, TRUE_FACTOR), encoding="utf-8")
    case = build_case(load_scenario(scen / "truth.toml"))
    case.simulation.advance(3 * 3600.0)
    domain = case.domain
    polygons = export.covered_polygons(
        case.simulation.phi, domain.solid, domain.spacing, domain.origin
    )
    feature = export.front_feature(
        polygons, case.projection.inverse, 3 * 3600.0, when=case.start + timedelta(hours=3)
    )
    observed = root / "observed.geojson"
    export.write_geojson(observed, [feature])
    guess = scen / "guess.toml"
    guess.write_text(scenario_text(200.0, 0.02), encoding="utf-8")
    return root, guess, observed


def test_twin_experiment_recovers_growth_and_wind_factor(twin, capsys):
    root, guess, observed = twin
    out = root / "out"
    argv = [
        "calibrate",
        str(guess),
        "--observed",
        str(observed),
        "--time",
        "2021-05-30T11:00:00+08:00",
        "--fit",
        "growth.speed,drift.wind_factor",
        "--cells",
        "40",
        "--evaluations",
        "30",
        "--min-patch",
        "0 m",
        "--out",
        str(out),
    ]
    assert main(argv) == 0, capsys.readouterr().err
    printed = capsys.readouterr().out
    assert "corners of the ranges" in printed and "best growth.speed" in printed
    doc = json.loads((out / "calibration.json").read_text(encoding="utf-8"))
    assert doc["fit"] == ["growth.speed", "drift.wind_factor"]
    assert doc["best"]["growth.speed"] * 3600 == pytest.approx(TRUE_GROWTH, rel=0.1)
    assert doc["best"]["drift.wind_factor"] == pytest.approx(TRUE_FACTOR, rel=0.1)
    # the default ranges: half to twice the scenario's values
    assert doc["ranges"]["growth.speed"] == pytest.approx([100 / 3600, 400 / 3600])
    assert doc["ranges"]["drift.wind_factor"] == pytest.approx([0.01, 0.04])
    assert len(doc["corners"]) == 4 and len(doc["runs"]) <= 30
    assert max(c["score"] for c in doc["corners"]) < doc["search"]["score"]
    assert doc["search"]["shape"][1] < doc["confirmed"]["shape"][1]  # 40 cells, then 50
    assert doc["confirmed"]["skill"]["iou"] > 0.95
    # the best scenario: the file's own text with the fitted values, its lake still found
    best = out / "guess_calibrated.toml"
    text = best.read_text(encoding="utf-8")
    assert "# a tiny rectangular lake" in text and 'was "200.0 m/h"' in text
    fitted = load_scenario(best)
    assert fitted.growth.speed * 3600 == pytest.approx(TRUE_GROWTH, rel=0.1)
    assert fitted.drift.wind_factor == pytest.approx(TRUE_FACTOR, rel=0.1)
    assert fitted.lake.file.resolve() == (guess.parent / "lake.geojson").resolve()
    assert doc["best"]["growth.speed"] == pytest.approx(fitted.growth.speed, rel=1e-5)


def test_minimising_the_displacement_also_recovers_them(twin, tmp_path, capsys):
    _, guess, observed = twin
    argv = [
        "calibrate",
        str(guess),
        "--observed",
        str(observed),  # the map's own time
        "--fit",
        "drift.wind_factor,growth.speed",
        "--metric",
        "displacement",
        "--range",
        "drift.wind_factor=0.02:0.04",
        "--range",
        "growth.speed=6 km/day:9 km/day",
        "--cells",
        "40",
        "--evaluations",
        "30",
        "--min-patch",
        "0 m",
        "--quiet",
        "--out",
        str(tmp_path),
    ]
    assert main(argv) == 0, capsys.readouterr().err
    doc = json.loads((tmp_path / "calibration.json").read_text(encoding="utf-8"))
    assert doc["metric"] == "displacement" and doc["time"] == "2021-05-30T11:00:00+08:00"
    assert doc["ranges"]["growth.speed"] == pytest.approx([6000 / 86400, 9000 / 86400])
    assert doc["best"]["growth.speed"] * 3600 == pytest.approx(TRUE_GROWTH, rel=0.1)
    assert doc["best"]["drift.wind_factor"] == pytest.approx(TRUE_FACTOR, rel=0.1)
    assert doc["confirmed"]["score"] < 0.05  # km


def assert_one_line_error(capsys, rc, code, *patterns):
    _, err = capsys.readouterr()
    assert rc == code
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("bloomfront: error: ") and "Traceback" not in err
    for pattern in patterns:
        assert pattern in lines[0], lines[0]


def test_bad_input_is_one_line_and_writes_nothing(twin, tmp_path, capsys):
    root, guess, observed = twin
    out = tmp_path / "out"
    base = ["calibrate", str(guess), "--observed", str(observed), "--out", str(out)]
    still = guess.parent / "constant.toml"
    still.write_text(
        scenario_text(200.0, 0.02).replace(
            'wind_speed = "5 m/s"\nwind_from = 270', 'speed = "1 km/h"\ntowards = 90'
        ),
        encoding="utf-8",
    )
    cases = [
        (["--fit", "growth.sped"], "did you mean 'growth.speed'"),
        (["--fit", "lake.file"], "not a parameter calibrate fits"),
        (["--fit", "growth.speed,growth.speed"], "twice"),
        (["--fit", "growth.speed", "--range", "growth.speed=1 m/h"], "KEY=LO:HI"),
        (["--fit", "growth.speed", "--range", "drift.wind_factor=0.1:0.2"], "not one of --fit"),
        (["--fit", "drift.wind_factor", "--range", "drift.wind_factor=0.1:2"], "out of range"),
        (["--fit", "drift.wind_factor", "--range", "drift.wind_factor=0.05:0.01"], "less than"),
        (["--fit", "growth.speed", "--range", "growth.speed=1 m/h:2 parsecs"], "unit"),
        (["--fit", "growth.speed", "--time", "2021-05-30T07:00:00+08:00"], "not after"),
        (["--fit", "growth.speed", "--evaluations", "3"], "too few"),
        (["--fit", "growth.speed", "--cells", "8"], "--cells 8"),
    ]
    for extra, message in cases:
        assert_one_line_error(capsys, main(base + extra), 1, message)
    no_wind = ["calibrate", str(still), "--observed", str(observed), "--out", str(out)]
    assert_one_line_error(
        capsys, main([*no_wind, "--fit", "drift.wind_factor"]), 1, "no drift.wind_factor to fit"
    )
    zero = guess.parent / "zero.toml"
    zero.write_text(scenario_text(0.0, 0.02), encoding="utf-8")
    zero_run = ["calibrate", str(zero), "--observed", str(observed), "--out", str(out)]
    assert_one_line_error(
        capsys, main([*zero_run, "--fit", "growth.speed"]), 1, "--range growth.speed=LO:HI"
    )
    assert_one_line_error(
        capsys, main([*base, "--fit", "growth.speed", "--metric", "area"]), 2, "--metric"
    )
    assert_one_line_error(
        capsys, main(["calibrate", str(guess), "--fit", "growth.speed"]), 2, "--observed"
    )
    empty_out = [*base[:-1], "", "--fit", "growth.speed"]  # an unset shell variable
    assert_one_line_error(capsys, main(empty_out), 2, "is empty")
    assert not out.exists()


def test_the_best_scenario_text_keeps_the_file_and_sets_the_keys(tmp_path):
    text = scenario_text(200.0, 0.02).replace("wind_factor = 0.02\n", "")
    folder = tmp_path / "scenarios"
    out = tmp_path / "out"
    new = scenario_text_with(
        text,
        {"growth.speed": 250 / 3600, "drift.wind_factor": 0.025},
        source="guess.toml",
        base=folder,
        out_dir=out,
    )
    data = tomllib.loads(new)
    assert data["growth"]["speed"] == "250 m/h"  # in the unit it was written in
    assert data["drift"]["wind_factor"] == pytest.approx(0.025)  # added to its table
    assert data["lake"]["file"] == "../scenarios/lake.geojson"
    assert data["drift"]["wind_from"] == 270 and data["name"] == "twin"
    assert new.count("[drift]") == 1
    # a section the file lacks is added at the end
    bare = 'duration = "1 h"\n[lake]\nlake_at = [120.2, 31.2]\n'
    added = scenario_text_with(
        bare, {"growth.speed": 0.001}, source="bare.toml", base=folder, out_dir=folder
    )
    assert tomllib.loads(added)["growth"] == {"speed": pytest.approx(0.001)}
    # an inline table is not edited: said, not written wrong
    inline = 'duration = "1 h"\ngrowth = {speed = "1 m/h"}\n[lake]\nlake_at = [120.2, 31.2]\n'
    with pytest.raises(AppError, match="set it to"):
        scenario_text_with(
            inline, {"growth.speed": 0.001}, source="inline.toml", base=folder, out_dir=folder
        )

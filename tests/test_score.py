"""bloomfront score: a run against an observed bloom map, beside persistence."""

from __future__ import annotations

import json

import numpy as np
import pytest

from app.cli import main
from app.outputs.score import RunFolder, read_run
from app.run import run_case
from app.scenario import load_scenario
from app.setup import build_case

START = "2021-05-30T08:00:00+08:00"
#: A rectangular lake of about 9.5 km x 6.7 km.
LAKE = {
    "type": "Polygon",
    "coordinates": [[[120.0, 31.0], [120.1, 31.0], [120.1, 31.06], [120.0, 31.06], [120.0, 31.0]]],
}


def scenario_text(
    *, growth="0 m/h", drift="", radius="1 km", output='every = "1 h"', duration="2 h"
) -> str:
    return f"""
name = "test lake"
start = {START}
duration = "{duration}"
[lake]
file = "lake.geojson"
[grid]
cells = 50
[[seeds]]
lon = 120.04
lat = 31.03
radius = "{radius}"
[growth]
speed = "{growth}"
[drift]
{drift}
[output]
{output}
[terrain]
show = false
"""


def make_run(folder, text: str):
    """Run the scenario ``text`` (on the test lake) into ``folder / "run"``."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "lake.geojson").write_text(json.dumps(LAKE), encoding="utf-8")
    (folder / "case.toml").write_text(text, encoding="utf-8")
    case = build_case(load_scenario(folder / "case.toml"))
    out = folder / "run"
    run_case(case, out, frames=False, quiet=True)
    return out


def write_feature(path, feature) -> None:
    path.write_text(
        json.dumps({"type": "FeatureCollection", "features": [feature]}), encoding="utf-8"
    )


def write_disc(path, run: RunFolder, x: float, y: float, radius: float) -> None:
    """Write a disc (metres on the run's grid) as a GeoJSON polygon in lon/lat."""
    angle = np.linspace(0.0, 2 * np.pi, 721)
    lon, lat = run.projection.inverse(x + radius * np.cos(angle), y + radius * np.sin(angle))
    ring = np.column_stack([lon, lat])
    ring[-1] = ring[0]
    write_feature(
        path,
        {
            "type": "Feature",
            "properties": {},
            "geometry": {"type": "Polygon", "coordinates": [ring.tolist()]},
        },
    )


def assert_one_line_error(capsys, rc, *patterns):
    out, err = capsys.readouterr()
    assert rc == 1
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("bloomfront: error: ") and "Traceback" not in err
    for pattern in patterns:
        assert pattern in lines[0], lines[0]


@pytest.fixture(scope="module")
def drifting(tmp_path_factory):
    """A growing patch drifting east at 1 km/h, outputs every hour for two hours."""
    folder = tmp_path_factory.mktemp("drifting")
    out = make_run(folder, scenario_text(growth="200 m/h", drift='speed = "1 km/h"\ntowards = 90'))
    fronts = json.loads((out / "fronts.geojson").read_text(encoding="utf-8"))["features"]
    observed = folder / "observed_1h.geojson"
    write_feature(observed, fronts[1])  # the run's own state at 1 h, with its time
    return out, observed


def test_run_scored_against_its_own_state(drifting, capsys):
    out, observed = drifting
    assert main(["score", str(out), str(observed), "--min-patch", "0 m"]) == 0
    printed = capsys.readouterr().out
    assert "IoU (FMS)" in printed and "persistence" in printed and "score.json" in printed
    doc = json.loads((out / "score.json").read_text(encoding="utf-8"))
    assert doc["time"] == "2021-05-30T09:00:00+08:00" and doc["time_s"] == pytest.approx(3600)
    cell_km = read_run(out).spacing[0] / 1e3
    run = doc["run_scores"]
    # the map is the run's own front, read back through a GeoJSON onto the grid
    assert run["iou"] == pytest.approx(1.0, abs=0.03)
    assert run["pod"] == pytest.approx(1.0, abs=0.02)
    assert run["far"] == pytest.approx(0.0, abs=0.02)
    assert run["bias"] == pytest.approx(1.0, abs=0.02)
    assert run["displacement_mean_km"] < 0.1 * cell_km
    assert run["displacement_p90_km"] < 0.2 * cell_km
    assert doc["observed_area_km2"] == pytest.approx(run["area_km2"], rel=0.02)


def test_persistence_is_worse_than_the_run_for_a_drifting_patch(drifting):
    out, observed = drifting
    assert main(["score", str(out), str(observed)]) == 0  # the default cleaning
    doc = json.loads((out / "score.json").read_text(encoding="utf-8"))
    run, held = doc["run_scores"], doc["persistence_scores"]
    assert held["iou"] < 0.5 < 0.9 < run["iou"]
    assert held["pod"] < run["pod"] and held["far"] > run["far"]
    # in an hour the patch drifted 1 km east and grew 200 m: its old front is that far off
    assert 0.5 < held["displacement_mean_km"] < 1.2
    assert held["displacement_mean_km"] > 10 * run["displacement_mean_km"]
    assert held["area_km2"] < run["area_km2"]


@pytest.fixture(scope="module")
def still(tmp_path_factory):
    """A disc of 1 km radius that neither grows nor drifts."""
    folder = tmp_path_factory.mktemp("still")
    out = make_run(folder, scenario_text(duration="1 h"))
    return folder, out


@pytest.mark.parametrize("shift", [400.0, 1500.0])
def test_a_front_shifted_by_a_known_distance(still, shift, capsys):
    folder, out = still
    run = read_run(out)
    x, y = run.projection.forward(120.04, 31.03)
    observed = folder / f"disc_{shift:.0f}.geojson"
    write_disc(observed, run, float(x), float(y), 1000.0 + shift)  # every point `shift` out
    rc = main(["score", str(out), str(observed), "--time", "2021-05-30T08:30:00+08:00"])
    assert rc == 0, capsys.readouterr().err
    doc = json.loads((out / "score.json").read_text(encoding="utf-8"))
    half_cell_km = 0.5 * run.spacing[0] / 1e3
    scores = doc["run_scores"]
    assert scores["displacement_mean_km"] == pytest.approx(shift / 1e3, abs=half_cell_km)
    assert scores["displacement_p90_km"] == pytest.approx(shift / 1e3, abs=half_cell_km)
    ratio = (1000.0 / (1000.0 + shift)) ** 2
    assert scores["iou"] == pytest.approx(ratio, abs=0.03)
    assert scores["pod"] == pytest.approx(ratio, abs=0.03)
    assert scores["bias"] == pytest.approx(ratio, abs=0.03)
    assert scores["far"] == pytest.approx(0.0, abs=0.01)
    assert doc["persistence_scores"] == scores  # nothing moved


def test_the_state_is_interpolated_between_output_times(tmp_path):
    # output times 0 and 2 h only; a circle grows 300 m/h: at 1 h its radius is 1.3 km,
    # which neither output holds, and phi linear in time between them gives exactly
    out = make_run(tmp_path, scenario_text(growth="300 m/h", output="frames = 2"))
    run = read_run(out)
    assert list(run.times_s) == [0.0, 7200.0]
    x, y = run.projection.forward(120.04, 31.03)
    observed = tmp_path / "disc.geojson"
    write_disc(observed, run, float(x), float(y), 1300.0)
    assert main(["score", str(out), str(observed), "--time", "2021-05-30T09:00:00"]) == 0
    doc = json.loads((out / "score.json").read_text(encoding="utf-8"))
    assert doc["time"] == "2021-05-30T09:00:00+08:00"  # a time without zone: the run's
    cell_km = run.spacing[0] / 1e3
    assert doc["run_scores"]["displacement_mean_km"] < 0.25 * cell_km
    assert doc["run_scores"]["iou"] > 0.95
    assert doc["persistence_scores"]["displacement_mean_km"] == pytest.approx(
        0.3, abs=0.5 * cell_km
    )
    phi = run.phi_at(3600.0)
    np.testing.assert_allclose(phi, 0.5 * (run.phi(0) + run.phi(1)))


def test_bad_input_is_one_line_and_writes_nothing(drifting, tmp_path, capsys):
    out, observed = drifting
    (out / "score.json").unlink(missing_ok=True)
    cases = [
        (["--time", "2021-05-31T08:00:00+08:00"], "outside the run"),
        (["--time", "yesterday"], "not an ISO 8601"),
        (["--min-patch", "-5 m"], "--min-patch"),
    ]
    for extra, message in cases:
        assert_one_line_error(capsys, main(["score", str(out), str(observed), *extra]), message)
    fronts = out / "fronts.geojson"  # three times in one map
    assert_one_line_error(capsys, main(["score", str(out), str(fronts)]), "different times")
    timeless = tmp_path / "timeless.geojson"
    write_disc(timeless, read_run(out), 0.0, 0.0, 1000.0)
    assert_one_line_error(capsys, main(["score", str(out), str(timeless)]), "--time")
    far_away = tmp_path / "far.geojson"
    far = {"type": "Polygon", "coordinates": [[[10, 50], [10.1, 50], [10.1, 50.1], [10, 50]]]}
    far_away.write_text(json.dumps(far), encoding="utf-8")
    assert_one_line_error(
        capsys, main(["score", str(out), str(far_away), "--time", START]), "covers no water"
    )
    missing = tmp_path / "missing.geojson"
    assert_one_line_error(
        capsys, main(["score", str(out), str(missing), "--time", START]), "not found"
    )
    assert not (out / "score.json").exists()
    empty = tmp_path / "empty"
    empty.mkdir()
    assert_one_line_error(capsys, main(["score", str(empty), str(observed)]), "no run.json")
    (empty / "run.json").write_text('{"format": "something else"}', encoding="utf-8")
    assert_one_line_error(capsys, main(["score", str(empty), str(observed)]), "not a bloomfront")
    assert sorted(p.name for p in empty.iterdir()) == ["run.json"]
    # an unset shell variable is refused, not read as the current folder
    assert main(["score", "", str(observed)]) == 2
    assert "RUN_DIR: '' is empty" in capsys.readouterr().err


def test_a_missing_phi_file_is_named(drifting, tmp_path, capsys):
    out, observed = drifting
    doc = json.loads((out / "run.json").read_text(encoding="utf-8"))
    doc["phi"][0] = "phi/gone.vti"
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "run.json").write_text(json.dumps(doc), encoding="utf-8")
    assert_one_line_error(capsys, main(["score", str(broken), str(observed)]), "gone.vti")


def test_a_rerun_into_a_scored_folder_removes_the_stale_score(tmp_path, capsys):
    out = make_run(tmp_path, scenario_text(growth="200 m/h"))
    fronts = json.loads((out / "fronts.geojson").read_text(encoding="utf-8"))["features"]
    write_feature(tmp_path / "observed.geojson", fronts[1])
    assert main(["score", str(out), str(tmp_path / "observed.geojson")]) == 0
    assert (out / "score.json").is_file()
    (out / "notes.txt").write_text("mine")
    run_case(build_case(load_scenario(tmp_path / "case.toml")), out, frames=False, quiet=True)
    # the score was of the earlier run: gone with it; the user's own file stays
    assert not (out / "score.json").exists() and (out / "notes.txt").read_text() == "mine"

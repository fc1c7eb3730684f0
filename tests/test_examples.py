"""Every example scenario runs (on a small grid), and the example scripts still work."""

from __future__ import annotations

import csv
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from app.cli import main
from app.scenario import load_scenario

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SCENARIOS = sorted(EXAMPLES.glob("*.toml"))
SHARED = "../../shared/data/"
SMALL = ["--cells", "80", "--frames", "3", "--size", "160x120", "--quiet"]


def areas(out: Path) -> np.ndarray:
    with (out / "area.csv").open() as handle:
        return np.array([float(row["area_m2"]) for row in csv.DictReader(handle)])


def fronts(out: Path) -> list[dict]:
    return json.loads((out / "fronts.geojson").read_text())["features"]


def centroid(feature: dict) -> np.ndarray:
    """Centre (lon, lat) of a feature's largest polygon (its exterior ring)."""
    geometry = feature["geometry"]
    parts = geometry["coordinates"]
    parts = parts if geometry["type"] == "MultiPolygon" else [parts]
    best = (0.0, None)
    for ring in (np.array(part[0]) for part in parts):
        x, y = ring[:, 0], ring[:, 1]
        cross = x[:-1] * y[1:] - x[1:] * y[:-1]
        area = 0.5 * cross.sum()
        centre = np.array([((x[:-1] + x[1:]) * cross).sum(), ((y[:-1] + y[1:]) * cross).sum()])
        best = max(best, (area, centre / (6 * area)), key=lambda b: b[0])
    return best[1]


def test_there_are_examples():
    names = {p.stem for p in SCENARIOS}
    assert {"taihu", "taihu_dieoff", "taihu_wind_station", "taihu_gridded"} <= names


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_example_runs(path, tmp_path, request):
    text = path.read_text()
    if SHARED in text:  # real data from ../shared/data (BLOOMFRONT_SHARED_DATA moves it)
        shared = request.getfixturevalue("shared_data")
        copy = tmp_path / path.name
        copy.write_text(text.replace(SHARED, f"{shared.as_posix()}/"))
        path = copy
    scenario = load_scenario(path)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), *SMALL]) == 0
    a = areas(out)
    assert len(a) == 3 and np.all(a > 0)
    assert len(list((out / "frames").glob("frame_*.png"))) == 3
    if scenario.growth.raster is None and scenario.growth.speed < 0:
        assert np.all(np.diff(a) < 0)  # die-off
    if scenario.drift.kind == "constant":  # the largest patch moves along the drift
        first, last = (centroid(f) for f in fronts(out)[:: len(a) - 1])
        east, north = (
            np.sin(np.radians(scenario.drift.towards)),
            np.cos(np.radians(scenario.drift.towards)),
        )
        moved = (last - first) * (np.cos(np.radians(first[1])), 1.0) * 111.2e3  # metres
        along, across = float(moved @ (east, north)), abs(float(moved @ (north, -east)))
        drifted = scenario.drift.speed * scenario.duration
        assert along == pytest.approx(drifted, rel=0.15) and across < 0.1 * drifted
    if scenario.output.movie is not None:
        assert (out / scenario.output.movie).stat().st_size > 0
    if scenario.points:  # one row per watch point, each with its name
        with (out / "points.csv").open() as handle:
            rows = list(csv.DictReader(handle))
        assert [r["name"] for r in rows] == [p.name for p in scenario.points]


def test_forcing_script_reproduces_the_committed_files(tmp_path):
    spec = importlib.util.spec_from_file_location(
        "make_taihu_forcing", EXAMPLES / "make_taihu_forcing.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.write(tmp_path)
    # The same numbers, not the same bits: another numpy may round the last ulp of a sine
    # differently (seen with numpy 2.4.6). The .asc prints two decimals, so a value may
    # round one unit of the last place either way; the .npz holds the floats themselves.
    asc = "taihu_growth.asc"
    new_lines = (tmp_path / asc).read_text().splitlines()
    old_lines = (EXAMPLES / asc).read_text().splitlines()
    assert len(new_lines) == len(old_lines)
    for new_line, old_line in zip(new_lines, old_lines, strict=True):
        new_words, old_words = new_line.split(), old_line.split()
        try:
            np.testing.assert_allclose(np.array(new_words, float), np.array(old_words, float),
                                       rtol=0.0, atol=0.0101)
        except ValueError:  # a header line with a keyword
            assert new_words == old_words
    with (
        np.load(tmp_path / "taihu_currents.npz") as new,
        np.load(EXAMPLES / "taihu_currents.npz") as old,
    ):
        assert sorted(new.files) == sorted(old.files)
        for key in new.files:
            np.testing.assert_allclose(new[key], old[key], rtol=1e-9, atol=1e-12)

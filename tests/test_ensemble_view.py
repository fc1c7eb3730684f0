"""``bloomfront view --ensemble DIR``: an ensemble's probability of cover in the viewer.

One small ensemble (the square lake of test_ensemble, three members with perturbed wind
and growth) is run once; the viewer on the same scenario must draw probability.nc's values
at each output time, with contour lines and a colour bar, and refuse in one line a folder
that is not an ensemble's or one run on another grid or other output times.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import xarray as xr
from test_cli import assert_one_line_error
from test_ensemble import scenario_file

import app.viewer
from app.cli import main
from app.ensemble import run_ensemble
from app.ensemble.outputs import LAYER_LEVELS, LAYER_TITLE
from app.ensemble.view import EnsembleView
from app.errors import AppError
from app.scenario import load_scenario
from app.setup import build_case
from app.viewer import Viewer

PERTURBED = 'members = 3\nwind_direction_sd = 40\ngrowth_sd = "30 %"'


@pytest.fixture(scope="module")
def ensemble(tmp_path_factory):
    """The scenario file and the output folder of a three-member ensemble."""
    folder = tmp_path_factory.mktemp("ensemble")
    path = scenario_file(folder, PERTURBED)
    run_ensemble(load_scenario(path), folder / "out", workers=1, frames=False, quiet=True)
    return path, folder / "out"


def written(out) -> np.ndarray:
    with xr.open_dataset(out / "probability.nc") as ds:
        return ds["probability"].values


@pytest.mark.plotting
def test_the_viewer_draws_the_probability_at_each_output_time(ensemble):
    path, out = ensemble
    case = build_case(load_scenario(path))
    viewer = Viewer(case, off_screen=True, ensemble=EnsembleView(out).check(case))
    try:
        expected = written(out)
        assert expected.shape[0] == viewer.player.times.size == 3
        assert LAYER_TITLE in viewer.plotter.scalar_bars
        shape, water = case.domain.shape, ~case.domain.solid
        for k in [0, 1, 2, 1]:  # forward, then back to a cached time
            viewer.player.go(k)
            viewer.refresh()
            drawn = np.asarray(viewer.scene._layers[LAYER_TITLE][LAYER_TITLE]).reshape(shape)
            p = expected[k]
            some = water & (p > 0)
            np.testing.assert_allclose(drawn[some], p[some], rtol=1e-6)
            assert np.all(np.isnan(drawn[~some]))  # land and where no member covers: clear
            lines = viewer.plotter.actors[f"layer {LAYER_TITLE} lines"].mapper.dataset
            assert lines.n_points > 0
            levels = np.unique(np.round(lines[LAYER_TITLE], 6))
            assert set(levels) <= set(LAYER_LEVELS)
        # members part by the last time: every contour level is drawn
        assert np.any((expected[2] > 0) & (expected[2] < 1))
        assert set(levels) == set(LAYER_LEVELS)
    finally:
        viewer.close()


@pytest.mark.parametrize(
    ("options", "words"),
    [
        (["--cells", "50"], ["was run on another grid", "give the scenario and --cells"]),
        (["--duration", "3 h"], ["has other output times", "--duration"]),
    ],
)
def test_a_case_of_another_grid_or_times_is_one_line(
    ensemble, capsys, monkeypatch, options, words
):
    path, out = ensemble
    opened = []
    monkeypatch.setattr(app.viewer, "check_display", lambda: None)
    monkeypatch.setattr(app.viewer, "view", lambda *a, **kw: opened.append(kw))
    rc = main(["view", str(path), "--ensemble", str(out), *options])
    assert rc == 1
    assert_one_line_error(capsys, rc, str(out), *words)
    assert not opened
    # the scenario it was run with opens
    assert main(["view", str(path), "--ensemble", str(out)]) == 0
    (kw,) = opened
    assert np.array_equal(kw["ensemble"].times, [0.0, 3600.0, 7200.0])


@pytest.mark.parametrize("what", ["missing", "empty", "run folder", "bad json", "no nc data"])
def test_a_folder_that_is_not_an_ensemble_is_one_line(
    ensemble, tmp_path, capsys, monkeypatch, what
):
    path, out = ensemble
    folder = tmp_path / "dir"
    if what != "missing":
        folder.mkdir()
    if what == "run folder":
        (folder / "fields.nc").write_bytes((out / "probability.nc").read_bytes())
    if what == "bad json":
        (folder / "probability.nc").write_bytes((out / "probability.nc").read_bytes())
        (folder / "ensemble.json").write_text('{"format": "something else"}')
    if what == "no nc data":
        (folder / "probability.nc").write_text("not NetCDF")
        (folder / "ensemble.json").write_text((out / "ensemble.json").read_text())
    built = []
    monkeypatch.setattr(app.viewer, "check_display", lambda: None)
    monkeypatch.setattr("app.setup.build_case", lambda *a: built.append(a))
    rc = main(["view", str(path), "--ensemble", str(folder)])
    assert rc == 1
    assert_one_line_error(capsys, rc, str(folder), "ensemble folder", "bloomfront ensemble")
    assert not built  # refused before the lake is built


def test_the_check_names_both_grids(ensemble, tmp_path):
    path, out = ensemble
    scenario = load_scenario(path)
    other = build_case(scenario.replace(grid=dataclasses.replace(scenario.grid, cells=50)))
    with pytest.raises(AppError, match=r"another grid \(\d+ x \d+ points of [\d.]+ m\)"):
        EnsembleView(out).check(other)
    doc = json.loads((out / "ensemble.json").read_text())
    assert EnsembleView(out).times.tolist() == doc["times_s"]

"""The default grid: a cell of at most 1/600 of the lake's longer side; given cells win."""

from __future__ import annotations

import json
import tomllib

import pytest

from app.cli import build_parser, main, scenario_from_args
from app.errors import ScenarioError
from app.scenario import AUTO_CELLS, GridSpec, parse_scenario
from app.setup import lake_grid

BASE = 'duration = "1 h"\n[lake]\nfile = "lake.geojson"\n'


def square_lake(tmp_path, west=120.0, south=31.0, side=0.05):
    ring = [[west, south], [west + 2 * side, south], [west + 2 * side, south + side]]
    ring += [[west, south + side], [west, south]]
    feature = {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [ring]}}
    (tmp_path / "lake.geojson").write_text(json.dumps(feature))


def scenario(tmp_path, extra=""):
    return parse_scenario(tomllib.loads(BASE + extra), source="s.toml", base=tmp_path)


def test_the_default_is_auto_and_a_cell_is_at_most_a_600th_of_the_lake(tmp_path):
    assert AUTO_CELLS == 600 and GridSpec().cells == GridSpec(cells="auto").cells == 600
    square_lake(tmp_path)
    domain, _, _ = lake_grid(scenario(tmp_path))
    x0, x1 = domain.coordinates()[0][[0, -1]]
    longer = x1 - x0 - 2 * GridSpec().margin * domain.spacing[0]  # the lake, not the margin
    assert max(domain.spacing) <= longer / 590  # about 9.6 km / 600
    assert scenario(tmp_path, '[grid]\ncells = "auto"\n').grid.cells == AUTO_CELLS


def test_given_cells_or_spacing_win(tmp_path):
    square_lake(tmp_path)
    domain, _, _ = lake_grid(scenario(tmp_path, "[grid]\ncells = 40\n"))
    assert max(domain.shape) == 40
    domain, _, _ = lake_grid(scenario(tmp_path, '[grid]\nspacing = "500 m"\n'))
    assert domain.spacing[0] == pytest.approx(500.0)
    (tmp_path / "s.toml").write_text(BASE + "[grid]\ncells = 50\n")
    args = build_parser().parse_args(["run", str(tmp_path / "s.toml"), "--cells", "45"])
    assert scenario_from_args(args).grid.cells == 45
    args = build_parser().parse_args(["run", str(tmp_path / "s.toml"), "--cells", "Auto"])
    assert scenario_from_args(args).grid.cells == AUTO_CELLS  # as cells = "auto" in a file


def test_a_lake_named_on_the_command_line_gets_the_default_grid_not_taihus():
    args = build_parser().parse_args(["run", "--lake-at", "6.5,46.45"])
    grid = scenario_from_args(args).grid
    assert grid.cells == AUTO_CELLS and grid.spacing is None
    # the built-in Taihu default keeps its own (examples/taihu.toml)
    assert scenario_from_args(build_parser().parse_args(["run"])).grid.cells == 300


@pytest.mark.parametrize("value", ['"many"', "12.5", "true", "3", '"\u00b2"', '"-5"'])
def test_a_bad_cells_is_one_line_naming_the_key(tmp_path, monkeypatch, capsys, value):
    with pytest.raises(ScenarioError, match=r"^s\.toml: grid\.cells = "):
        scenario(tmp_path, f"[grid]\ncells = {value}\n")
    monkeypatch.chdir(tmp_path)
    square_lake(tmp_path)
    (tmp_path / "s.toml").write_text(BASE + f"[grid]\ncells = {value}\n")
    assert main(["run", "s.toml", "--quiet"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("bloomfront: error: s.toml: grid.cells = ")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lake.geojson", "s.toml"]

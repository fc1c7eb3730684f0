"""The run loop on its own: results without frames, the output callback, the progress bar."""

from __future__ import annotations

import json
import tomllib
from types import SimpleNamespace

import numpy as np
import pytest

from app.run import _progress, run_case, snapshot
from app.scenario import parse_scenario
from app.setup import build_case

SCENARIO = """
duration = "4 h"
[lake]
lake_at = [120.2, 31.2]
[grid]
cells = 50
[[seeds]]
lon = 120.2
lat = 31.2
radius = "3 km"
[growth]
speed = "100 m/h"
[output]
every = "1 h"
[terrain]
show = false
"""


@pytest.fixture
def case():
    return build_case(parse_scenario(tomllib.loads(SCENARIO)))


def test_results_without_frames(case, tmp_path):
    seen = []
    result = run_case(
        case,
        tmp_path / "out",
        frames=False,
        quiet=True,
        on_output=lambda k, t: seen.append((k, t)),
    )
    assert seen == [(k, 3600.0 * k) for k in range(5)]
    np.testing.assert_array_equal(result.times, 3600.0 * np.arange(5))
    assert np.all(np.diff(result.areas) > 0)
    assert case.simulation.time == 4 * 3600
    names = sorted(p.name for p in (tmp_path / "out").iterdir() if p.name[0] != ".")
    assert names == ["area.csv", "arrival.tif", "fields.nc", "fronts.geojson",
                     "isochrones.geojson", "phi",
                     "phi.pvd", "phi_final.vti", "run.json", "shore.csv", "shore.geojson"]
    assert sorted(result.files) == [tmp_path / "out" / name for name in names]
    doc = json.loads((tmp_path / "out" / "fronts.geojson").read_text())
    km2 = [f["properties"]["area_km2"] for f in doc["features"]]
    np.testing.assert_allclose(km2, result.areas / 1e6, rtol=1e-5)


def test_snapshot_is_a_copy(case):
    grid = snapshot(case)
    assert grid.dimensions == case.domain.grid.dimensions
    before = np.array(grid["phi"])
    case.simulation.advance(600.0)
    np.testing.assert_array_equal(grid["phi"], before)
    assert grid.field_data["time_s"][0] == 0.0


def test_progress_bar_counts_simulated_hours():
    bar, on_step = _progress(7200.0, quiet=False)
    for t in (1800.0, 3600.0, 7200.0):
        on_step(SimpleNamespace(time=t))
    assert bar.n == pytest.approx(2.0) and bar.total == pytest.approx(2.0)
    bar.close()
    quiet, _ = _progress(7200.0, quiet=True)
    assert quiet.disable
    quiet.close()

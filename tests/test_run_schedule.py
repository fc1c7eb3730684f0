"""An answer must not depend on how it was computed: output schedule and grid (issue 7).

The app advances its simulation from one output time to the next, so the number of frames
cuts the run into calls; and an observed bloom map starts the run on whatever grid the user
picks. Neither may change the covered area beyond the scheme's own error.
"""

from __future__ import annotations

import dataclasses
from datetime import datetime, timedelta, timezone
from pathlib import Path

import numpy as np
import pytest

from app import scenario, setup

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _final_area(case, outputs: int) -> float:
    sim = case.simulation
    end = float(case.output_times[-1])
    for t in np.linspace(0.0, end, outputs)[1:]:
        sim.advance(float(t - sim.time))
    return sim.covered_area()


def test_the_default_run_does_not_depend_on_the_number_of_frames():
    # examples/taihu.toml is the built-in default: three bays, growth and a NE breeze.
    base = scenario.load_scenario(EXAMPLES / "taihu.toml")
    base = base.replace(grid=dataclasses.replace(base.grid, cells=150))
    areas = [_final_area(setup.build_case(base), n) for n in (2, 400)]
    assert areas[1] == pytest.approx(areas[0], rel=0.01), areas


def test_a_mat_growing_against_a_shore_does_not_depend_on_the_number_of_frames():
    # examples/taihu_wind_station.toml: two bays' patches pushed onto their shores by a
    # veering station wind for two days while they grow 30 m/h. The mats' drift follows
    # their shape from the start of each step; the Courant number while one is held
    # (MAT_CFL in solver/_simulation.py) keeps 2 and 400 output times (220 and 399
    # steps) together: at the plain 0.9 they differed by 3.6 %.
    base = scenario.load_scenario(EXAMPLES / "taihu_wind_station.toml")
    areas = [_final_area(setup.build_case(base), n) for n in (2, 400)]
    assert areas[1] == pytest.approx(areas[0], rel=0.01), areas


@pytest.mark.slow
def test_an_observed_map_converges_as_the_grid_is_refined():
    # The Gaofen-1 map of 2021-05-30, cleaned at min_patch (500 m) on its own grid, a day of
    # growth (15 m/h) and drift. (The 500, 1000 and 1500 cells take minutes: 415.2,
    # 416.2, 416.5 km^2 at the start, 650.3, 662.3, 667.5 at the end, measured by
    # benchmarks/convergence.py; here 400 and 700 cells, both finer than min_patch.)
    base = scenario.load_scenario(EXAMPLES / "taihu_bloom_map.toml")
    if not base.seed_map.file.is_file():
        pytest.skip(f"shared test data not found at {base.seed_map.file}")
    starts, ends = [], []
    for cells in (400, 700):
        case = setup.build_case(base.replace(grid=dataclasses.replace(base.grid, cells=cells)))
        starts.append(case.simulation.covered_area())
        ends.append(_final_area(case, 2))
    assert max(starts) / min(starts) - 1.0 < 0.03, starts
    assert max(ends) / min(ends) - 1.0 < 0.03, ends
    assert min(ends) > 1.3 * max(starts)  # it did grow


@pytest.mark.slow
def test_a_wind_station_logged_every_two_minutes_gives_the_constant_winds_answer(tmp_path):
    # The default wind (2 m/s from the north-east) as a station logging every 2 minutes:
    # the station's sampling sets a 1-minute step (1440 steps for the day) where the
    # constant wind takes the CFL step; the answer must not care.
    t0 = datetime(2021, 5, 30, 8, 0, tzinfo=timezone(timedelta(hours=8)))
    rows = [f"{(t0 + timedelta(minutes=2 * k)).isoformat()},2.0,45" for k in range(722)]
    (tmp_path / "wind.csv").write_text("time,speed,direction\n" + "\n".join(rows) + "\n")
    text = (EXAMPLES / "taihu.toml").read_text()
    text = text.replace('duration = "2 days"', 'duration = "1 day"')
    constant = tmp_path / "constant.toml"
    constant.write_text(text)
    station = tmp_path / "station.toml"
    station.write_text(text.replace('wind_speed = "2 m/s"', 'station = "wind.csv"')
                       .replace("wind_from = 45", ""))
    areas = []
    for path in (constant, station):
        case = scenario.load_scenario(path)
        case = case.replace(grid=dataclasses.replace(case.grid, cells=150))
        built = setup.build_case(case)
        areas.append(_final_area(built, 2))
        steps = built.simulation.steps
    assert steps >= 1440  # the station's half sampling interval bounds the step
    assert areas[1] == pytest.approx(areas[0], rel=0.01), areas

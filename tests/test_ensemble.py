"""Ensembles: members against the deterministic run, probabilities, quantiles, dask.

Each against a truth: the deterministic run (all perturbations zero), two runs with two
winds (P = 0.5 where exactly one covers), the analytic arrival time of a growing circle
whose speed is drawn from a normal distribution, and the same members on a dask cluster.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import re
import statistics as pystats
import tomllib
from pathlib import Path

import numba
import numpy as np
import pytest
import rasterio
import xarray as xr
from conftest import ROOT
from test_cli import assert_one_line_error, square_lake

import app.ensemble.run as ensemble_run
from app._params import from_table
from app.cli import main
from app.ensemble import build_base, run_ensemble
from app.ensemble.member import (
    MEMBER_THREADS,
    MemberBase,
    MemberResult,
    member_threads,
    run_member,
)
from app.ensemble.perturb import Perturbation, draw_perturbations
from app.ensemble.run import local_cluster
from app.errors import AppError
from app.run import run_case
from app.scenario import DriftSpec, EnsembleSpec, load_scenario
from app.setup import build_case

LON0, LAT0, SIZE = 120.0, 31.0, 0.1  # a square lake of about 9.5 x 11 km
CENTRE = (LON0 + SIZE / 2, LAT0 + SIZE / 2)


def scenario_file(
    tmp_path: Path,
    ensemble: str = "",
    drift: str = "",
    growth="300 m/h",
    duration="2 h",
    radius="1 km",
) -> Path:
    lake = square_lake(
        tmp_path / "lake.geojson", LON0, LAT0, SIZE, island=0.005, island_at=(0.4, 0.4)
    )
    path = tmp_path / "case.toml"
    path.write_text(f"""
name = "square"
start = 2021-06-01T00:00:00+08:00
duration = "{duration}"
[lake]
file = "{lake.name}"
[grid]
cells = 40
[[seeds]]
lon = {CENTRE[0]}
lat = {CENTRE[1]}
radius = "{radius}"
[[points]]
name = "east"
lon = {CENTRE[0] + 0.02}
lat = {CENTRE[1]}
[growth]
speed = "{growth}"
[drift]
{drift or 'wind_speed = "4 m/s"' + chr(10) + "wind_from = 270"}
[output]
every = "1 h"
[ensemble]
{ensemble}
""")
    return path


def deterministic(scenario) -> tuple[np.ndarray, list[np.ndarray]]:
    """Arrival (s) and covered water at each output time of the plain run's steps.

    On the members' solver thread count: a parallel sum's last bits depend on it, and the
    masks are compared exactly.
    """
    case = build_case(scenario)
    sim, water = case.simulation, ~case.domain.solid
    covered = []
    with member_threads():
        for t in case.output_times:
            if t > sim.time:
                sim.advance(float(t - sim.time))
            covered.append((sim.phi <= 0) & water)
    return np.asarray(sim.arrival), covered


def ensemble_cli(path: Path, out: Path, *extra: str) -> int:
    """Run ``bloomfront ensemble`` on ``path`` into ``out``, quietly."""
    return main(["ensemble", str(path), "--out", str(out), "--quiet", *extra])


def read_tif(path: Path) -> np.ndarray:
    with rasterio.open(path) as src:
        return np.flipud(src.read(1))  # rows back to the grid's order, south first


def test_zero_perturbations_are_the_deterministic_run(tmp_path):
    scenario = load_scenario(scenario_file(tmp_path, "members = 3"))
    result = run_ensemble(scenario, tmp_path / "out", workers=1, frames=False, quiet=True)
    assert result.used == [0, 1, 2] and not result.failed
    arrival, covered = deterministic(scenario)
    shape = arrival.shape
    for member in result.results:
        np.testing.assert_allclose(member.arrival, arrival.astype(np.float32), rtol=1e-6)
        for k, mask in enumerate(covered):
            assert np.array_equal(member.covered_at(k, shape), mask)
    for k, mask in enumerate(covered):
        p = read_tif(tmp_path / "out" / "probability" / f"prob_{k:04d}.tif")
        water = ~np.isnan(p)
        assert set(np.unique(p[water])) <= {0.0, 1.0}
        assert np.array_equal(p[water] == 1.0, mask[water])
    hours = read_tif(tmp_path / "out" / "arrival_p50.tif")
    expected = np.where(np.isfinite(arrival), arrival / 3600.0, np.nan)
    np.testing.assert_allclose(hours, expected, rtol=1e-5, atol=1e-6)
    # the watch point and the areas as 'bloomfront run' gives them
    with member_threads():
        run = run_case(build_case(scenario), tmp_path / "run", frames=False, quiet=True)
    [(_, reached)] = run.reached
    assert 0.0 < reached < scenario.duration  # the point is reached during the run
    for member in result.results:
        np.testing.assert_allclose(member.first, [reached], rtol=1e-9)
        np.testing.assert_allclose(member.areas, run.areas, rtol=1e-9)
    assert result.statistics.p_reached.tolist() == [1.0]
    np.testing.assert_allclose(result.statistics.points_h[:, 0], reached / 3600.0, rtol=1e-9)


def test_two_winds_give_one_half_where_one_covers(tmp_path):
    scenario = load_scenario(scenario_file(tmp_path, "members = 4"))
    # members alternating between the scenario's west wind and an east wind
    winds = [Perturbation(k, direction_offset=180.0 * (k % 2)) for k in range(4)]
    run_ensemble(
        scenario, tmp_path / "out", workers=1, frames=False, quiet=True, perturbations=winds
    )
    east = scenario.replace(drift=DriftSpec(wind_speed=4.0, wind_from=90.0))
    _, west_cover = deterministic(scenario)
    _, east_cover = deterministic(east)
    for k in range(len(west_cover)):
        p = read_tif(tmp_path / "out" / "probability" / f"prob_{k:04d}.tif")
        one = west_cover[k] ^ east_cover[k]
        both = west_cover[k] & east_cover[k]
        assert np.all(p[one] == 0.5) and np.all(p[both] == 1.0)
        water = ~np.isnan(p)
        assert np.all(p[water & ~(one | both)] == 0.0)
    assert one.sum() > 20  # the two winds part the patches


def test_growth_sd_quantiles_follow_the_analytic_distribution(tmp_path):
    members, sd = 40, 0.2
    scenario = load_scenario(
        scenario_file(
            tmp_path,
            f'members = {members}\ngrowth_sd = "{100 * sd:g} %"',
            drift="",
            growth="1 km/h",
            duration="3 h",
        )
    )
    scenario = scenario.replace(drift=DriftSpec())  # no drift: a circle
    result = run_ensemble(scenario, tmp_path / "out", workers=1, frames=False, quiet=True)
    t0 = result.results[0].arrival / 3600.0  # the unperturbed member: (d - r0) / growth
    normal = pystats.NormalDist()
    # the q-quantile of n draws lies within these levels of the distribution (3 sigma)
    spread = 3.0 * math.sqrt(0.25 / members) + 1.0 / members
    for q in (10, 50, 90):
        measured = read_tif(tmp_path / "out" / f"arrival_p{q}.tif")
        # arrival falls as growth rises: its q-quantile is that of the factor at 1 - q
        level = 1.0 - q / 100.0
        f_lo = 1.0 + sd * normal.inv_cdf(max(level - spread, 1e-3))
        f_hi = 1.0 + sd * normal.inv_cdf(min(level + spread, 1 - 1e-3))
        ring = np.isfinite(measured) & (t0 > 0.5) & (t0 < 1.5)
        assert ring.sum() > 50
        assert np.all(measured[ring] <= 1.03 * t0[ring] / f_lo)
        assert np.all(measured[ring] >= 0.97 * t0[ring] / f_hi)
    # the median near the unperturbed run's, p10 before it, p90 after it
    p10, p50, p90 = (read_tif(tmp_path / "out" / f"arrival_p{q}.tif")[ring] for q in (10, 50, 90))
    assert np.all(p10 < p50) and np.all(p50 < p90)


def test_a_failing_member_is_reported_and_the_ensemble_finishes(tmp_path, monkeypatch):
    scenario = load_scenario(scenario_file(tmp_path, "members = 4"))
    members = [Perturbation(k) for k in range(4)]
    members[2] = Perturbation(2, growth_factor=math.inf)  # the solver refuses its growth
    calls: dict[int, int] = {}
    real = ensemble_run.run_member

    def flaky(base, p) -> MemberResult:  # member 1 fails once, then runs
        calls[p.member] = calls.get(p.member, 0) + 1
        if p.member == 1 and calls[1] == 1:
            raise RuntimeError("worker lost")
        return real(base, p)

    monkeypatch.setattr(ensemble_run, "run_member", flaky)
    result = run_ensemble(
        scenario, tmp_path / "out", workers=1, frames=False, quiet=True, perturbations=members
    )
    assert result.used == [0, 1, 3]
    assert [k for k, _ in result.failed] == [2] and "growth" in result.failed[0][1]
    assert calls == {0: 1, 1: 2, 2: 2, 3: 1}
    doc = json.loads((tmp_path / "out" / "ensemble.json").read_text())
    assert doc["members"] == 4 and doc["used"] == 3 and doc["failed"][0]["member"] == 2


def test_a_failing_member_on_a_cluster(tmp_path):
    from dask.distributed import LocalCluster

    scenario = load_scenario(scenario_file(tmp_path, "members = 3"))
    members = [Perturbation(0), Perturbation(1, growth_factor=math.inf), Perturbation(2)]
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        result = run_ensemble(
            scenario,
            tmp_path / "out",
            scheduler=cluster.scheduler_address,
            frames=False,
            quiet=True,
            perturbations=members,
        )
    assert result.used == [0, 2] and [k for k, _ in result.failed] == [1]


def arrays(out: Path) -> dict[str, np.ndarray]:
    files = sorted(out.glob("probability/*.tif")) + sorted(out.glob("arrival_p*.tif"))
    found = {f.name: read_tif(f) for f in files}
    with xr.open_dataset(out / "probability.nc") as ds:
        found["nc"] = ds["probability"].values
    return found


@pytest.mark.slow
def test_same_seed_same_bits_serially_and_on_a_cluster(tmp_path):
    from dask.distributed import Client

    body = (
        'members = 6\nseed = 7\nwind_speed_sd = "1 m/s"\nwind_direction_sd = 30\n'
        'growth_sd = "20 %"\nwind_correlation = "1 h"\nstart_map_dilate_sd = "200 m"'
    )
    scenario = load_scenario(scenario_file(tmp_path, body))
    run_ensemble(scenario, tmp_path / "serial", workers=1, frames=False, quiet=True)
    with local_cluster(2) as cluster, Client(cluster) as client:
        # glibc's own reuse of freed memory in the workers, not dask's trimming
        environ = client.run(os.environ.get, "MALLOC_TRIM_THRESHOLD_")
        assert list(environ.values()) == [None, None]
        run_ensemble(
            scenario,
            tmp_path / "cluster",
            scheduler=cluster.scheduler_address,
            frames=False,
            quiet=True,
        )
    serial, cluster = arrays(tmp_path / "serial"), arrays(tmp_path / "cluster")
    assert serial.keys() == cluster.keys()
    for name in serial:  # reproducibility is the point here: the same bits
        assert np.array_equal(serial[name], cluster[name], equal_nan=True), name
    for name in ("area.csv", "points.csv"):
        assert (tmp_path / "serial" / name).read_text() == (
            tmp_path / "cluster" / name
        ).read_text()
    other = scenario.replace(ensemble=dataclasses.replace(scenario.ensemble, seed=8))
    run_ensemble(other, tmp_path / "other", workers=1, frames=False, quiet=True)
    assert not np.array_equal(arrays(tmp_path / "other")["nc"], serial["nc"], equal_nan=True)


def test_a_member_runs_on_one_solver_thread_and_gives_the_thread_back(tmp_path):
    scenario = load_scenario(scenario_file(tmp_path, "members = 2"))
    _, base = build_base(scenario, terrain=False)
    seen = []

    class Watched(MemberBase):
        def simulation(self, p):
            seen.append(numba.get_num_threads())
            return super().simulation(p)

    watched = Watched(**{f.name: getattr(base, f.name) for f in dataclasses.fields(base)})
    before = numba.get_num_threads()
    run_member(watched, Perturbation(1, growth_factor=1.1))
    assert seen == [MEMBER_THREADS] == [1]  # a parallel sum's bits depend on the threads
    assert numba.get_num_threads() == before


def test_perturbations_come_from_the_seed_sequence():
    spec = EnsembleSpec(members=5, seed=3, wind_speed_sd=1.0, growth_sd=10.0)
    first, again = draw_perturbations(spec), draw_perturbations(spec)
    assert first[0] == Perturbation(0)
    assert all(p.speed_offset != 0 and p.growth_factor != 1 for p in first[1:])
    assert [p.speed_offset for p in first] == [p.speed_offset for p in again]
    # switching another perturbation on leaves the growth draws as they were
    more = draw_perturbations(
        EnsembleSpec(members=5, seed=3, growth_sd=10.0, wind_factor=(0.02, 0.04))
    )
    assert [p.growth_factor for p in more] == [p.growth_factor for p in first]
    assert all(0.02 <= p.wind_factor <= 0.04 for p in more[1:])


@pytest.mark.plotting
def test_command_writes_the_outputs(tmp_path, capsys):
    path = scenario_file(tmp_path, 'members = 3\nwind_direction_sd = 40\ngrowth_sd = "30 %"')
    out = tmp_path / "out"
    rc = ensemble_cli(path, out, "--workers", "1", "--size", "160x120")
    assert rc == 0
    printed = capsys.readouterr().out
    assert "ensemble of 3 of 3 members" in printed
    assert "watch point 'east': reached by " in printed
    assert len(list((out / "frames").glob("frame_*.png"))) == 3
    with xr.open_dataset(out / "probability.nc") as ds:
        assert ds["probability"].dims == ("time", "y", "x")
        assert "lon" in ds.coords and ds.sizes["time"] == 3
    with rasterio.open(out / "probability" / "prob_0002.tif") as src:
        assert src.crs is not None and src.tags(1)["units"] == "1"
    rows = (out / "points.csv").read_text().splitlines()
    assert rows[0] == "name,lon,lat,p_reached,arrival_p10_h,arrival_p50_h,arrival_p90_h"
    assert rows[1].startswith("east,")
    area = (out / "area.csv").read_text().splitlines()
    assert area[0] == "time_s,area_km2_mean,area_km2_p10,area_km2_p50,area_km2_p90"
    assert len(area) == 4


@pytest.mark.parametrize(
    ("ensemble", "drift", "args", "status", "words"),
    [
        ("", "", ["--members", "0"], 2, ["--members", "'0'"]),
        ('growth_sd = "lots"', "", [], 1, ["ensemble.growth_sd", "20 %"]),
        ("member = 3", "", [], 1, ["'member'", "did you mean 'members'"]),
        ("wind_factor = [0.04, 0.02]", "", [], 1, ["ensemble.wind_factor", "lo <= hi"]),
        (
            'wind_speed_sd = "1 m/s"',
            'speed = "0.1 m/s"\ntowards = 90',
            [],
            1,
            ["perturbs the wind", "constant"],
        ),
        ("", "", ["--scheduler", "tcp://a:1", "--workers", "2"], 2, ["--workers"]),
        ("", "", ["--movie", "m.mp4"], 2, ["--movie"]),
    ],
)
def test_bad_input_is_one_line(tmp_path, capsys, ensemble, drift, args, status, words):
    path = scenario_file(tmp_path, ensemble, drift=drift)
    out = tmp_path / "out"
    rc = ensemble_cli(path, out, "--workers", "1", "--no-frames", *args)
    assert rc == status
    assert_one_line_error(capsys, rc, *words)
    assert not out.exists()


def test_unreachable_scheduler_is_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(ensemble_run, "CONNECT_TIMEOUT_S", 1)
    out = tmp_path / "out"
    path = scenario_file(tmp_path, "members = 2")
    rc = ensemble_cli(path, out, "--no-frames", "--scheduler", "tcp://127.0.0.1:9")
    assert rc == 1
    assert_one_line_error(capsys, rc, "cannot reach the dask scheduler", "tcp://127.0.0.1:9")
    assert not out.exists()


def test_readme_ensemble_table_is_a_valid_section():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    block = re.search(r"```toml\n(\[ensemble\].*?)```", text, flags=re.S).group(1)
    spec = from_table(
        EnsembleSpec, tomllib.loads(block)["ensemble"], section="ensemble", where="README.md"
    )
    assert spec.growth_sd == 20.0 and spec.wind_correlation == 6 * 3600.0


def test_an_ensemble_whose_members_all_fail_leaves_the_folder_as_it_was(tmp_path):
    scenario = load_scenario(scenario_file(tmp_path, "members = 2"))
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    broken = [Perturbation(k, growth_factor=math.inf) for k in range(2)]
    with pytest.raises(AppError, match="all 2 members failed; member 0: SolverError"):
        run_ensemble(scenario, out, workers=1, frames=False, quiet=True, perturbations=broken)
    assert [p.name for p in out.iterdir()] == ["notes.txt"]

"""The command line: the default run, options, and one-line errors without output."""

from __future__ import annotations

import csv
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
import pyvista as pv
from test_export import assert_valid_fronts

import app.scenario
from app.cli import main
from app.export import ring_area

SMALL = ["--cells", "120", "--frames", "3", "--size", "320x240", "--quiet"]
TAIHU_BOUNDS = (119.89, 30.92, 120.61, 31.55)  # GSHHG Taihu, lon/lat


def read_area(path: Path) -> list[dict]:
    with path.open() as handle:
        rows = list(csv.DictReader(handle))
    return [{k: v if k == "time" else float(v) for k, v in row.items()} for row in rows]


def square_lake(
    path: Path, lon0=120.0, lat0=31.0, size=0.1, island=0.02, island_at=(0.25, 0.0)
) -> Path:
    """A square lake with a square island (a hole), as GeoJSON.

    The island's centre is ``island_at`` (fractions of ``size``) from the lake's centre.
    """

    def ring(c, h, ccw=True):
        pts = [
            [c[0] - h, c[1] - h],
            [c[0] + h, c[1] - h],
            [c[0] + h, c[1] + h],
            [c[0] - h, c[1] + h],
        ]
        pts = pts if ccw else pts[::-1]
        return [*pts, pts[0]]

    c = (lon0 + size / 2, lat0 + size / 2)
    geometry = {
        "type": "Polygon",
        "coordinates": [
            ring(c, size / 2),
            ring((c[0] + island_at[0] * size, c[1] + island_at[1] * size), island, False),
        ],
    }
    path.write_text(
        json.dumps({"type": "Feature", "properties": {"name": "Square"}, "geometry": geometry})
    )
    return path


def assert_one_line_error(capsys, rc, *patterns):
    out, err = capsys.readouterr()
    assert rc != 0
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("bloomfront: error: ")
    assert "Traceback" not in err
    for pattern in patterns:
        assert pattern in lines[0], lines[0]
    return lines[0]


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("default") / "out"
    rc = main(["run", "--out", str(out), *SMALL])
    return rc, out


def test_default_run_writes_consistent_outputs(default_run):
    rc, out = default_run
    assert rc == 0
    assert sorted(p.name for p in out.iterdir() if p.name != ".bloomfront-files.json") == [
        "area.csv",
        "arrival.tif",
        "fields.nc",
        "frames",
        "fronts.geojson",
        "isochrones.geojson",
        "phi",
        "phi.pvd",
        "phi_final.vti",
        "run.json",
        "shore.csv",
        "shore.geojson",
    ]
    rows = read_area(out / "area.csv")
    assert len(rows) == 3
    assert [r["time_s"] for r in rows] == [0, 86400, 172800]
    days = ("05-30", "05-31", "06-01")  # from the default start
    assert [r["time"] for r in rows] == [f"2021-{day}T08:00:00+08:00" for day in days]
    areas = [r["area_m2"] for r in rows]
    assert areas[0] > 0 and np.all(np.diff(areas) > 0)  # growing
    assert rows[-1]["area_km2"] == pytest.approx(areas[-1] / 1e6, rel=1e-6)
    assert 0 < rows[-1]["percent_of_lake"] < 100

    frames = sorted((out / "frames").iterdir())
    assert [f.name for f in frames] == ["frame_0000.png", "frame_0001.png", "frame_0002.png"]
    assert iio.imread(frames[0]).shape[:2] == (240, 320)

    doc = json.loads((out / "fronts.geojson").read_text())
    assert len(doc["features"]) == 3
    assert_valid_fronts(doc, TAIHU_BOUNDS)
    for feature, row in zip(doc["features"], rows, strict=True):
        assert feature["properties"]["time_s"] == row["time_s"]
        assert feature["properties"]["time"][:7] in ("2021-05", "2021-06")

    entries = ET.parse(out / "phi.pvd").getroot().findall("./Collection/DataSet")
    assert [float(e.get("timestep")) for e in entries] == [0, 86400, 172800]
    assert all((out / e.get("file")).is_file() for e in entries)
    reader = pv.get_reader(out / "phi.pvd")  # as ParaView reads it
    assert list(reader.time_values) == [0, 86400, 172800]
    final = pv.read(out / "phi_final.vti")
    assert final.dimensions[2] == 1 and max(final.dimensions[:2]) == 120
    # the final phi is the last state: its covered water cells make the last area
    covered = (final["phi"] <= 0) & (final["solid"] == 0)
    cell = final.spacing[0] * final.spacing[1]
    assert covered.sum() * cell == pytest.approx(rows[-1]["area_m2"], rel=0.05)
    water = np.count_nonzero(final["solid"] == 0) * cell
    assert rows[-1]["percent_of_lake"] == pytest.approx(
        100 * rows[-1]["area_m2"] / water, rel=0.05
    )
    reader.set_active_time_value(172800)
    np.testing.assert_array_equal(reader.read()[0]["phi"], final["phi"])
    assert [p.name for p in out.rglob(".*")] == [".bloomfront-files.json"]  # no leftovers


def test_same_input_same_files(default_run, tmp_path):
    _, first = default_run
    again = tmp_path / "again"
    assert main(["run", "--out", str(again), *SMALL]) == 0
    names = sorted(p.relative_to(first) for p in first.rglob("*") if p.is_file())
    assert names == sorted(p.relative_to(again) for p in again.rglob("*") if p.is_file())
    for name in names:
        assert (first / name).read_bytes() == (again / name).read_bytes(), name


def test_default_run_area_matches_the_polygons(default_run):
    _, out = default_run
    doc = json.loads((out / "fronts.geojson").read_text())
    feature = doc["features"][-1]
    parts = feature["geometry"]["coordinates"]
    parts = parts if feature["geometry"]["type"] == "MultiPolygon" else [parts]
    lat = np.radians(31.2)  # a rough lon/lat -> km^2 check of the area column
    km2 = sum(sum(ring_area(np.array(r)) for r in p) for p in parts) * (111.32**2) * np.cos(lat)
    assert km2 == pytest.approx(feature["properties"]["area_km2"], rel=0.05)


ISLAND_SEED = """
duration = "10 min"
[lake]
file = "square.geojson"
[grid]
cells = 80
[[seeds]]   # east of the island, wide enough to surround it
lon = 120.13
lat = 31.1
radius = "6.5 km"
[output]
frames = 2
[render]
size = "64x48"
[terrain]
show = false
"""


def test_a_patch_around_an_island_keeps_the_island_as_a_hole(tmp_path):
    square_lake(tmp_path / "square.geojson", size=0.2, island=0.02, island_at=(0.0, 0.0))
    (tmp_path / "s.toml").write_text(ISLAND_SEED)
    out = tmp_path / "out"
    assert main(["run", str(tmp_path / "s.toml"), "--out", str(out), "--quiet"]) == 0
    doc = json.loads((out / "fronts.geojson").read_text())
    ((outer, hole),) = assert_valid_fronts(doc, (120.0, 31.0, 120.2, 31.2))[:1]
    assert doc["features"][0]["geometry"]["type"] == "Polygon"
    cell = 0.2 / 80 * 1.5  # degrees, about 1.5 cells
    np.testing.assert_allclose(hole.min(axis=0), (120.08, 31.08), atol=cell)  # the island
    np.testing.assert_allclose(hole.max(axis=0), (120.12, 31.12), atol=cell)
    np.testing.assert_allclose(outer.mean(axis=0), (120.13, 31.1), atol=0.003)
    # area: the disc less the island (km^2), from the feature and from the polygons
    km_per_deg = (111.32 * np.cos(np.radians(31.1)), 110.9)
    island = 0.04 * km_per_deg[0] * 0.04 * km_per_deg[1]
    expected = np.pi * 6.5**2 - island
    props = doc["features"][0]["properties"]
    assert props["area_km2"] == pytest.approx(expected, rel=0.03)
    polygon_km2 = (ring_area(outer) + ring_area(hole)) * km_per_deg[0] * km_per_deg[1]
    assert polygon_km2 == pytest.approx(expected, rel=0.03)


def test_no_arguments_runs_the_default_into_bloomfront_out(tmp_path, monkeypatch, capsys):
    small = (
        app.scenario.DEFAULT_TOML.replace("cells = 300", "cells = 80")
        .replace("frames = 49", "frames = 2")
        .replace('size = "1280x960"', 'size = "160x120"')
    )
    monkeypatch.setattr(app.scenario, "DEFAULT_TOML", small)
    monkeypatch.chdir(tmp_path)
    assert main([]) == 0
    out, _ = capsys.readouterr()
    assert "bloomfront-out" in out and "wrote" in out
    assert len(read_area(tmp_path / "bloomfront-out" / "area.csv")) == 2


def test_options_on_an_outline_file(tmp_path, capsys):
    lake = square_lake(tmp_path / "square.geojson")
    out = tmp_path / "out"
    rc = main(
        [
            "run",
            "--out",
            str(out),
            "--lake",
            str(lake),
            "--cells",
            "40",
            "--frames",
            "4",
            "--duration",
            "6 h",
            "--size",
            "160x120",
            "--movie",
            str(tmp_path / "bloom.gif"),
            "--quiet",
        ]
    )
    assert rc == 0, capsys.readouterr().err
    stdout, stderr = capsys.readouterr()
    assert stderr == ""  # --quiet: no progress bar
    assert str(out) in stdout
    rows = read_area(out / "area.csv")
    assert [r["time_s"] for r in rows] == [0, 7200, 14400, 21600]
    assert len(list((out / "frames").iterdir())) == 4
    assert iio.imread(out / "frames" / "frame_0003.png").shape[:2] == (120, 160)
    assert (tmp_path / "bloom.gif").stat().st_size > 0
    assert max(pv.read(out / "phi_final.vti").dimensions[:2]) == 40
    feature = json.loads((out / "fronts.geojson").read_text())["features"][0]
    assert feature["geometry"]["type"] == "Polygon"  # the one automatic seed


@pytest.mark.parametrize("quiet", [False, True])
def test_progress_bar_and_quiet(tmp_path, monkeypatch, capsys, quiet):
    import app.run

    monkeypatch.setattr(app.run, "PROGRESS_DELAY_S", 0.0)  # show it even on a quick run
    lake = square_lake(tmp_path / "square.geojson")
    args = ["run", "--lake", str(lake), "--out", str(tmp_path / "out"), "--cells", "32"]
    args += ["--frames", "2", "--size", "64x48", "--duration", "3 h"]
    assert main(args + ["--quiet"] * quiet) == 0
    _, err = capsys.readouterr()
    if quiet:
        assert err == ""
    else:
        assert "/3.0 h simulated" in err  # in simulated hours


def test_a_mistyped_command(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    rc = main(["vew", "--out", "out"])
    assert rc == 2
    assert_one_line_error(capsys, rc, "unknown command 'vew'", "'bloomfront view'")
    assert not (tmp_path / "out").exists()


def test_lake_at_option(tmp_path):
    out = tmp_path / "out"
    rc = main(
        [
            "--out",
            str(out),
            "--lake-at",
            "120.2,31.2",
            "--cells",
            "60",
            "--frames",
            "2",
            "--size",
            "64x48",
            "--duration",
            "1 h",
            "--quiet",
        ]
    )
    assert rc == 0
    assert len(read_area(out / "area.csv")) == 2


def test_image_option_with_a_world_file(tmp_path, capsys):
    yy, xx = np.mgrid[0:60, 0:60]
    picture = np.full((60, 60, 3), 250, np.uint8)
    picture[np.hypot(xx - 30, yy - 30) < 22] = (25, 55, 130)  # a round blue lake
    iio.imwrite(tmp_path / "lake.png", picture)
    (tmp_path / "lake.pgw").write_text("0.001\n0\n0\n-0.001\n120.0\n31.06\n")
    out = tmp_path / "out"
    rc = main(
        [
            "run",
            "--image",
            str(tmp_path / "lake.png"),
            "--out",
            str(out),
            "--cells",
            "40",
            "--frames",
            "2",
            "--duration",
            "2 h",
            "--size",
            "64x48",
            "--movie",
            str(tmp_path / "m.gif"),
            "--fps",
            "2",
            "--quiet",
        ]
    )
    assert rc == 0, capsys.readouterr().err
    feature = json.loads((out / "fronts.geojson").read_text())["features"][0]
    ring = np.array(feature["geometry"]["coordinates"][0])
    assert np.all((120.0 < ring[:, 0]) & (ring[:, 0] < 120.06))
    assert np.all((31.0 < ring[:, 1]) & (ring[:, 1] < 31.06))
    assert iio.immeta(tmp_path / "m.gif", index=0)["duration"] == 500  # --fps 2


def test_image_option_with_a_projected_world_file_and_crs(tmp_path, capsys):
    import pyproj

    yy, xx = np.mgrid[0:60, 0:60]
    picture = np.full((60, 60, 3), 250, np.uint8)
    picture[np.hypot(xx - 30, yy - 30) < 22] = (25, 55, 130)
    iio.imwrite(tmp_path / "lake.png", picture)
    to_utm = pyproj.Transformer.from_crs(4326, 32651, always_xy=True)
    east, north = to_utm.transform(120.0, 31.06)  # the picture's top-left corner
    (tmp_path / "lake.pgw").write_text(f"100\n0\n0\n-100\n{east + 50}\n{north - 50}\n")
    out = tmp_path / "out"
    args = ["run", "--image", str(tmp_path / "lake.png"), "--crs", "EPSG:32651"]
    args += ["--out", str(out), "--cells", "40", "--frames", "2", "--duration", "1 h"]
    assert main([*args, "--size", "64x48", "--quiet"]) == 0, capsys.readouterr().err
    ring = np.array(
        json.loads((out / "fronts.geojson").read_text())["features"][0]["geometry"]["coordinates"][
            0
        ]
    )
    # the picture covers 6 km x 6 km from (120.0 E, 31.06 N) towards the south-east
    lon1, lat1 = pyproj.Transformer.from_crs(32651, 4326, always_xy=True).transform(
        east + 6000, north - 6000
    )
    assert np.all((120.0 < ring[:, 0]) & (ring[:, 0] < lon1))
    assert np.all((lat1 < ring[:, 1]) & (ring[:, 1] < 31.06))


def test_the_console_script_renders_off_screen_without_an_x_server(tmp_path):
    import os
    import subprocess
    import sys

    script = Path(sys.executable).with_name("bloomfront")
    command = [str(script)] if script.exists() else [sys.executable, "-m", "app.cli"]
    env = {k: v for k, v in os.environ.items() if k != "VTK_DEFAULT_OPENGL_WINDOW"}
    env["DISPLAY"] = ":4093"  # set, but no X server answers there
    lake = square_lake(tmp_path / "square.geojson")
    args = ["run", "--lake", str(lake), "--cells", "32", "--frames", "2", "--size", "64x48"]
    done = subprocess.run(
        [*command, *args, "--duration", "1 h", "--out", "out", "--quiet"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""  # no VTK warning about the X server
    assert done.stdout.startswith("bloomfront: wrote 2 frames")
    assert iio.imread(tmp_path / "out" / "frames" / "frame_0001.png").shape == (48, 64, 3)


def test_view_hands_the_case_to_the_viewer(monkeypatch, tmp_path):
    import app.viewer

    seen = []
    monkeypatch.setenv("DISPLAY", ":99")
    monkeypatch.setattr(app.viewer, "_x_display_opens", lambda name: True)
    monkeypatch.setattr(app.viewer, "view", lambda case, **kw: seen.append((case, kw)))
    lake = square_lake(tmp_path / "square.geojson")
    shots = tmp_path / "shots"
    argv = ["view", "--lake", str(lake), "--cells", "32", "--duration", "1 h", "--out", str(shots)]
    assert main(argv) == 0
    ((case, kw),) = seen
    assert case.output_times[-1] == 3600
    assert case.simulation.time == 0
    assert kw == {"screenshot_dir": shots, "ensemble": None}  # no --ensemble


# -- bad input: one line, non-zero, nothing written ----------------------------------------

SEED_ON_LAND = """
duration = "1 h"
[lake]
lake_at = [120.2, 31.2]
[grid]
cells = 60
[[seeds]]
lon = 120.6
lat = 31.5
"""


@pytest.mark.parametrize(
    ("scenario", "args", "patterns"),
    [
        (None, ["nope.toml"], ["scenario file", "nope.toml", "not found"]),
        ("duration = [\n", [], ["not valid TOML"]),
        ('durration = "1 h"\n', [], ["unknown key 'durration'", "did you mean 'duration'?"]),
        (
            'duration = "1 h"\n[lake]\nlake_at = [120.2, 31.2]\n[growth]\nspeed = "1 m/fortnight"',
            [],
            ["growth.speed = '1 m/fortnight'", "unknown speed unit", "m/s"],
        ),
        (
            SEED_ON_LAND,
            [],
            ["s.toml: seed 1 (lon 120.6000, lat 31.5000) is on land", "nearest water"],
        ),
        (None, ["--duration", "2 fortnights"], ["--duration", "unknown time unit 'fortnights'"]),
        (None, ["--size", "big"], ["--size 'big' is not a frame size"]),
        (None, ["--lake-at", "here"], ["--lake-at 'here' is not LON,LAT"]),
        (None, ["--lake-at", "0,0"], ["lake_at"]),
        (None, ["--lake", "missing.geojson"], ["missing.geojson"]),
        (None, ["--frames", "1"], ["--frames 1 must be 2 or more"]),
        (None, ["--bogus"], ["unrecognized arguments: --bogus"]),
        (None, ["--crs", "EPSG:32651"], ["--crs goes with --image"]),
        (None, ["--movie", "bloom.avi"], ["must end in .mp4 or .gif"]),
        (None, ["--cells", "5"], ["--cells 5 is out of range"]),
        (None, ["--duration", "0 h"], ["must be more than 0 s"]),
        (None, ["--lake", "a.geojson", "--lake-at", "1,2"], ["not allowed with argument"]),
    ],
)
def test_bad_input(tmp_path, monkeypatch, capsys, scenario, args, patterns):
    monkeypatch.chdir(tmp_path)
    if scenario is not None:
        (tmp_path / "s.toml").write_text(scenario)
        args = ["s.toml", *args]
    rc = main(["run", *args, "--out", "out", "--quiet"])
    assert_one_line_error(capsys, rc, *patterns)
    assert not (tmp_path / "out").exists()


def test_unwritable_output_folder(tmp_path, capsys):
    blocker = tmp_path / "file.txt"
    blocker.write_text("not a folder")
    rc = main(["run", "--out", str(blocker / "out"), *SMALL])
    line = assert_one_line_error(capsys, rc, "cannot write", "file.txt")
    assert "choose a folder you can write to" in line
    assert blocker.read_text() == "not a folder"


def test_a_movie_that_cannot_be_written_fails_before_the_run(tmp_path, monkeypatch, capsys):
    import app.run

    blocker = tmp_path / "file.txt"
    blocker.write_text("not a folder")
    movie = blocker / "bloom.mp4"
    monkeypatch.setattr(app.run.Staging, "commit", None)  # it must not get that far
    rc = main(["run", "--out", str(tmp_path / "out"), "--movie", str(movie), *SMALL])
    line = assert_one_line_error(capsys, rc, f"cannot write {str(movie)!r}", "Not a directory")
    assert "choose a folder you can write to" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file.txt"]


def test_failure_midway_leaves_nothing(tmp_path, monkeypatch, capsys):
    import app.export

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device", str(tmp_path / "out" / "fronts.geojson"))

    monkeypatch.setattr(app.export, "write_geojson", broken)
    out = tmp_path / "out"
    out.mkdir()
    (out / "area.csv").write_text("old results\n")
    rc = main(
        [
            "run",
            "--out",
            str(out),
            "--cells",
            "40",
            "--frames",
            "2",
            "--size",
            "64x48",
            "--quiet",
            "--overwrite",
            "--lake",
            str(square_lake(tmp_path / "sq.geojson")),
        ]
    )
    assert_one_line_error(capsys, rc, "No space left on device", "free some space")
    assert sorted(p.name for p in out.iterdir()) == ["area.csv"]
    assert (out / "area.csv").read_text() == "old results\n"


def test_view_without_display_suggests_run(monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    rc = main(["view"])
    line = assert_one_line_error(capsys, rc, "display")
    assert "bloomfront run" in line


def test_view_with_an_unreachable_x_server(monkeypatch, capsys):
    import ctypes.util

    if ctypes.util.find_library("X11") is None:
        pytest.skip("libX11 not found")
    monkeypatch.setenv("DISPLAY", ":4093")  # no X server listens there
    rc = main(["view", "--cells", "32", "--duration", "1 h"])
    line = assert_one_line_error(capsys, rc, "cannot connect to the X server of DISPLAY=:4093")
    assert "bloomfront run" in line


def test_help_and_version(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.startswith("bloomfront ")
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    assert "--lake-at LON,LAT" in capsys.readouterr().out

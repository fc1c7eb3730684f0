"""Command-line messages: the option named and exit 2 for what was typed, the scenario key and
exit 1 for what a file says, hints in the user's words, and nothing else on the terminal."""

from __future__ import annotations

import warnings

import imageio.v3 as iio
import numpy as np
import pyproj
import pytest
from test_cli import assert_one_line_error, square_lake

import app.setup
from app.cli import main
from app.errors import AppError


@pytest.fixture
def scenario_seen(monkeypatch):
    """Stop each run at build_case and keep the scenario it was given."""
    seen = []

    def stop(scenario):
        seen.append(scenario)
        raise AppError("stopped here")

    monkeypatch.setattr(app.setup, "build_case", stop)
    return seen


@pytest.mark.parametrize(
    "args",
    [["--lake-at", "-81.2,42.2"], ["--lake-at=-81.2,42.2"], ["--lake-at", "-81.2, 42.2"]],
)
def test_lake_at_west_of_greenwich(scenario_seen, capsys, args):
    rc = main(["run", *args, "--quiet"])
    assert_one_line_error(capsys, rc, "stopped here")
    assert scenario_seen[0].lake.lake_at == (-81.2, 42.2)


@pytest.mark.parametrize(
    ("args", "patterns"),
    [
        (["--cells", "5"], ["--cells 5 is out of range", "must be >= 16"]),
        (["--frames", "1"], ["--frames 1 must be 2 or more"]),
        (["--frames", "999999"], ["--frames 999999 is out of range"]),
        (["--duration", "2 fortnights"], ["--duration '2 fortnights'", "unknown time unit"]),
        (["--duration", "0 h"], ["--duration '0 h' must be more than 0 s"]),
        (["--size", "big"], ["--size 'big' is not a frame size"]),
        (["--movie", "bloom.avi"], ["--movie '", "bloom.avi' must end in .mp4 or .gif"]),
        (["--lake-at", "-81.2"], ["--lake-at '-81.2' is not LON,LAT"]),
        (["--lake-at", "500,0"], ["--lake-at [500.0, 0.0] is not a lon, lat"]),
        (["--crs", "EPSG:32651"], ["--crs goes with --image"]),
        (["--fps", "30"], ["--fps 30 goes with a movie", "--movie"]),
        (["--out", ""], ["argument --out", "empty"]),
    ],
)
def test_a_bad_command_line_value_exits_2_naming_the_option(
    tmp_path, monkeypatch, capsys, args, patterns
):
    monkeypatch.chdir(tmp_path)
    rc = main(["run", *args, "--quiet"])
    assert rc == 2
    line = assert_one_line_error(capsys, rc, *patterns)
    assert "grid." not in line and "output." not in line
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("body", "patterns"),
    [
        ("[grid]\ncells = 5\n", ["s.toml", "grid.cells = 5 is out of range"]),
        ("[output]\nfps = 0\n", ["s.toml", "output.fps = 0 is out of range"]),
    ],
)
def test_a_bad_scenario_value_exits_1_naming_the_key(
    tmp_path, monkeypatch, capsys, body, patterns
):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(f'duration = "1 h"\n[lake]\nlake_at = [120.2, 31.2]\n{body}')
    rc = main(["run", "s.toml", "--quiet"])
    assert rc == 1
    assert_one_line_error(capsys, rc, *patterns)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_fps_with_a_scenario_movie_is_accepted(tmp_path, monkeypatch, scenario_seen, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(
        'duration = "1 h"\n[lake]\nlake_at = [120.2, 31.2]\n[output]\nmovie = "m.gif"\n'
    )
    rc = main(["run", "s.toml", "--fps", "4", "--quiet"])
    assert_one_line_error(capsys, rc, "stopped here")
    assert scenario_seen[0].output.fps == 4


def test_view_refuses_movie_options(capsys):
    rc = main(["view", "--movie", "m.mp4"])
    assert rc == 2
    assert_one_line_error(capsys, rc, "--movie goes with 'bloomfront run'")


def test_a_crs_hint_names_the_option_and_the_file(tmp_path, capsys):
    yy, xx = np.mgrid[0:60, 0:60]
    picture = np.full((60, 60, 3), 250, np.uint8)
    picture[np.hypot(xx - 30, yy - 30) < 22] = (25, 55, 130)
    iio.imwrite(tmp_path / "lake.png", picture)
    east, north = pyproj.Transformer.from_crs(4326, 32651, always_xy=True).transform(120, 31)
    (tmp_path / "lake.pgw").write_text(f"100\n0\n0\n-100\n{east}\n{north}\n")  # metres
    out = tmp_path / "out"
    rc = main(["run", "--image", str(tmp_path / "lake.png"), "--out", str(out), "--quiet"])
    assert rc == 1
    line = assert_one_line_error(capsys, rc, "lake.pgw", "--crs EPSG:32651")
    assert "crs=" not in line
    assert not out.exists()


def test_library_warnings_go_to_the_log_not_the_terminal(tmp_path, monkeypatch, capfd):
    real = app.setup.build_case

    def noisy(scenario):
        warnings.warn("invalid value encountered in divide", RuntimeWarning, stacklevel=1)
        return real(scenario)

    monkeypatch.setattr(app.setup, "build_case", noisy)
    lake = square_lake(tmp_path / "sq.geojson")
    out = tmp_path / "out"
    args = ["run", "--lake", str(lake), "--out", str(out), "--cells", "40", "--frames", "2"]
    with warnings.catch_warnings():
        warnings.simplefilter("default")  # as outside the tests: shown, not raised
        assert main([*args, "--duration", "1 h", "--size", "64x48", "--quiet"]) == 0
    stdout, stderr = capfd.readouterr()
    assert stderr == ""
    assert stdout.startswith("bloomfront: wrote 2 frames") and "Warning" not in stdout
    assert (
        "RuntimeWarning: invalid value encountered in divide"
        in (out / "bloomfront.log").read_text()
    )
    # a rerun without warnings removes the earlier run's log, as it does any file of its own
    monkeypatch.setattr(app.setup, "build_case", real)
    assert main([*args, "--duration", "1 h", "--size", "64x48", "--quiet"]) == 0
    assert not (out / "bloomfront.log").exists()


def test_a_warning_before_a_one_line_error_stays_off_the_terminal(monkeypatch, capfd):
    def noisy(scenario):
        warnings.warn("Shapefile ring is not closed", UserWarning, stacklevel=1)
        raise AppError("lake.shp: the outline has no ring; fix the file")

    monkeypatch.setattr(app.setup, "build_case", noisy)
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        rc = main(["run", "--lake-at", "120.2,31.2", "--quiet"])
    assert rc == 1
    _, err = capfd.readouterr()
    assert err.splitlines() == [
        "bloomfront: error: lake.shp: the outline has no ring; fix the file"
    ]

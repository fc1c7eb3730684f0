"""Nothing lost: reruns replace only what bloomfront wrote; failures, kills and full disks
leave the output folder as it was and no staging folder behind."""

from __future__ import annotations

import errno
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv
from test_cli import assert_one_line_error, square_lake

import app._atomic
import app.export
from app._atomic import MANIFEST, Staging, atomic_path, partial_path
from app.cli import main

ROOT = Path(__file__).resolve().parents[1]
TINY = ["--cells", "40", "--duration", "1 h", "--size", "64x48", "--quiet"]


def run(tmp_path: Path, out: Path, *args: str) -> int:
    lake = tmp_path / "sq.geojson"
    if not lake.exists():
        square_lake(lake)
    return main(["run", "--lake", str(lake), "--out", str(out), *TINY, *args])


def listing(folder: Path) -> dict[str, bytes]:
    return {
        p.relative_to(folder).as_posix(): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def staging_folders(folder: Path) -> list[Path]:
    return [p for p in folder.glob(".bloomfront-*") if p.is_dir()]


def test_a_rerun_replaces_only_what_bloomfront_wrote(tmp_path, capsys):
    out = tmp_path / "out"
    assert run(tmp_path, out, "--frames", "3") == 0, capsys.readouterr().err
    assert (out / "frames" / "frame_0002.png").is_file()
    mine = {"frames/mine.png": b"my picture", "phi/notes.txt": b"mine", "notes.txt": b"mine"}
    for name, data in mine.items():
        (out / name).write_bytes(data)
    assert run(tmp_path, out, "--frames", "2") == 0, capsys.readouterr().err
    files = listing(out)
    for name, data in mine.items():
        assert files[name] == data
    # the earlier run's third frame is not written again: it goes, as it was bloomfront's
    assert "frames/frame_0002.png" not in files and "phi/phi_0002.vti" not in files
    assert "frames/frame_0001.png" in files and "phi/phi_0001.vti" in files
    owned = json.loads((out / MANIFEST).read_text())["files"]
    assert "frames/frame_0001.png" in owned and "area.csv" in owned
    assert not set(mine) & set(owned)
    assert staging_folders(out) == []


def test_a_folder_holding_files_it_did_not_write_is_refused(tmp_path, capsys):
    out = tmp_path / "out"
    (out / "frames").mkdir(parents=True)
    (out / "area.csv").write_text("my own table\n")
    (out / "frames" / "frame_0000.png").write_bytes(b"my own frame")
    before = listing(out)
    rc = run(tmp_path, out, "--frames", "2")
    assert rc == 1
    assert_one_line_error(capsys, rc, str(out), "bloomfront did not write", "--overwrite")
    assert listing(out) == before and staging_folders(out) == []
    assert run(tmp_path, out, "--frames", "2", "--overwrite") == 0, capsys.readouterr().err
    assert (out / "area.csv").read_text().startswith("time_s,")
    assert run(tmp_path, out, "--frames", "2") == 0  # now they are bloomfront's


def test_an_empty_out_is_a_command_line_mistake(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    rc = main(["run", "--out", "", *TINY])
    assert rc == 2
    assert_one_line_error(capsys, rc, "--out", "empty")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("where", ["option", "scenario"])
def test_a_movie_inside_frames_is_written_and_kept(tmp_path, capsys, where):
    out = tmp_path / "out"
    if where == "option":
        args = ["--movie", str(out / "frames" / "m.gif"), "--frames", "2"]
        movie = out / "frames" / "m.gif"
    else:
        scenario = tmp_path / "s.toml"
        lake = square_lake(tmp_path / "sq.geojson")
        scenario.write_text(
            f'duration = "1 h"\n[lake]\nfile = "{lake.as_posix()}"\n'
            '[output]\nframes = 2\nmovie = "phi/bloom.gif"\n'
        )
        args, movie = [str(scenario)], out / "phi" / "bloom.gif"
    for _ in range(2):  # and again, over the first run's
        assert run(tmp_path, out, *args) == 0, capsys.readouterr().err
        assert str(movie) in capsys.readouterr().out
        assert movie.stat().st_size > 0
        assert (
            movie.relative_to(out).as_posix() in json.loads((out / MANIFEST).read_text())["files"]
        )


def grid() -> pv.ImageData:
    image = pv.ImageData(dimensions=(20, 10, 1))
    image.point_data["phi"] = np.linspace(-1, 1, 200, dtype=np.float32)
    return image


def test_a_vtk_write_failure_raises_and_leaves_nothing(tmp_path, capfd):
    target = tmp_path / "phi_final.vti"
    os.symlink("/dev/full", partial_path(target))  # the disk is full when VTK writes
    with pytest.raises(OSError, match="No space left") as caught:
        app.export.write_image(target, grid())
    assert caught.value.errno == errno.ENOSPC and caught.value.filename == str(target)
    with pytest.raises(FileNotFoundError):
        app.export.write_image(tmp_path / "gone" / "x.vti", grid())
    assert list(tmp_path.iterdir()) == []
    out, err = capfd.readouterr()
    assert out == "" and err == ""  # VTK's error text went to the log, not the terminal
    app.export.write_image(target, grid())
    np.testing.assert_allclose(pv.read(target)["phi"], grid()["phi"])


def test_disk_full_at_the_last_file_says_free_space(tmp_path, monkeypatch, capfd):
    out = tmp_path / "out"
    assert run(tmp_path, out, "--frames", "2") == 0
    before = listing(out)
    capfd.readouterr()
    real = app.export.write_image

    def full_at_the_end(path, image):
        if Path(path).name == "phi_final.vti":
            os.symlink("/dev/full", partial_path(path))
        real(path, image)

    monkeypatch.setattr(app.export, "write_image", full_at_the_end)
    rc = run(tmp_path, out, "--frames", "2")
    out_text, err = capfd.readouterr()
    assert rc == 1 and out_text == ""
    (line,) = err.strip().splitlines()
    assert line.startswith("bloomfront: error: cannot write ")
    assert str(out / "phi_final.vti") in line and "No space left on device" in line
    assert "free some space" in line and ".bloomfront-" not in line
    assert listing(out) == before and staging_folders(out) == []


def dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_stale_staging_folders_of_dead_runs_are_removed(tmp_path):
    out = tmp_path / "out"
    host = socket.gethostname()
    owners = {"dead": dead_pid(), "alive": os.getpid()}
    for name, pid in owners.items():
        folder = out / f".bloomfront-{pid}-{name}"
        (folder / "phi").mkdir(parents=True)
        (folder / "phi" / "phi_0000.vti").write_text("left behind")
        (folder / ".owner").write_text(json.dumps({"host": host, "pid": pid}))
    (out / ".bloomfront-nobody").mkdir()  # no owner: not known to be ours, kept
    Staging(out).abort()
    names = sorted(p.name for p in out.iterdir())
    assert names == [f".bloomfront-{os.getpid()}-alive", ".bloomfront-nobody"]


def test_cleanup_on_a_read_only_file_system_keeps_the_first_error(tmp_path, monkeypatch):
    def read_only(self, missing_ok=False):
        raise OSError(errno.EROFS, "Read-only file system", str(self))

    monkeypatch.setattr(Path, "unlink", read_only)
    with pytest.raises(RuntimeError, match="the first error"), atomic_path(tmp_path / "a") as tmp:
        tmp.write_text("half")
        raise RuntimeError("the first error")
    app._atomic.remove_quietly(tmp_path / "a")  # never raises


def test_the_viewer_s_key_with_an_unwritable_folder_says_one_line(tmp_path, capsys):
    from test_render import make_case

    from app.viewer import Viewer

    blocker = tmp_path / "file.txt"
    blocker.write_text("not a folder")
    viewer = Viewer(make_case(), off_screen=True, screenshot_dir=blocker / "shots")
    try:
        viewer.press("s")
    finally:
        viewer.close()
    out, err = capsys.readouterr()
    assert out == ""
    (line,) = err.strip().splitlines()
    assert line.startswith("bloomfront: cannot save a screenshot into ")
    assert "file.txt" in line and "--out" in line
    assert blocker.read_text() == "not a folder"


def start(out: Path, lake: Path, frames: int) -> subprocess.Popen:
    args = [sys.executable, "-m", "app.cli", "run", "--lake", str(lake), "--out", str(out)]
    env = dict(os.environ, VTK_DEFAULT_OPENGL_WINDOW="vtkOSOpenGLRenderWindow")
    return subprocess.Popen(
        [*args, "--cells", "48", "--duration", "12 h", "--frames", str(frames)]
        + ["--size", "64x48", "--quiet"],
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def kill_midway(out: Path, lake: Path, sig: int) -> tuple[int, str]:
    """Start a long run, wait until it has written a few results, then send ``sig``."""
    child = start(out, lake, frames=400)
    deadline = time.monotonic() + 120
    while not any(out.glob(".bloomfront-*/phi/phi_0002.vti")):
        if child.poll() is not None or time.monotonic() > deadline:
            child.kill()
            pytest.fail(f"the run did not get midway: {child.communicate()}")
        time.sleep(0.05)
    child.send_signal(sig)
    _, err = child.communicate(timeout=60)
    return child.returncode, err


@pytest.mark.slow
def test_sigterm_and_sigkill_midway_then_a_second_run(tmp_path):
    out, lake = tmp_path / "out", square_lake(tmp_path / "sq.geojson")
    first = start(out, lake, frames=2)
    _, err = first.communicate(timeout=120)
    assert first.returncode == 0, err
    earlier = listing(out)

    rc, err = kill_midway(out, lake, signal.SIGTERM)
    assert rc == 143, err
    assert err.strip().splitlines() == [
        "bloomfront: terminated (SIGTERM); the output folder is as it was"
    ]
    assert listing(out) == earlier and staging_folders(out) == []

    rc, _ = kill_midway(out, lake, signal.SIGKILL)
    assert rc == -signal.SIGKILL
    assert len(staging_folders(out)) == 1  # a dead run's leftovers ...
    kept = {k: v for k, v in listing(out).items() if "/" not in k or k[0] != "."}
    assert kept == earlier

    second = start(out, lake, frames=3)
    _, err = second.communicate(timeout=120)
    assert second.returncode == 0, err
    assert staging_folders(out) == []  # ... removed by the next run
    assert (out / "frames" / "frame_0002.png").is_file()


def test_a_bad_movie_name_is_named_as_given_not_as_staged(tmp_path):
    from test_render import make_case

    from app.errors import AppError
    from app.run import run_case

    out = tmp_path / "out"
    with pytest.raises(AppError, match=r"movie '[^']*bloom\.avi': unknown format") as caught:
        run_case(make_case(), out, movie=tmp_path / "bloom.avi", quiet=True)
    assert ".bloomfront-" not in str(caught.value)
    assert not out.exists()


def test_a_read_only_output_folder_is_named_not_the_staging_folder(tmp_path, monkeypatch, capsys):
    out = tmp_path / "out"
    out.mkdir()

    def refused(prefix, dir):  # as mkdtemp fails in a folder without write permission
        raise PermissionError(errno.EACCES, "Permission denied", f"{dir}/{prefix}x1y2")

    monkeypatch.setattr(app._atomic.tempfile, "mkdtemp", refused)
    rc = run(tmp_path, out, "--frames", "2")
    line = assert_one_line_error(capsys, rc, f"cannot write {str(out)!r}", "Permission denied")
    assert ".bloomfront-" not in line and list(out.iterdir()) == []

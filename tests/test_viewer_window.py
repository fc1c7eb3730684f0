"""The viewer in a real X window (Xvfb), driven by key presses from xdotool.

The viewer runs in a subprocess with DISPLAY set and without VTK_DEFAULT_OPENGL_WINDOW, so
VTK opens an ordinary X window (vtkXOpenGLRenderWindow). Its ``s`` key writes the window's
picture, which is what the before/after comparisons read.
"""

from __future__ import annotations

import os
import re
import select
import shutil
import subprocess
import sys
import time
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
from test_render import bloom_mask

pytestmark = pytest.mark.display

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent

SCRIPT = """
import sys
sys.path.insert(0, {tests!r})
from test_render import make_case
from app.viewer import view
view(make_case(size=(320, 240), camera="top"))
print("viewer closed", flush=True)
"""


@pytest.fixture(scope="module")
def xserver():
    """A private Xvfb server on a display number it picks itself (-displayfd)."""
    if not (shutil.which("Xvfb") and shutil.which("xdotool")):
        pytest.skip("Xvfb and xdotool are needed for the window tests")
    read_end, write_end = os.pipe()
    server = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write_end), "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
        pass_fds=(write_end,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    os.close(write_end)
    try:
        ready, _, _ = select.select([read_end], [], [], 15.0)
        number = os.read(read_end, 64).decode().strip() if ready else ""
        if not number.isdigit():
            pytest.skip("Xvfb did not start")
        yield f":{number}"
    finally:
        os.close(read_end)
        server.terminate()
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()


class Window:
    """The viewer subprocess and its window, with xdotool to press keys in it."""

    def __init__(self, display: str, folder: Path, script: str = SCRIPT) -> None:
        self.display, self.folder = display, folder
        env = {k: v for k, v in os.environ.items() if k != "VTK_DEFAULT_OPENGL_WINDOW"}
        env.update(DISPLAY=display, PYTHONPATH=str(ROOT), PYTHONWARNINGS="error")
        text, script = script, folder / "run_viewer.py"
        script.write_text(text.format(tests=str(TESTS)))
        self.out = open(folder / "viewer.out", "w+")
        self.err = open(folder / "viewer.err", "w+")
        self.process = subprocess.Popen(
            [sys.executable, str(script)], cwd=folder, env=env, stdout=self.out, stderr=self.err
        )
        try:
            self.id = self._find_window(timeout=60)
            self.xdotool("windowfocus", "--sync", self.id)
        except BaseException:
            self.close()
            raise

    def _find_window(self, timeout: float) -> str:
        """Wait for the viewer's window (title "bloomfront: ..."); fail fast if it died."""
        env = dict(os.environ, DISPLAY=self.display)
        deadline = time.monotonic() + timeout
        while True:
            found = subprocess.run(
                ["xdotool", "search", "--name", "^bloomfront: "],
                env=env,
                capture_output=True,
                text=True,
                timeout=20,
            ).stdout.split()
            if found:
                return found[0]
            assert self.process.poll() is None, f"the viewer exited: {self.stderr()}"
            assert time.monotonic() < deadline, "no viewer window"
            time.sleep(0.1)

    def xdotool(self, *args: str, timeout: float = 20) -> str:
        env = dict(os.environ, DISPLAY=self.display)
        done = subprocess.run(
            ["xdotool", *args], env=env, capture_output=True, text=True, timeout=timeout
        )
        assert done.returncode == 0, f"xdotool {args}: {done.stderr}"
        return done.stdout

    def key(self, *keys: str) -> None:
        self.xdotool("key", "--delay", "60", *keys)

    def output(self) -> str:
        self.out.seek(0)
        return self.out.read()

    def screenshots(self) -> list[Path]:
        return [Path(p) for p in re.findall(r"screenshot saved to (.+)", self.output())]

    def screenshot(self) -> tuple[Path, np.ndarray]:
        """Press ``s`` and read the picture it saves."""
        before = len(self.screenshots())
        self.key("s")
        deadline = time.monotonic() + 30
        while len(self.screenshots()) == before:
            assert self.process.poll() is None, self.stderr()
            assert time.monotonic() < deadline, "no screenshot after pressing s"
            time.sleep(0.05)
        path = self.screenshots()[-1]
        return path, iio.imread(path)

    def stderr(self) -> str:
        self.err.seek(0)
        return self.err.read()

    def close(self) -> int:
        if self.out.closed:
            return self.process.returncode
        if self.process.poll() is None:
            try:
                self.key("q")
                self.process.wait(timeout=20)
            except (subprocess.TimeoutExpired, AssertionError):
                self.process.kill()
                self.process.wait()
        self.out.close()
        self.err.close()
        return self.process.returncode


@pytest.fixture
def window(xserver, tmp_path):
    w = Window(xserver, tmp_path)
    yield w
    w.close()


def test_keys_in_a_real_window(window, tmp_path):
    first_path, first = window.screenshot()
    assert first_path.parent == tmp_path and first_path.name.endswith("-0600.png")
    assert first.shape == (240, 320, 3)
    start = bloom_mask(first).sum()
    assert start > 100

    window.key("Right", "Right")
    later_path, later = window.screenshot()
    assert later_path.name.endswith("-0633.png")  # two output times of 1000 s later
    assert not np.array_equal(later, first)
    assert bloom_mask(later).sum() > 1.5 * start

    window.key("Left", "Left")
    back_path, back = window.screenshot()
    assert back_path.name == first_path.name.replace(".png", "-1.png")
    # the same state again (only the chart, now with more points, differs)
    assert abs(int(bloom_mask(back).sum()) - int(start)) <= 0.02 * start

    window.key("o")
    _, oblique = window.screenshot()
    assert not np.array_equal(oblique, back)
    assert bloom_mask(oblique).sum() > 50

    window.key("t", "space")  # play: 4 steps of 250 ms to the last output time
    deadline = time.monotonic() + 30
    while True:
        path, played = window.screenshot()
        if path.name.endswith("-0706.png") or time.monotonic() > deadline:
            break
        time.sleep(0.3)
    assert path.name.endswith("-0706.png"), f"playing did not reach the end: {path.name}"
    assert bloom_mask(played).sum() > bloom_mask(later).sum()

    assert window.close() == 0
    assert (tmp_path / "viewer.out").read_text().endswith("viewer closed\n")
    assert "Traceback" not in (tmp_path / "viewer.err").read_text()


@pytest.mark.slow
def test_vtk_keys_leave_the_scene_and_h_shows_the_help_in_a_real_window(window, tmp_path):
    _, first = window.screenshot()
    # VTK's wireframe, pick, fly-to, stereo, joystick and exit keys, PyVista's isometric view
    window.key("w", "p", "f", "3", "j", "e", "v", "b")
    _, after = window.screenshot()
    assert window.process.poll() is None  # `e` did not close the window
    assert np.abs(after.astype(int) - first).mean() < 0.5  # no wireframe, same camera
    assert bloom_mask(after).sum() == pytest.approx(bloom_mask(first).sum(), rel=0.02)

    window.key("h")
    _, helped = window.screenshot()
    middle = (slice(60, 180), slice(80, 240))
    paper = (helped[middle].min(axis=-1) > 225).mean()
    assert paper > 0.3 > (first[middle].min(axis=-1) > 225).mean()  # the help's white panel
    window.key("h", "End")
    path, last = window.screenshot()
    assert path.name.endswith("-0706.png")  # End computed to the last output time
    assert bloom_mask(last).sum() > bloom_mask(first).sum()
    assert window.close() == 0
    assert "Traceback" not in (tmp_path / "viewer.err").read_text()

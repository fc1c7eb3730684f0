"""Off-screen export: PNG frames, GIF and MP4 movies, determinism, nothing half-written."""

from __future__ import annotations

import subprocess
from pathlib import Path

import imageio.v3 as iio
import imageio_ffmpeg
import numpy as np
import pytest
from test_render import bloom_mask, make_case

from app.errors import AppError
from app.frames import PNG_COMPRESS_LEVEL, FrameWriter
from app.scene import Scene

pytestmark = pytest.mark.plotting

N = 4
STEP = 500.0


def export(folder: Path, movie: str | None = None, size=(320, 240), n: int = N) -> FrameWriter:
    """Render ``n`` frames of a growing patch into ``folder``/frames (and the movie)."""
    case = make_case(size=size)
    scene = Scene(case)
    try:
        with FrameWriter(scene, folder / "frames", movie=movie and folder / movie) as frames:
            for k in range(n):
                if k:
                    case.simulation.advance(STEP)
                frames.write(k)
    finally:
        scene.close()
    return frames


def mp4_frames(path: Path, size=(320, 240)) -> np.ndarray:
    """Decode an MP4 of frames ``size`` (w, h) to (n, h, w, 3) with imageio-ffmpeg's ffmpeg.

    (imageio_ffmpeg.read_frames leaves its pipes open once ffmpeg has exited, which
    filterwarnings=error turns into a failure.)
    """
    command = [imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-i", str(path)]
    command += ["-f", "rawvideo", "-pix_fmt", "rgb24", "-"]
    raw = subprocess.run(command, capture_output=True, check=True).stdout
    width, height = size
    return np.frombuffer(raw, np.uint8).reshape(-1, height, width, 3)


def leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob("*") if "partial" in p.name or p.name[0] == ".")


def test_frames_are_numbered_pngs_of_the_asked_size(tmp_path):
    frames = export(tmp_path)
    names = sorted(p.name for p in (tmp_path / "frames").iterdir())
    assert names == [f"frame_{k:04d}.png" for k in range(N)]
    assert frames.paths == [tmp_path / "frames" / name for name in names]
    images = [iio.imread(tmp_path / "frames" / name) for name in names]
    assert all(image.shape == (240, 320, 3) for image in images)
    counts = [bloom_mask(image).sum() for image in images]
    assert counts == sorted(counts) and counts[-1] > counts[0]
    assert leftovers(tmp_path) == []


def test_gif_has_every_frame(tmp_path):
    export(tmp_path, movie="bloom.gif")
    movie = iio.imread(tmp_path / "bloom.gif")
    assert movie.shape[0] == N and movie.shape[1:3] == (240, 320)
    first = iio.imread(tmp_path / "frames" / "frame_0000.png")
    # a palette of 256 colours: close to the frame, not equal
    assert np.abs(movie[0, ..., :3].astype(int) - first).mean() < 6
    assert leftovers(tmp_path) == []


def test_mp4_has_every_frame(tmp_path):
    export(tmp_path, movie="bloom.mp4")
    frames = mp4_frames(tmp_path / "bloom.mp4")
    assert len(frames) == N and frames[0].shape == (240, 320, 3)
    last = iio.imread(tmp_path / "frames" / f"frame_{N - 1:04d}.png")
    assert np.abs(frames[-1].astype(int) - last).mean() < 8
    assert leftovers(tmp_path) == []


def test_mp4_of_an_odd_size_is_padded_to_even(tmp_path):
    export(tmp_path, movie="odd.mp4", size=(161, 121), n=2)
    frames = mp4_frames(tmp_path / "odd.mp4", size=(162, 122))
    assert len(frames) == 2 and frames[0].shape == (122, 162, 3)
    assert iio.imread(tmp_path / "frames" / "frame_0000.png").shape == (121, 161, 3)


def test_same_input_same_files(tmp_path):
    export(tmp_path / "a", movie="bloom.gif")
    export(tmp_path / "b", movie="bloom.gif")
    for k in range(N):
        name = f"frames/frame_{k:04d}.png"
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    assert (tmp_path / "a/bloom.gif").read_bytes() == (tmp_path / "b/bloom.gif").read_bytes()


def test_same_input_same_mp4(tmp_path):
    export(tmp_path / "a", movie="bloom.mp4", n=2)
    export(tmp_path / "b", movie="bloom.mp4", n=2)
    a, b = mp4_frames(tmp_path / "a/bloom.mp4"), mp4_frames(tmp_path / "b/bloom.mp4")
    assert a.shape == b.shape and np.array_equal(a, b)


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_no_movie_left_when_the_export_fails(tmp_path, suffix):
    scene = Scene(make_case())
    try:
        with pytest.raises(RuntimeError, match="stop"):
            with FrameWriter(scene, tmp_path / "frames", movie=tmp_path / f"m{suffix}") as fw:
                fw.write(0)
                fw.write(1)
                raise RuntimeError("stop")
    finally:
        scene.close()
    assert not (tmp_path / f"m{suffix}").exists()
    assert leftovers(tmp_path) == []


def test_no_movie_left_when_a_frame_fails(tmp_path, monkeypatch):
    scene = Scene(make_case())
    calls = []

    def failing_screenshot():
        calls.append(1)
        if len(calls) == 2:
            raise OSError("disk full")
        return Scene.screenshot(scene)

    monkeypatch.setattr(scene, "screenshot", failing_screenshot)
    try:
        with pytest.raises(OSError, match="disk full"):
            with FrameWriter(scene, tmp_path / "frames", movie=tmp_path / "m.mp4") as fw:
                fw.write(0)
                fw.write(1)
    finally:
        scene.close()
    assert not (tmp_path / "m.mp4").exists()
    assert [p.name for p in (tmp_path / "frames").iterdir()] == ["frame_0000.png"]
    assert leftovers(tmp_path) == []


def test_no_frames_no_movie(tmp_path):
    scene = Scene(make_case())
    try:
        with FrameWriter(scene, tmp_path / "frames", movie=tmp_path / "m.gif"):
            pass
    finally:
        scene.close()
    assert not (tmp_path / "m.gif").exists()


def test_unknown_movie_format(tmp_path):
    scene = Scene(make_case())
    try:
        with pytest.raises(AppError, match=r"unknown format '\.avi'.*\.mp4 or \.gif"):
            FrameWriter(scene, tmp_path / "frames", movie=tmp_path / "m.avi")
        with pytest.raises(ValueError, match="fps"):
            FrameWriter(scene, tmp_path / "frames", fps=0)
    finally:
        scene.close()


def test_frames_folder_that_cannot_be_made(tmp_path):
    (tmp_path / "file").write_text("not a folder")
    scene = Scene(make_case())
    try:
        with pytest.raises(AppError, match="cannot create the output folder"):
            FrameWriter(scene, tmp_path / "file" / "frames")
    finally:
        scene.close()


def test_png_is_the_rendered_frame_bit_for_bit(tmp_path):
    """The PNG encoded in the background holds exactly the pixels that were rendered."""
    case = make_case()
    scene = Scene(case)
    try:
        with FrameWriter(scene, tmp_path / "frames") as frames:
            shown = []
            for k in range(2):
                if k:
                    case.simulation.advance(STEP)
                shown.append(frames.write(k))
                shown[-1] = shown[-1].copy()
    finally:
        scene.close()
    for k, frame in enumerate(shown):
        png = frames.frame_path(k)
        assert np.array_equal(iio.imread(png), frame)
        # the same bytes as a PNG written in the foreground at the same level
        assert png.read_bytes() == iio.imwrite(
            "<bytes>", frame, extension=".png", compress_level=PNG_COMPRESS_LEVEL
        )


def test_a_png_that_cannot_be_written_fails_the_export_by_its_name(tmp_path):
    (tmp_path / "frames" / "frame_0001.png").mkdir(parents=True)  # in the way of frame 1
    scene = Scene(make_case())
    try:
        with pytest.raises(OSError, match=r"frame_0001\.png") as error:
            with FrameWriter(scene, tmp_path / "frames", movie=tmp_path / "m.mp4") as fw:
                fw.write(0)
                fw.write(1)
                fw.write(2)  # frame 1's error, encoded while this one rendered
    finally:
        scene.close()
    assert "partial" not in str(error.value)
    assert not (tmp_path / "m.mp4").exists()
    assert (tmp_path / "frames" / "frame_0000.png").is_file()
    assert fw.paths == [tmp_path / "frames" / "frame_0000.png"]
    assert leftovers(tmp_path) == []


def test_the_last_png_error_is_raised_by_close(tmp_path):
    (tmp_path / "frames" / "frame_0000.png").mkdir(parents=True)
    scene = Scene(make_case())
    try:
        fw = FrameWriter(scene, tmp_path / "frames", movie=tmp_path / "m.gif")
        fw.write(0)
        with pytest.raises(OSError, match=r"frame_0000\.png"):
            fw.close()
    finally:
        scene.close()
    assert not (tmp_path / "m.gif").exists()
    assert leftovers(tmp_path) == []

"""Off-screen export: numbered PNG frames and an MP4 or GIF movie of a :class:`~app.scene.Scene`.

Every file is written under a temporary name in its folder and renamed when complete, so
an interrupted export leaves no half-written frame, and a failed one no movie. Each PNG is
encoded in a background thread while the next frame renders. The same
input gives the same frames: the scene's theme and window size are fixed and nothing
depends on the clock.
"""

from __future__ import annotations

import errno
import os
import shutil
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import TYPE_CHECKING

import imageio.v3 as iio
import imageio_ffmpeg
import numpy as np

from app._atomic import atomic_path, partial_path, remove_quietly
from app.errors import AppError

if TYPE_CHECKING:
    from app.scene import Scene

__all__ = ["MOVIE_SUFFIXES", "PNG_COMPRESS_LEVEL", "FrameWriter", "check_movie_name"]

MOVIE_SUFFIXES = (".mp4", ".gif")
#: zlib level of the PNG frames: 1 encodes about 3x faster than Pillow's default 6, for
#: files about 40 % larger (benchmarks/frames.py)
PNG_COMPRESS_LEVEL = 1


def _write_png(target: Path, frame: np.ndarray) -> Path:
    """Write ``frame`` as the PNG ``target`` through a temporary name; return ``target``.

    Raises
    ------
    OSError
        Naming ``target`` (not its temporary name), when it cannot be written.
    """
    try:
        with atomic_path(target) as tmp:
            iio.imwrite(tmp, frame, extension=".png", compress_level=PNG_COMPRESS_LEVEL)
    except OSError as err:
        raise OSError(err.errno, err.strerror or str(err), str(target)) from None
    return target


def _even(frame: np.ndarray) -> np.ndarray:
    """Pad ``frame`` to even width and height (H.264 in yuv420p needs both even)."""
    pad_h, pad_w = frame.shape[0] % 2, frame.shape[1] % 2
    if pad_h or pad_w:
        frame = np.pad(frame, ((0, pad_h), (0, pad_w), (0, 0)), mode="edge")
    return frame


class _Movie:
    """An MP4 (H.264 through imageio-ffmpeg) or GIF (through imageio) written frame by frame."""

    def __init__(self, target: Path, fps: float) -> None:
        self.target = target
        self.suffix = target.suffix.lower()
        self.tmp = partial_path(target)
        self.fps = float(fps)
        self.frames = 0
        self._writer = None

    def append(self, frame: np.ndarray) -> None:
        if self.suffix == ".mp4":
            frame = _even(frame)
            if self._writer is None:
                height, width = frame.shape[:2]
                self._writer = imageio_ffmpeg.write_frames(
                    str(self.tmp),
                    (width, height),
                    fps=self.fps,
                    codec="libx264",
                    quality=7,  # H.264 CRF 15: the thin front line stays sharp
                    pix_fmt_out="yuv420p",
                    macro_block_size=1,
                    ffmpeg_log_level="quiet",  # its failure is reported here, in one line
                    output_params=["-threads", "1", "-map_metadata", "-1"],
                )
                self._writer.send(None)
            try:
                self._writer.send(np.ascontiguousarray(frame))
            except OSError:  # ffmpeg stopped: its pipe broke
                raise self._failure() from None
        else:
            if self._writer is None:
                self._writer = iio.imopen(self.tmp, "w", plugin="pillow", extension=".gif")
            # quantized now, one byte a pixel, so a long GIF does not hold RGB frames: one
            # adaptive palette a frame (Pillow's median cut), which kept the bloom's texture
            # best (Floyd-Steinberg dithering or max-coverage palettes kept it less well)
            self._writer.write(frame, bits=8, duration=1000.0 / self.fps, loop=0)
        self.frames += 1

    def _close_writer(self) -> None:
        writer, self._writer = self._writer, None
        if writer is not None:
            writer.close()

    def _failure(self) -> OSError:
        """Return the error of a movie that ffmpeg could not write (a full disk, most likely)."""
        full = shutil.disk_usage(self.tmp.parent).free < 2**20
        number = errno.ENOSPC if full else errno.EIO
        reason = os.strerror(number) if full else "ffmpeg could not write the movie"
        return OSError(number, reason, str(self.target))

    def close(self) -> None:
        try:
            self._close_writer()
            if self.frames:
                if not (self.tmp.is_file() and self.tmp.stat().st_size > 0):
                    raise self._failure()
                os.replace(self.tmp, self.target)
        finally:
            remove_quietly(self.tmp)

    def abort(self) -> None:
        try:
            self._close_writer()
        except Exception:  # noqa: BLE001 - the movie is discarded anyway
            pass
        finally:
            remove_quietly(self.tmp)


def check_movie_name(movie: str | Path) -> Path:
    """Return ``movie`` as a path after checking that its suffix names a movie format.

    Raises
    ------
    AppError
        Naming ``movie``, when its suffix is not ``.mp4`` or ``.gif``.
    """
    path = Path(movie)
    if path.suffix.lower() not in MOVIE_SUFFIXES:
        raise AppError(
            f"movie {str(path)!r}: unknown format {path.suffix or '(no suffix)'!r}; "
            "use a .mp4 or .gif file name"
        )
    return path


class FrameWriter:
    """Render a scene to numbered PNG frames and, optionally, a movie.

    Each frame's PNG is encoded in a background thread while the next frame renders; an
    error writing it is raised by the next :meth:`write` or by :meth:`close`.

    Parameters
    ----------
    scene : Scene
        The scene to render; each :meth:`write` updates it from its simulation first.
    frames_dir : str or pathlib.Path
        Folder for ``frame_0000.png``, ``frame_0001.png``, ...; created if missing.
    movie : str or pathlib.Path, optional
        Movie file, ``.mp4`` (H.264) or ``.gif``, chosen by the suffix; written on
        :meth:`close`, removed if the export fails.
    fps : float, optional
        Frames per second of the movie.

    Examples
    --------
    >>> with FrameWriter(scene, "out/frames", movie="out/bloom.mp4") as frames:  # doctest: +SKIP
    ...     for k, t in enumerate(case.output_times):
    ...         case.simulation.advance(t - case.simulation.time)
    ...         frames.write(k)
    """

    def __init__(
        self,
        scene: Scene,
        frames_dir: str | Path,
        movie: str | Path | None = None,
        fps: float = 10,
    ) -> None:
        if not fps > 0:
            raise ValueError(f"fps must be > 0, not {fps!r}")
        self.scene = scene
        self.frames_dir = Path(frames_dir)
        self.movie_path = None if movie is None else check_movie_name(movie)
        for folder in (self.frames_dir,) + (
            () if self.movie_path is None else (self.movie_path.parent,)
        ):
            try:
                folder.mkdir(parents=True, exist_ok=True)
            except OSError as err:
                raise AppError(
                    f"cannot create the output folder {str(folder)!r}: "
                    f"{err.strerror or err}; choose a folder you can write to"
                ) from err
        self._movie = None if self.movie_path is None else _Movie(self.movie_path, fps)
        self.paths: list[Path] = []
        self._encoder = ThreadPoolExecutor(max_workers=1, thread_name_prefix="bloomfront-png")
        self._pending: Future[Path] | None = None

    def frame_path(self, index: int) -> Path:
        """Return the PNG path of frame ``index`` (``frame_0007.png``)."""
        return self.frames_dir / f"frame_{int(index):04d}.png"

    def write(self, index: int) -> np.ndarray:
        """Render the scene's current state, save it as frame ``index`` and add it to the movie.

        Parameters
        ----------
        index : int
            Frame number, used in the file name ``frame_{index:04d}.png``.

        Returns
        -------
        numpy.ndarray
            The frame, uint8 (height, width, 3).

        Raises
        ------
        OSError
            Naming the frame (or the movie), when it cannot be written; a frame's PNG
            error may be that of the frame before, encoded while this one rendered.
        """
        self.scene.update()
        frame = self.scene.screenshot()
        self._flush()
        # the frame is a fresh array, not read again here: the thread may encode it
        self._pending = self._encoder.submit(_write_png, self.frame_path(index), frame)
        if self._movie is not None:
            self._movie.append(frame)
        return frame

    def _flush(self) -> None:
        """Wait for the PNG being encoded; raise its error (the frame's final name)."""
        pending, self._pending = self._pending, None
        if pending is not None:
            self.paths.append(pending.result())

    def close(self) -> None:
        """Wait for the last PNG, then finish the movie (nothing if no frame).

        The movie's temporary file is renamed into place.

        Raises
        ------
        OSError
            Naming the frame or the movie that could not be written; the movie is then
            removed.
        """
        try:
            self._flush()
        except BaseException:
            self.abort()
            raise
        movie, self._movie = self._movie, None
        try:
            if movie is not None:
                movie.close()
        finally:
            self._encoder.shutdown()

    def abort(self) -> None:
        """Stop without a movie: the temporary movie file is removed, frames are kept.

        The PNG being encoded is finished first (or, if it fails, leaves nothing).
        """
        try:
            self._flush()
        except Exception:  # noqa: BLE001 - already failing: the first error is the one raised
            pass
        finally:
            self._encoder.shutdown()
            movie, self._movie = self._movie, None
            if movie is not None:
                movie.abort()

    def __enter__(self) -> FrameWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, *exc: object) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()

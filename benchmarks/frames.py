"""Time frame export against a baseline that renders one textured quad of the same size.

Run from the repository root::

    .venv/bin/python benchmarks/frames.py [--cells 1000] [--size 1280x960] [--frames 5]
        [--no-anti-aliasing]

It builds the built-in Taihu scenario (oblique camera, terrain, furniture) at ``--cells``
with the app's own code and prints, from one run, the median time per frame of

- the baseline: an off-screen plotter of the same size holding one quad textured with an
  RGBA image of the bloom texture's size, its texture's alpha rewritten before each render
  (as the bloom's is), rendered, read back and written as PNG;
- the app's frame: :meth:`app.scene.Scene.update` from the simulation, the render and read
  back (:meth:`~app.scene.Scene.screenshot`, with its anti-aliasing), and the PNG written as
  :class:`app.frames.FrameWriter` writes it; each part separately, and the anti-aliasing
  (:func:`app.render.antialias.smooth_edges`) on its own;
- the frame writer itself (:class:`app.frames.FrameWriter`), whose PNG is encoded in a
  background thread while the next frame renders: its wall time over the frames, the
  last PNG waited for, per frame.

The issue's target is at most 0.15 s a frame at 1280x960 and 1000 cells, PNG included.
Timings are medians over ``--frames`` frames (the machine may be shared); the simulation is
not advanced between frames, so only drawing is timed.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import tempfile
import time
import timeit
from pathlib import Path

import imageio.v3 as iio
import numpy as np

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkOSOpenGLRenderWindow")

import pyvista as pv  # noqa: E402 (after the window class is chosen)

from app.frames import PNG_COMPRESS_LEVEL, FrameWriter  # noqa: E402
from app.render.antialias import smooth_edges  # noqa: E402
from app.scenario import default_scenario, parse_size  # noqa: E402
from app.scene import Scene  # noqa: E402
from app.setup import build_case  # noqa: E402

PNG = {"compress_level": PNG_COMPRESS_LEVEL}  # as app.frames.FrameWriter writes them


def write_png(path: Path, frame: np.ndarray) -> float:
    """Write a PNG as the frame writer does; return the seconds it took."""
    start = time.perf_counter()
    iio.imwrite(path, frame, extension=".png", **PNG)
    return time.perf_counter() - start


def baseline(size: tuple[int, int], texels: tuple[int, int], frames: int, folder: Path):
    """Median seconds per frame of one textured quad: render + read back, and PNG."""
    plotter = pv.Plotter(off_screen=True, window_size=list(size))
    height, width = texels
    image = pv.ImageData(dimensions=(width, height, 1))
    rng = np.random.default_rng(0)
    image.point_data["rgba"] = rng.integers(0, 255, (width * height, 4), dtype=np.uint8)
    quad = pv.Plane(i_size=1.0, j_size=height / width, i_resolution=1, j_resolution=1)
    plotter.add_mesh(quad, texture=pv.Texture(image), lighting=False)
    plotter.view_xy()
    render, png = [], []
    rgba = image.point_data["rgba"]
    for k in range(frames):
        start = time.perf_counter()
        rgba[:, 3] = (k * 37) % 255  # the alpha rewritten, as the bloom's is
        rgba.Modified()
        plotter.render()
        frame = plotter.screenshot(return_img=True)
        render.append(time.perf_counter() - start)
        png.append(write_png(folder / "base.png", frame))
    plotter.close()
    return float(np.median(render)), float(np.median(png))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=1000)
    parser.add_argument("--size", default="1280x960")
    parser.add_argument("--frames", type=int, default=5)
    parser.add_argument(
        "--anti-aliasing",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="render.anti_aliasing (edges smoothed after the read-back); on by default",
    )
    args = parser.parse_args(argv)
    size = parse_size(args.size, "--size")
    scenario = default_scenario()
    scenario = dataclasses.replace(
        scenario,
        grid=dataclasses.replace(scenario.grid, cells=args.cells, spacing=None),
        render=dataclasses.replace(scenario.render, size=size, anti_aliasing=args.anti_aliasing),
    )
    case = build_case(scenario)
    with tempfile.TemporaryDirectory() as tmp, Scene(case) as scene:
        folder = Path(tmp)
        parts = {"update": [], "render": [], "png": []}
        smoothing = []
        for _ in range(args.frames):
            start = time.perf_counter()
            scene.update()
            parts["update"].append(time.perf_counter() - start)
            start = time.perf_counter()
            frame = scene.screenshot()
            parts["render"].append(time.perf_counter() - start)
            parts["png"].append(write_png(folder / "frame.png", frame))
            start = time.perf_counter()
            smooth_edges(frame)  # part of the render above when anti-aliasing is on
            smoothing.append(time.perf_counter() - start)
        app = {name: float(np.median(times)) for name, times in parts.items()}
        start = timeit.default_timer()
        with FrameWriter(scene, folder / "writer") as writer:
            for k in range(args.frames):
                writer.write(k)
        pipelined = (timeit.default_timer() - start) / args.frames
        base_render, base_png = baseline(size, scene.bloom.shape, args.frames, folder)
    ny, nx = case.domain.shape
    total, base = sum(app.values()), base_render + base_png
    print(
        f"grid {nx} x {ny} nodes, frames {size[0]}x{size[1]}, texture "
        f"{scene.bloom.shape[1]}x{scene.bloom.shape[0]}, median of {args.frames} frames, "
        f"anti-aliasing {'on' if args.anti_aliasing else 'off'}"
    )
    print(
        f"baseline (one textured quad): render {base_render:.3f} s + PNG {base_png:.3f} s "
        f"= {base:.3f} s a frame"
    )
    print(
        f"bloomfront: update {app['update']:.3f} s + render {app['render']:.3f} s + PNG "
        f"{app['png']:.3f} s = {total:.3f} s a frame ({total / base:.1f}x the baseline; "
        "target <= 0.15 s)"
    )
    print(f"anti-aliasing (smooth_edges) alone: {float(np.median(smoothing)):.3f} s a frame")
    print(
        f"frame writer, PNG in the background: {pipelined:.3f} s a frame, PNG included "
        f"({pipelined / base:.1f}x the baseline; target <= 0.15 s)"
    )


if __name__ == "__main__":
    main()

"""Anti-aliasing of frames (app.render.antialias) and the bloom texture in a GIF."""

from __future__ import annotations

import dataclasses

import imageio.v3 as iio
import numpy as np
import pytest
from scipy import ndimage
from test_render import bloom_mask, make_case
from test_render_front import front_rgb
from test_render_shore import shore_case

from app.frames import FrameWriter
from app.render.antialias import smooth_edges
from app.scene import SHORE_RGB, Scene

pytestmark = pytest.mark.plotting

DARK, LIGHT = np.array([30, 60, 120]), np.array([200, 180, 130])


def half_plane(slope: float, size: int = 64, samples: int = 16):
    """A dark half plane below the line y = 20 + slope * x, aliased and its true coverage.

    Returns the aliased picture (each pixel the colour at its centre) and the share of
    each pixel under the line, from ``samples`` x ``samples`` points a pixel.
    """
    sub = (np.arange(samples) + 0.5) / samples
    ys = (np.arange(size)[:, None] + sub[None, :]).ravel()
    xs = (np.arange(size)[:, None] + sub[None, :]).ravel()
    below = ys[:, None] > 20 + slope * xs[None, :]
    cover = below.reshape(size, samples, size, samples).mean(axis=(1, 3))
    centre = (np.arange(size)[:, None] + 0.5) > 20 + slope * (np.arange(size)[None, :] + 0.5)
    image = np.where(centre[..., None], DARK, LIGHT).astype(np.uint8)
    return image, cover


@pytest.mark.parametrize("slope", [0.1, 0.35, 0.7, 1.6])
def test_a_straight_edge_gets_the_shares_of_its_pixels(slope):
    image, cover = half_plane(slope)
    smooth = smooth_edges(image)
    # the share of dark in each pixel, read back from its colour
    share = (smooth[..., 2].astype(float) - LIGHT[2]) / (DARK[2] - LIGHT[2])
    aliased = (image[..., 2].astype(float) - LIGHT[2]) / (DARK[2] - LIGHT[2])
    edge = (cover > 0) & (cover < 1)
    mixed = (share > 0.02) & (share < 0.98)
    assert mixed.sum() > 0.5 * edge.sum()  # the stair steps are blended
    assert np.abs(share - cover)[edge].mean() < 0.6 * np.abs(aliased - cover)[edge].mean()
    # nothing changes more than a pixel from the edge
    near = ndimage.binary_dilation(edge, iterations=1)
    assert np.array_equal(smooth[~near], image[~near])


def test_axis_aligned_edges_and_flat_areas_stay_as_they_are():
    image = np.full((40, 50, 3), LIGHT, dtype=np.uint8)
    image[10:30, 12:40] = DARK
    smooth = smooth_edges(image)
    # the straight sides, away from the corners, keep their colours within 5 % of the contrast
    change = np.abs(smooth[12:28].astype(int) - image[12:28]).max()
    assert change <= 0.05 * np.abs(DARK - LIGHT).max()
    assert np.array_equal(smooth[:8], image[:8])
    assert smooth_edges(np.full((8, 8, 3), 77, np.uint8)).tolist() == [[[77] * 3] * 8] * 8


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"image": np.zeros((4, 4), np.uint8)}, "uint8 \\(height, width, 3\\)"),
        ({"image": np.zeros((4, 4, 3), float)}, "uint8"),
        ({"image": np.zeros((4, 4, 3), np.uint8), "search": 0}, "search"),
        ({"image": np.zeros((4, 4, 3), np.uint8), "subpixel": 2.0}, "subpixel"),
    ],
)
def test_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        smooth_edges(**kwargs)


def frames_with_and_without_aa(case):
    pictures = {}
    for smooth in (True, False):
        render = dataclasses.replace(case.render, anti_aliasing=smooth)
        with Scene(dataclasses.replace(case, render=render)) as scene:
            scene.update()
            pictures[smooth] = scene.screenshot()
    return pictures[True], pictures[False]


def test_frames_have_mixed_shore_pixels_that_plain_frames_lack():
    smooth, plain = frames_with_and_without_aa(shore_case(size=(480, 360)))
    shore = np.abs(plain.astype(int) - np.array(SHORE_RGB) * 255).sum(-1) < 20
    assert shore.sum() > 200
    band = ndimage.binary_dilation(shore, iterations=2)

    def mixed(image):  # neither the shore's colour nor any colour of the plain frame's band
        plain_colours = {tuple(c) for c in plain[band]}
        return sum(tuple(c) not in plain_colours for c in image[band])

    assert mixed(plain) == 0
    assert mixed(smooth) > 0.3 * shore.sum()
    # away from edges the frames are the same
    changed = (smooth != plain).any(-1)
    assert changed.mean() < 0.1


def test_anti_aliasing_neither_moves_nor_widens_the_front():
    case = make_case(size=(480, 360))
    case.simulation.advance(1000.0)
    smooth, plain = frames_with_and_without_aa(case)
    line, line_aa = front_rgb(plain), front_rgb(smooth)
    assert line.sum() > 100
    # every pixel still looking like the front is within a pixel of the plain line
    assert not (line_aa & ~ndimage.binary_dilation(line, iterations=1)).any()
    assert line_aa.sum() <= line.sum()
    # and the line is still there, about as long
    assert (line_aa & line).sum() > 0.6 * line.sum()


def test_a_gif_keeps_the_bloom_texture(tmp_path):
    case = make_case(size=(480, 360))
    case.simulation.advance(1500.0)
    with Scene(case) as scene, FrameWriter(scene, tmp_path / "f", movie=tmp_path / "m.gif") as w:
        w.write(0)
        case.simulation.advance(300.0)
        w.write(1)
    gif = iio.imread(tmp_path / "m.gif", index=None)[..., :3]
    assert len(gif) == 2
    for k, shown in enumerate(gif):
        png = iio.imread(w.frame_path(k))
        inside = ndimage.binary_erosion(bloom_mask(png), iterations=2)
        assert inside.sum() > 2000
        greens = len(np.unique(shown[inside], axis=0))
        assert greens > 30  # of the PNG's hundreds; a flat fill would have one or two
        # the GIF's greens follow the texture's light and dark, not a flat fill
        r = np.corrcoef(shown[inside][:, 1].astype(float), png[inside][:, 1])[0, 1]
        assert r > 0.95

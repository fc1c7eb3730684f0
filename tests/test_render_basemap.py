"""A lake from a picture: the picture itself is draped under the bloom, as the paper does."""

from __future__ import annotations

import imageio.v3 as iio
import numpy as np
import pytest

from app.scenario import load_scenario
from app.scene import Scene
from app.setup import build_case

pytestmark = pytest.mark.plotting

#: A 90 x 90 picture of 0.001 degree pixels: a blue lake on land of four colours.
WEST, NORTH, STEP = 120.0, 31.09, 0.001
QUARTERS = {
    (0, 0): (200, 110, 40),
    (0, 1): (230, 210, 60),
    (1, 0): (150, 60, 150),
    (1, 1): (60, 60, 60),
}


def picture(tmp_path):
    yy, xx = np.mgrid[0:90, 0:90]
    pixels = np.zeros((90, 90, 3), np.uint8)
    for (top, left), colour in QUARTERS.items():
        pixels[((yy >= 45) == bool(top)) & ((xx >= 45) == bool(left))] = colour
    pixels[np.hypot(xx - 44.5, yy - 44.5) < 30] = (25, 55, 130)
    iio.imwrite(tmp_path / "lake.png", pixels)
    (tmp_path / "lake.pgw").write_text(f"{STEP}\n0\n0\n{-STEP}\n{WEST}\n{NORTH}\n")
    return pixels


def image_case(tmp_path, extra=""):
    (tmp_path / "s.toml").write_text(
        'duration = "1 h"\n[lake]\nimage = "lake.png"\n[grid]\ncells = 60\n'
        '[[seeds]]\nlon = 120.045\nlat = 31.045\nradius = "500 m"\n'
        '[render]\nsize = "320x240"\ncamera = "top"\nfurniture = false\n' + extra
    )
    return build_case(load_scenario(tmp_path / "s.toml"))


def on_screen(scene, x, y):
    """Pixel (row, col) of the screenshot at which the ground point (x, y) is drawn."""
    renderer = scene.plotter.renderer
    renderer.SetWorldPoint(x, y, 0.0, 1.0)
    renderer.WorldToDisplay()
    px, py, _ = renderer.GetDisplayPoint()
    return scene.case.render.size[1] - 1 - round(py), round(px)


def test_the_picture_is_draped_under_the_bloom(tmp_path):
    pixels = picture(tmp_path)
    case = image_case(tmp_path)
    rgb, extent = case.basemap
    assert rgb.dtype == np.uint8 and rgb.shape[2] == 3 and extent[0] < extent[1]
    with Scene(case) as scene:
        frame = scene.screenshot()
        assert "basemap" in scene.plotter.actors and "land" not in scene.plotter.actors
        for row, col in [(8, 8), (8, 81), (81, 8), (81, 81), (20, 70)]:  # land, each quarter
            lon, lat = WEST + STEP * col, NORTH - STEP * row
            x, y = case.projection.forward(lon, lat)
            r, c = on_screen(scene, float(x), float(y))
            # the picture's colour, not the flat land's (SSAA and texels blend a little)
            np.testing.assert_allclose(frame[r, c], pixels[row, col], atol=12)
        # the bloom is drawn over the picture: its centre is neither the lake's blue ...
        x, y = case.projection.forward(120.045, 31.045)
        r, c = on_screen(scene, float(x), float(y))
        assert np.abs(frame[r, c].astype(int) - (25, 55, 130)).max() > 30
        # ... and open water away from it is the picture's own
        x, y = case.projection.forward(120.025, 31.06)
        r, c = on_screen(scene, float(x), float(y))
        np.testing.assert_allclose(frame[r, c], (25, 55, 130), atol=12)


def test_a_picture_without_world_file_covers_the_grid(tmp_path):
    pixels = picture(tmp_path)
    (tmp_path / "lake.pgw").unlink()
    (tmp_path / "s.toml").write_text(
        'duration = "1 h"\n[lake]\nimage = "lake.png"\nwidth = "9 km"\n[grid]\ncells = 60\n'
    )
    case = build_case(load_scenario(tmp_path / "s.toml"))
    rgb, (x0, x1, y0, y1) = case.basemap
    # the picture as it is, north up (row 0 south), over the grid's cells' outer edges
    np.testing.assert_array_equal(rgb, pixels[::-1])
    ny, nx = case.domain.shape
    assert x1 - x0 == pytest.approx(nx * case.domain.spacing[0])
    assert y1 - y0 == pytest.approx(ny * case.domain.spacing[1])


def test_an_outline_lake_has_no_picture():
    from app.cli import build_parser, scenario_from_args

    args = ["run", "--lake-at", "120.2,31.2", "--cells", "40", "--duration", "1 h"]
    assert build_case(scenario_from_args(build_parser().parse_args(args))).basemap is None


@pytest.mark.parametrize("dtype", [np.float32, np.uint16])
def test_a_picture_of_another_type_is_stretched_not_cast(dtype):
    import gis
    import solver
    from app.setup import picture_on_grid

    # a one-band picture, water 0.1 and land 0.9 (a float GeoTIFF): cast, both are black
    values = np.where(np.arange(40)[None, :] < 20, 0.1, 0.9) * np.ones((30, 1))
    values = (values * 1000).astype(dtype) if dtype is np.uint16 else values.astype(dtype)
    image = gis.GeoImage(values, transform=(STEP, 0.0, 0.0, -STEP, WEST, NORTH))
    projection = gis.Projection(WEST + 20 * STEP, NORTH - 15 * STEP)
    x0, y0 = projection.forward(WEST + 2 * STEP, NORTH - 28 * STEP)
    domain = solver.Domain(np.zeros((24, 32), bool), (100.0, 100.0), (float(x0), float(y0)))
    rgb, _ = picture_on_grid(image, domain, projection)
    assert rgb.dtype == np.uint8 and rgb.shape[2] == 3
    assert np.all(rgb[..., 0] == rgb[..., 2])  # grey
    assert set(np.unique(rgb)) == {0, 255}  # the picture's two values, lowest to highest
    assert rgb[:, 0].max() == 0 and rgb[:, -1].min() == 255  # water west, land east

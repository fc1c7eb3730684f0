"""The scene, off-screen with OSMesa: numbers first (texture, front, caption), then pixels."""

from __future__ import annotations

from datetime import datetime

import numpy as np
import pytest
import pyvista as pv

import solver
from app.case import Case
from app.scenario import RenderSpec
from app.scene import Scene, caption

pytestmark = pytest.mark.plotting

DX = 100.0
NX, NY = 100, 75
CENTRE = (4000.0, 3400.0)
RADIUS = 800.0
GROWTH = 0.5  # m/s: the front moves 5 cells in 1000 s


def _lake_solid() -> np.ndarray:
    """An elliptic lake with a round island, land around it."""
    j, i = np.mgrid[0:NY, 0:NX]
    solid = ((i - NX / 2) / (NX * 0.45)) ** 2 + ((j - NY / 2) / (NY * 0.45)) ** 2 > 1
    solid |= np.hypot(i - 70, j - 45) < 5
    return solid


def make_case(camera: str = "top", size=(320, 240), radius: float | None = RADIUS) -> Case:
    """The test lake with one round patch (none if ``radius`` is None), growing."""
    solid = _lake_solid()
    domain = solver.Domain(solid, DX)
    if radius is None:
        phi0 = np.full(domain.shape, 10 * DX)
    else:
        phi0 = solver.seeds_to_phi(domain, [(*CENTRE, radius)])
    sim = solver.Simulation(domain, phi0, growth=GROWTH)
    return Case(
        name="test lake",
        simulation=sim,
        projection=None,
        lake_area_m2=float(np.count_nonzero(~solid)) * DX * DX,
        output_times=np.linspace(0.0, 4000.0, 5),
        start=datetime(2024, 7, 1, 6, 0),
        render=RenderSpec(size=size, camera=camera),
    )


@pytest.fixture
def scene():
    s = Scene(make_case())
    yield s
    s.close()


def node_xy() -> tuple[np.ndarray, np.ndarray]:
    return np.meshgrid(np.arange(NX) * DX, np.arange(NY) * DX)


# -- numbers ---------------------------------------------------------------------------------


def test_texture_alpha_is_zero_where_phi_positive_and_on_land(scene):
    sim = scene.case.simulation
    k = scene.bloom.upsample
    alpha = scene.bloom.rgba[::k, ::k, 3]  # the texels on the grid's nodes
    assert alpha.shape == sim.phi.shape
    solid = scene.case.domain.solid
    assert np.all(alpha[sim.phi > 0] == 0)
    assert np.all(alpha[solid] == 0)
    assert np.all(alpha[(sim.phi <= 0) & ~solid] > 0)
    # a soft edge: partial alpha next to the front, full opacity deep inside
    full = round(255 * scene.case.render.bloom_opacity)
    assert alpha.max() == full
    assert np.any((alpha > 0) & (alpha < full))


def test_texture_alpha_between_nodes_follows_interpolated_phi(scene):
    sim = scene.case.simulation
    at = scene.bloom.phi_at_texels(sim.phi)
    alpha = scene.bloom.rgba[..., 3]
    land = scene.bloom.phi_at_texels(scene.case.domain.solid.astype(float)) > 0.5
    assert np.all(alpha[at > 0] == 0)
    assert np.all(alpha[(at <= -scene.bloom.feather) & ~land] == alpha.max())


def test_texture_colour_is_tinted_algae(scene):
    rgb = scene.bloom.rgba[..., :3].reshape(-1, 3).astype(float)
    mean = rgb.mean(axis=0) / 255
    assert mean[1] > mean[0] > mean[2]
    assert np.allclose(mean, scene.case.render.bloom_color, atol=0.12)
    assert rgb[:, 1].std() > 5  # a texture, not a flat colour


def test_texture_is_deterministic():
    a, b = Scene(make_case()), Scene(make_case())
    try:
        assert np.array_equal(a.bloom.rgba, b.bloom.rgba)
    finally:
        a.close()
        b.close()


def test_front_is_the_circle(scene):
    front = scene.front
    assert front.n_points > 0
    assert front.n_lines > 0 or front.n_cells > 0
    x0, x1, y0, y1, z0, z1 = front.bounds
    assert abs((x1 - x0) / 2 - RADIUS) < DX
    assert abs((y1 - y0) / 2 - RADIUS) < DX
    assert abs((x0 + x1) / 2 - CENTRE[0]) < DX
    r = np.hypot(front.points[:, 0] - CENTRE[0], front.points[:, 1] - CENTRE[1])
    assert np.all(np.abs(r - RADIUS) < DX)
    assert z0 == z1 > 0  # above the water


def test_update_changes_actors_in_place(scene):
    plotter = scene.plotter
    actors = dict(plotter.actors)
    front, texture = scene.front, scene.texture
    image, n_before = texture.GetInput(), scene.front.n_points
    scene.case.simulation.advance(1000.0)
    scene.update()
    assert dict(plotter.actors) == actors
    assert scene.front is front and scene.texture is texture and texture.GetInput() is image
    assert scene.front.n_points > n_before
    x0, x1 = scene.front.bounds[:2]
    assert abs((x1 - x0) / 2 - (RADIUS + GROWTH * 1000.0)) < DX


def test_update_from_a_given_state(scene):
    x, y = node_xy()
    phi = np.hypot(x - 3000.0, y - 3000.0) - 500.0
    scene.update(phi=phi, time=3600.0)
    x0, x1 = scene.front.bounds[:2]
    assert abs((x0 + x1) / 2 - 3000.0) < DX and abs((x1 - x0) / 2 - 500.0) < DX
    assert scene.time == 3600.0
    assert scene.area_m2 == pytest.approx(np.pi * 500.0**2, rel=0.1)


def test_caption_has_date_and_area():
    case = make_case()
    text = caption(case, 3 * 3600.0 + 60.0, 2.5e6)
    percent = 100 * 2.5e6 / case.lake_area_m2
    assert "2024-07-01 09:01" in text
    assert "2.50 km\u00b2" in text
    assert f"{percent:.1f} % of the lake" in text


def test_scene_text_shows_the_simulation(scene):
    scene.case.simulation.advance(1800.0)
    scene.update()
    assert "2024-07-01 06:30" in scene._text.input


def test_bad_camera_preset(scene):
    with pytest.raises(ValueError, match="camera preset"):
        scene.set_camera("side")


def test_window_size_and_screenshot(scene):
    image = scene.screenshot()
    assert image.shape == (240, 320, 3) and image.dtype == np.uint8


# -- pixels ----------------------------------------------------------------------------------


def bloom_mask(image: np.ndarray) -> np.ndarray:
    """Pixels of the bloom's green (the land is sand, the water blue, the front yellow)."""
    r, g, b = (image[..., c].astype(int) for c in range(3))
    return (g > r + 25) & (g > b + 25)


def to_pixels(scene: Scene, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows and columns of the screenshot where world points (n, 3) land."""
    renderer = scene.plotter.renderer
    height = scene.plotter.window_size[1]
    coord = pv._vtk.vtkCoordinate()
    coord.SetCoordinateSystemToWorld()
    rows, cols = [], []
    for p in points:
        coord.SetValue(*map(float, p))
        x, y = coord.GetComputedDoubleDisplayValue(renderer)
        rows.append(int(round(height - 1 - y)))
        cols.append(int(round(x)))
    return np.array(rows), np.array(cols)


def sample(scene: Scene, image: np.ndarray, mask: np.ndarray, step: int = 3) -> np.ndarray:
    """The image's pixels over the grid nodes selected by ``mask`` (every ``step``-th)."""
    x, y = node_xy()
    sel = np.zeros_like(mask)
    sel[::step, ::step] = True
    sel &= mask
    points = np.column_stack([x[sel], y[sel], np.zeros(sel.sum())])
    rows, cols = to_pixels(scene, points)
    h, w = image.shape[:2]
    inside = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
    return image[rows[inside], cols[inside]]


def regions(scene: Scene):
    sim = scene.case.simulation
    solid = scene.case.domain.solid
    bloom = (sim.phi <= -1.5 * DX) & ~solid
    clear = (sim.phi > 1.5 * DX) & ~solid
    # land well away from the shore (the shoreline is drawn between nodes)
    land = solid.copy()
    for axis in (0, 1):
        for shift in (-1, 1):
            land &= np.roll(solid, shift, axis=axis)
    return bloom, clear, land


def test_top_view_bloom_is_over_water_where_phi_negative(scene):
    image = scene.screenshot()
    bloom, clear, land = regions(scene)
    assert bloom.sum() > 20 and clear.sum() > 20 and land.sum() > 20
    assert bloom_mask(sample(scene, image, bloom)[None])[0].mean() > 0.95
    assert not bloom_mask(sample(scene, image, clear)[None]).any()
    assert not bloom_mask(sample(scene, image, land)[None]).any()


def test_bloom_pixels_grow_between_frames(scene):
    first = bloom_mask(scene.screenshot()).sum()
    scene.case.simulation.advance(1000.0)
    scene.update()
    second = bloom_mask(scene.screenshot()).sum()
    assert first > 100
    # the disc's radius grows from 8 to 13 cells: its area by (13/8)^2 ~ 2.6
    assert second > 2.0 * first


def test_no_bloom_no_green():
    s = Scene(make_case(radius=None))
    try:
        assert s.front.n_points == 0
        s.plotter.actors["furniture legend"].VisibilityOff()  # its bloom swatch is green
        assert not bloom_mask(s.screenshot()).any()
        assert "0.00 km" in s._text.input
    finally:
        s.close()


def test_oblique_view_shows_the_bloom():
    s = Scene(make_case(camera="oblique"))
    try:
        oblique = s.screenshot()
        s.set_camera("top")
        top = s.screenshot()
        assert s.camera == "top"
        assert bloom_mask(oblique).sum() > 100
        assert not np.array_equal(oblique, top)
    finally:
        s.close()


def test_same_input_same_pixels():
    images = []
    for _ in range(2):
        s = Scene(make_case(camera="oblique"))
        images.append(s.screenshot())
        s.close()
    assert np.array_equal(images[0], images[1])


def make_terrain(case: Case) -> pv.DataSet:
    """Hills on the land (up to 300 m), the lake bed below the water, as an ImageData."""
    domain = case.domain
    x, y = node_xy()
    hills = 300.0 * (0.5 + 0.5 * np.sin(x / 1500.0) * np.cos(y / 1100.0))
    height = np.where(domain.solid, 20.0 + hills, -5.0)
    terrain = pv.ImageData(dimensions=(NX, NY, 1), spacing=(DX, DX, 1.0))
    points = terrain.points.copy()
    points[:, 2] = height.ravel()
    grid = terrain.cast_to_structured_grid()
    grid.points = points
    return grid


def test_terrain_is_drawn_exaggerated_and_coloured_by_height():
    case = make_case()
    case.terrain = make_terrain(case)
    s = Scene(case)
    try:
        assert "terrain" in s.plotter.actors and "land" not in s.plotter.actors
        mesh = s.plotter.actors["terrain"].mapper.dataset
        top = case.terrain.bounds[5]
        assert mesh.bounds[5] == pytest.approx(top * case.render.vertical_exaggeration)
        assert mesh.bounds[4] < 0  # the lake bed stays under the water
        sides = s.plotter.actors["terrain_sides"].mapper.dataset
        assert sides.n_cells > 0 and sides.bounds[4] < 0 < sides.bounds[5]
        rgb = mesh.point_data["rgb"]
        assert len(np.unique(rgb, axis=0)) > 10  # a colour map, not one colour
        image = s.screenshot()
        bloom, clear, land = regions(s)
        assert bloom_mask(sample(s, image, bloom)[None])[0].mean() > 0.95
        assert not bloom_mask(sample(s, image, land)[None]).any()
        s.set_camera("oblique")
        assert bloom_mask(s.screenshot()).sum() > 50
    finally:
        s.close()


def test_caption_names_the_time_zone_of_an_aware_start():
    from dataclasses import replace
    from datetime import timedelta, timezone

    case = make_case()
    case = replace(case, start=datetime(2021, 5, 30, 8, 0, tzinfo=timezone(timedelta(hours=8))))
    assert "2021-05-30 09:00 UTC+08:00" in caption(case, 3600.0, 0.0)


def test_a_terrain_finer_than_the_frame_is_drawn_coarser():
    case = make_case(size=(160, 120))  # 19,200 pixels: at most 4,800 terrain nodes drawn
    case.terrain = make_terrain(case)  # 100 x 75 = 7,500 nodes
    s = Scene(case)
    try:
        mesh = s.plotter.actors["terrain"].mapper.dataset
        assert mesh.n_points <= 160 * 120 // 4
        assert np.allclose(mesh.bounds[:4], case.terrain.bounds[:4])  # the same extent
        image = s.screenshot()
        bloom, clear, land = regions(s)
        assert bloom_mask(sample(s, image, bloom)[None])[0].mean() > 0.9
    finally:
        s.close()

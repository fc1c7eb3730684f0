"""Terrain and framing: flat land by default, a hillshaded DEM, NODATA filled without streaks."""

from __future__ import annotations

import tomllib

import numpy as np
import pytest
import pyvista as pv
from scipy import ndimage
from test_render_shore import shore_case

from app.scenario import parse_scenario
from app.scene import Scene, hillshade
from app.setup import make_terrain
from gis.terrain import fill_missing

pytestmark = pytest.mark.plotting


def roughness(z: np.ndarray, where: np.ndarray) -> float:
    """The largest second difference along x or y at the cells ``where``."""
    second = np.zeros_like(z)
    second[1:-1] = np.abs(z[2:] - 2 * z[1:-1] + z[:-2])
    second[:, 1:-1] = np.maximum(second[:, 1:-1], np.abs(z[:, 2:] - 2 * z[:, 1:-1] + z[:, :-2]))
    inner = np.zeros_like(where)
    inner[1:-1, 1:-1] = where[1:-1, 1:-1]
    return float(second[inner].max())


def test_a_nodata_corner_is_filled_smoothly_not_in_streaks():
    y, x = np.mgrid[0:120, 0:90].astype(float)
    z = 100.0 + 10.0 * np.sin(x / 9.0) * np.cos(y / 7.0) + 0.3 * x
    valid = x + y > 70  # the NODATA corner: a triangle in the south-west
    filled = fill_missing(np.where(valid, z, -9999.0), valid)
    assert np.array_equal(filled[valid], z[valid])
    assert z[valid].min() - 1 < filled[~valid].min() <= filled[~valid].max() < z[valid].max()
    _, (jj, ii) = ndimage.distance_transform_edt(~valid, return_indices=True)
    nearest = z[jj, ii]  # the old fill: each edge value smeared in a straight line
    assert roughness(filled, ~valid) < 0.5 * roughness(nearest, ~valid)


def test_hillshade_is_lit_from_the_north_west():
    def plane(east: float, north: float) -> pv.PolyData:
        grid = pv.Plane(i_resolution=4, j_resolution=4).triangulate()
        points = grid.points.copy()
        points[:, 2] = east * points[:, 0] + north * points[:, 1]
        grid.points = points
        return grid

    flat = hillshade(plane(0.0, 0.0))
    assert np.allclose(flat, np.sin(np.radians(45.0)))
    facing = hillshade(plane(0.7071, -0.7071))  # rising to the south-east: faces the light
    away = hillshade(plane(-0.7071, 0.7071))  # rising to the north-west: faces away
    assert facing.mean() > 0.95 and away.mean() < flat.mean() - 0.3


def scenario_text(extra: str) -> str:
    return f'duration = "1 h"\n[lake]\nlake_at = [120.2, 31.2]\n[grid]\ncells = 40\n{extra}'


def test_no_dem_is_flat_land_unless_a_relief_height_is_asked_for():
    from app.setup import lake_grid

    plain = parse_scenario(tomllib.loads(scenario_text("")), source="t.toml")
    domain, projection, _ = lake_grid(plain)
    assert plain.terrain.height == 0
    assert make_terrain(plain, domain, projection) is None
    hills = parse_scenario(
        tomllib.loads(scenario_text('[terrain]\nheight = "40 m"\n')), source="t.toml"
    )
    relief = make_terrain(hills, domain, projection)
    assert relief is not None and relief["elevation"].max() > 10


def test_outline_framing_fills_the_oblique_view_with_no_sky():
    with Scene(shore_case(size=(320, 240))) as scene:
        scene.set_camera("oblique")
        image = scene.screenshot().astype(int)
        sky = (image[..., 2] > 200) & (image[..., 2] > image[..., 0] + 25)
        assert sky.mean() < 0.01
        scene.set_camera("top")
        x0, y0, x1, y1 = scene.case.shore.bounds
        # the lake fits the top view: its height (or width) fills about 80 % of it
        shown = 2 * scene.plotter.camera.parallel_scale
        assert 0.7 < max(y1 - y0, (x1 - x0) * 240 / 320) / shown < 0.95

"""Scene.show_layer: a colour-mapped field with a colour bar and contour lines, clear on land."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from test_render import DX, make_case, to_pixels
from test_render_shore import outline, rings, shore_case

from app.scene import Scene

pytestmark = pytest.mark.plotting


def test_a_layer_is_drawn_with_its_contours_and_removed():
    with Scene(make_case()) as scene:
        ny, nx = scene.case.domain.shape
        ramp = np.tile(np.linspace(0.0, 1.0, nx), (ny, 1))  # 0 in the west, 1 in the east
        plain = scene.screenshot()
        scene.show_layer("P(covered)", ramp, levels=(0.5,))
        assert "layer P(covered)" in scene.plotter.actors
        assert "P(covered)" in scene.plotter.scalar_bars
        drawn = np.asarray(scene._layers["P(covered)"]["P(covered)"]).reshape(ny, nx)
        solid = scene.case.domain.solid
        assert np.all(np.isnan(drawn[solid])) and np.allclose(drawn[~solid], ramp[~solid])
        lines = scene.plotter.actors["layer P(covered) lines"].mapper.dataset
        x = np.asarray(lines.points[:, 0])
        assert lines.n_points and np.allclose(x, 0.5 * (nx - 1) * DX, atol=1e-6)
        assert not np.array_equal(plain, scene.screenshot())
        scene.show_layer("P(covered)", ramp[:, ::-1])  # updated in place
        assert np.allclose(
            np.asarray(scene._layers["P(covered)"]["P(covered)"]).reshape(ny, nx)[~solid],
            ramp[:, ::-1][~solid],
        )
        scene.show_layer("P(covered)", None)
        assert "layer P(covered)" not in scene.plotter.actors
        assert "P(covered)" not in scene.plotter.scalar_bars


def test_a_layer_is_clipped_to_the_outline():
    with Scene(shore_case()) as scene:
        ny, nx = scene.case.domain.shape
        plain = scene.screenshot().astype(int)
        scene.show_layer("P(covered)", np.full((ny, nx), 0.75), levels=(0.5,))
        shown = scene.screenshot().astype(int)
        assert not scene.plotter.actors["layer P(covered)"].visibility  # the colour bar's
        mesh = scene.plotter.actors["layer P(covered) clipped"].mapper.dataset
        assert mesh.area == pytest.approx(outline().area, rel=1e-9)
        changed = np.abs(shown - plain).sum(axis=-1) > 30
        shore = rings(outline())[0]
        centre = np.array([(nx - 1) / 2 * DX, (ny - 1) / 2 * DX])
        inward = (centre - shore) / np.linalg.norm(centre - shore, axis=1)[:, None]
        width = scene.case.render.size[0]
        for offset, coloured in ((0.4 * DX, True), (-1.0 * DX, False)):
            points = shore + offset * inward
            rows, cols = to_pixels(scene, np.column_stack([points, np.zeros(len(points))]))
            beside = cols < 0.88 * width  # not under the colour bar
            found = changed[rows[beside], cols[beside]]
            # over the water right up to the outline (beyond the grid's); none on land
            assert found.mean() > 0.95 if coloured else not found.any()
        # contour lines (from the filled values) are kept off the land as well
        scene.show_layer("P(covered)", np.tile(np.linspace(0.0, 1.0, nx), (ny, 1)), levels=(0.5,))
        assert np.abs(scene.screenshot().astype(int) - shown).sum(axis=-1).max() > 30  # in place
        lines = scene.plotter.actors["layer P(covered) lines"].mapper.dataset
        assert lines.n_points
        xy = np.asarray(lines.points)[:, :2]
        assert shapely.contains_xy(outline(), xy[:, 0], xy[:, 1]).all()
        scene.show_layer("P(covered)", None)
        assert "layer P(covered) clipped" not in scene.plotter.actors


def test_a_layer_without_an_outline_is_drawn_on_the_grid():
    with Scene(make_case()) as scene:
        ny, nx = scene.case.domain.shape
        scene.show_layer("P(covered)", np.full((ny, nx), 0.75))
        assert scene.plotter.actors["layer P(covered)"].visibility
        assert "layer P(covered) clipped" not in scene.plotter.actors

"""Scene.show_layer: a colour-mapped field with a colour bar and contour lines, clear on land."""

from __future__ import annotations

import numpy as np
import pytest
from test_render import DX, make_case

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
        assert np.allclose(np.asarray(scene._layers["P(covered)"]["P(covered)"]).reshape(
            ny, nx)[~solid], ramp[:, ::-1][~solid])
        scene.show_layer("P(covered)", None)
        assert "layer P(covered)" not in scene.plotter.actors
        assert "P(covered)" not in scene.plotter.scalar_bars

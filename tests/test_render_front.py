"""The drawn front: left out where a patch lies against a wall (a shore, not a front)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.spatial import cKDTree
from test_render import DX, NX, NY, make_case, node_xy, sample

import solver
from app.scenario import RenderSpec
from app.scene import Scene

pytestmark = pytest.mark.plotting

SEED = (800.0, 3750.0, 1200.0)  # near the western shore, reaching over it


def walled_case(size=(480, 360)):
    case = make_case(size=size)
    domain = case.domain
    sim = solver.Simulation(domain, solver.seeds_to_phi(domain, [SEED]), growth=0.0)
    return dataclasses.replace(case, simulation=sim)


def front_rgb(image: np.ndarray) -> np.ndarray:
    """Pixels of the yellow front, anti-aliased over water or bloom."""
    r, g, b = (image[..., c].astype(int) for c in range(3))
    return (r > 140) & (g > 130) & (b < 90) & (g > b + 60)


def test_no_front_along_a_wall():
    with Scene(walled_case()) as scene:
        solid = scene.case.domain.solid
        x, y = node_xy()
        land = cKDTree(np.column_stack([x[solid], y[solid]]))
        drawn = np.asarray(scene.front.points)[:, :2]
        assert len(drawn) > 20
        assert land.query(drawn)[0].min() >= 0.99 * DX
        # the phi = 0 line itself runs along the shore: those are the points left out
        raw = scene._grid.contour([0.0], scalars="phi", method="contour")
        assert land.query(np.asarray(raw.points)[:, :2])[0].min() < 0.6 * DX
        assert scene.front.n_points < raw.n_points

        # pixels: yellow on the open-water front, none over the water nodes along the wall
        image = scene.screenshot()
        phi = scene.case.simulation.phi
        near = np.zeros_like(solid)
        for axis in (0, 1):
            for shift in (-1, 1):
                near |= np.roll(solid, shift, axis=axis)
        wall = near & ~solid & (phi < 0)
        assert wall.sum() > 10
        assert not front_rgb(sample(scene, image, wall, step=1)[None]).any()
        assert front_rgb(image).sum() > 50  # an anti-aliased arc some 140 px long


def test_front_line_width_and_front_false():
    widths = {}
    for height in (240, 960):
        case = dataclasses.replace(make_case(), render=RenderSpec(size=(4 * height // 3, height)))
        with Scene(case) as scene:
            widths[height] = scene.plotter.actors["front"].prop.line_width
    assert widths == {240: 1.0, 960: 2.0}  # drawn as wide as they look (AA after read-back)
    plain = dataclasses.replace(walled_case(), render=RenderSpec(size=(480, 360), front=False))
    with Scene(plain) as scene:
        assert not front_rgb(scene.screenshot()).any()
    assert (NY, NX) == plain.domain.shape

"""The shore drawn from the lake outline: its vertices exactly, water and bloom clipped to it."""

from __future__ import annotations

import dataclasses
import json
import tomllib

import numpy as np
import pytest
import shapely
from test_render import DX, NX, NY, bloom_mask, make_case, to_pixels

from app.scenario import parse_scenario
from app.scene import Scene, shore_lines, water_polygon
from app.setup import build_case

pytestmark = pytest.mark.plotting


def outline() -> shapely.MultiPolygon:
    """The test lake's ellipse and round island (as make_case's grid) as a polygon."""
    t = np.linspace(0.0, 2 * np.pi, 160, endpoint=False)
    cx, cy = (NX - 1) / 2 * DX, (NY - 1) / 2 * DX
    shore = np.column_stack([cx + 0.45 * NX * DX * np.cos(t), cy + 0.45 * NY * DX * np.sin(t)])
    s = np.linspace(0.0, 2 * np.pi, 40, endpoint=False)
    island = np.column_stack([70 * DX + 5 * DX * np.cos(s), 45 * DX + 5 * DX * np.sin(s)])
    return shapely.MultiPolygon([(shore, [island[::-1]])])


def shore_case(size=(480, 360)):
    return dataclasses.replace(make_case(size=size), shore=outline())


def rings(shore: shapely.MultiPolygon) -> list[np.ndarray]:
    return [np.asarray(r.coords)[:-1] for p in shore.geoms for r in (p.exterior, *p.interiors)]


def test_shore_polylines_are_the_outline_rings():
    lines = shore_lines(outline(), 3.0)
    assert np.array_equal(lines.points[:, :2], np.vstack(rings(outline())))
    assert np.all(lines.points[:, 2] == 3.0)
    assert lines.n_lines == 2  # the shore and the island, each closed
    water = water_polygon(outline(), 0.0)
    assert water.area == pytest.approx(outline().area, rel=1e-9)  # the island left out
    assert set(map(tuple, water.points[:, :2])) <= set(map(tuple, np.vstack(rings(outline()))))


def test_scene_draws_the_shore_water_and_bloom_from_the_outline():
    with Scene(shore_case()) as scene:
        assert np.array_equal(scene.shore.points[:, :2], np.vstack(rings(outline())))
        for name in ("water", "bloom"):
            mesh = scene.plotter.actors[name].mapper.dataset
            assert mesh.area == pytest.approx(outline().area, rel=1e-9)
        assert "land" in scene.plotter.actors


def ring_pixels(scene: Scene, shore: shapely.MultiPolygon) -> np.ndarray:
    """The vertices of ``shore`` on the screen, (n, 2) rows and columns."""
    xy = np.vstack(rings(shore))
    rows, cols = to_pixels(scene, np.column_stack([xy, np.zeros(len(xy))]))
    return np.column_stack([rows, cols])


def test_top_view_shore_lies_within_a_pixel_of_the_outline_vertices():
    with Scene(shore_case()) as scene:
        scene.plotter.actors["furniture legend"].VisibilityOff()
        drawn = scene.screenshot().astype(int)
        scene.plotter.actors["shore"].VisibilityOff()
        plain = scene.screenshot().astype(int)
        line = np.abs(drawn - plain).sum(axis=-1) > 30
        # at every vertex, the line within a pixel
        for r, c in ring_pixels(scene, outline()):
            assert line[r - 1 : r + 2, c - 1 : c + 2].any(), (r, c)
        # and nowhere else: every changed pixel within 2 pixels of the rings' segments
        along = ring_pixels(
            scene, shapely.MultiPolygon([shapely.segmentize(outline().geoms[0], DX / 10)])
        )
        rr, cc = np.nonzero(line)
        gap = np.min(np.hypot(rr[:, None] - along[:, 0], cc[:, None] - along[:, 1]), 1)
        assert gap.max() <= 2.0


def test_bloom_is_clipped_to_the_outline():
    with Scene(shore_case()) as scene:
        scene.update(phi=np.full((NY, NX), -20 * DX))  # the whole lake covered
        image = scene.screenshot()
        shore = np.vstack(rings(outline())[:1])
        centre = np.array([(NX - 1) / 2 * DX, (NY - 1) / 2 * DX])
        inward = (centre - shore) / np.linalg.norm(centre - shore, axis=1)[:, None]
        for offset, covered in ((0.4 * DX, True), (-1.0 * DX, False)):
            points = shore + offset * inward
            rows, cols = to_pixels(scene, np.column_stack([points, np.zeros(len(points))]))
            found = bloom_mask(image[rows, cols][None])[0]
            # inside, right up to the outline (beyond the grid's staircase); outside, none
            assert found.mean() > 0.95 if covered else not found.any()


def test_frames_render_anti_aliased_unless_turned_off():
    colours = {}
    for smooth in (True, False):
        case = shore_case(size=(320, 240))
        case = dataclasses.replace(
            case, render=dataclasses.replace(case.render, anti_aliasing=smooth)
        )
        with Scene(case) as scene:
            image = scene.screenshot()
            assert image.shape == (240, 320, 3)
            colours[smooth] = len(np.unique(image.reshape(-1, 3), axis=0))
            width = scene.plotter.actors["front"].prop.line_width
            assert width == 1.0  # the same with anti-aliasing, done on the picture
    assert colours[True] > 1.3 * colours[False]  # blended edges (see test_render_aa)


def test_build_case_projects_the_outline_file_rings(tmp_path):
    lon = np.array([120.0, 120.1, 120.1, 120.05, 120.0])
    lat = np.array([31.0, 31.0, 31.08, 31.1, 31.08])
    island = [[120.04, 31.03], [120.04, 31.05], [120.06, 31.05], [120.06, 31.03]]
    geometry = {
        "type": "Polygon",
        "coordinates": [np.column_stack([lon, lat]).tolist(), island],
    }
    (tmp_path / "lake.geojson").write_text(
        json.dumps({"type": "Feature", "geometry": geometry, "properties": {"name": "Square"}})
    )
    text = 'duration = "1 h"\n[lake]\nfile = "lake.geojson"\n[grid]\ncells = 40\n'
    scenario = parse_scenario(tomllib.loads(text), source="t.toml", base=tmp_path)
    case = build_case(scenario)
    assert case.shore is not None and len(case.shore.geoms) == 1
    exterior, island_ring = rings(case.shore)
    x, y = case.projection.forward(lon, lat)
    expected = np.column_stack([x, y])
    # the same vertices (the outline stores rings open and counter-clockwise)
    assert len(exterior) == len(expected)
    assert np.min(np.linalg.norm(exterior[:, None] - expected[None], axis=-1), 1).max() < 1e-6
    assert len(island_ring) == 4

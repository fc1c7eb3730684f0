"""The viewer's side panel: chart and slider beside the lake, a click on the chart seeks;
``i`` shows the past fronts, ``s`` says on screen where it saved."""

from __future__ import annotations

import numpy as np
import pytest
from test_render import DX, GROWTH, RADIUS, make_case, to_pixels

from app.viewer import PANEL, Viewer

pytestmark = pytest.mark.plotting


@pytest.fixture
def viewer(tmp_path):
    v = Viewer(make_case(size=(480, 360)), off_screen=True, screenshot_dir=tmp_path)
    v.scene.screenshot()  # the chart is laid out at its first render
    yield v
    v.close()


def chart_pixel(v: Viewer, seconds: float) -> tuple[float, float]:
    """The window pixel (from the lower left) of a time on the chart's time axis."""
    (x0, y0), (x1, y1) = v.chart.GetPoint1(), v.chart.GetPoint2()
    axis = v.chart.GetAxis(1)
    share = (seconds / 3600.0 - axis.GetMinimum()) / (axis.GetMaximum() - axis.GetMinimum())
    return x0 + share * (x1 - x0), (y0 + y1) / 2


def test_a_click_on_the_chart_seeks(viewer):
    assert viewer.chart_time(*chart_pixel(viewer, 3000.0)) == pytest.approx(3000.0, abs=60)
    assert viewer.click(*chart_pixel(viewer, 3100.0))
    assert viewer.player.index == 3
    x0, x1 = viewer.scene.front.bounds[:2]
    assert abs((x1 - x0) / 2 - (RADIUS + GROWTH * 3000.0)) < DX
    assert viewer.slider.GetRepresentation().GetValue() == pytest.approx(3000.0 / 3600.0)
    # off the chart: nothing
    assert viewer.chart_time(10.0, 10.0) is None and not viewer.click(10.0, 10.0)
    assert viewer.player.index == 3


def test_a_mouse_press_on_the_chart_seeks_and_does_not_turn_the_scene(viewer):
    camera = viewer.plotter.camera
    before = (camera.position, camera.focal_point, camera.up)
    iren = viewer.plotter.iren.interactor
    x, y = chart_pixel(viewer, 1000.0)
    iren.SetEventPosition(int(round(x)), int(round(y)))
    iren.LeftButtonPressEvent()
    iren.LeftButtonReleaseEvent()
    assert viewer.player.index == 1
    assert (camera.position, camera.focal_point, camera.up) == before


@pytest.mark.parametrize("preset", ["top", "oblique"])
def test_the_lake_stays_left_of_the_panel(viewer, preset):
    viewer.scene.set_camera(preset)
    viewer.scene.screenshot()
    x0, x1, y0, y1 = viewer.scene.bounds
    corners = np.array([[x, y, 0.0] for x in (x0, x1) for y in (y0, y1)])
    rows, cols = to_pixels(viewer.scene, corners)
    width = viewer.case.render.size[0]
    assert cols.max() < (1.0 - PANEL) * width and cols.min() >= 0
    left, _, _, _ = viewer.chart._geometry
    assert left >= (1.0 - PANEL) * width - 1


def test_i_shows_the_earlier_fronts(viewer):
    viewer.press("i")
    assert viewer.past_fronts_shown and viewer.scene.past_fronts is None  # none before t = 0
    viewer.press("Right")
    viewer.press("Right")
    lines = viewer.scene.past_fronts
    assert lines is not None and "past fronts" in viewer.plotter.actors
    radius = np.hypot(lines.points[:, 0] - 4000.0, lines.points[:, 1] - 3400.0)
    # the fronts at 0 s and 1000 s: two circles
    for r in (RADIUS, RADIUS + GROWTH * 1000.0):
        assert np.any(np.abs(radius - r) < DX)
    assert radius.max() < RADIUS + GROWTH * 1000.0 + DX  # not the front shown now
    viewer.press("i")
    assert viewer.scene.past_fronts is None and "past fronts" not in viewer.plotter.actors


def test_s_confirms_on_screen_where_it_saved(viewer, tmp_path, capsys):
    viewer.press("s")
    (path,) = tmp_path.glob("*.png")
    assert viewer._picked.input == f"screenshot saved to {path}"
    assert capsys.readouterr().out.strip() == f"screenshot saved to {path}"

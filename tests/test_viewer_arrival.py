"""Watch points in frames and the viewer, the arrival map key, and picking a point.

The test lake of test_render (a round patch growing at 0.5 m/s) placed on the globe, with a
watch point 1500 m east of the patch's centre: reached after (1500 - 800) / 0.5 = 1400 s.
"""

from __future__ import annotations

import dataclasses
import re
import time

import numpy as np
import pytest
from test_render import CENTRE, GROWTH, RADIUS, make_case
from test_viewer_window import Window, xserver  # noqa: F401 (the fixture)

import gis
from app.scenario import PointSpec
from app.viewer import PANEL, Player, Viewer

PROJECTION = gis.Projection(120.0, 31.0)
OFFSET = 1500.0  # m east of the patch's centre
ARRIVAL_S = (OFFSET - RADIUS) / GROWTH


def lonlat(x: float, y: float) -> tuple[float, float]:
    lon, lat = PROJECTION.inverse(np.array([x]), np.array([y]))
    return float(lon[0]), float(lat[0])


def watched_case(size=(320, 240)):
    lon, lat = lonlat(CENTRE[0] + OFFSET, CENTRE[1])
    return dataclasses.replace(
        make_case(size=size),
        projection=PROJECTION,
        points=(PointSpec(name="Intake", lon=lon, lat=lat),),
    )


def red_pixels(image: np.ndarray) -> int:
    r, g, b = (image[..., k].astype(int) for k in range(3))
    return int(np.count_nonzero((r > 170) & (g < 70) & (b < 70)))


@pytest.mark.plotting
def test_the_watch_point_is_marked_and_tells_its_arrival_once_reached():
    viewer = Viewer(watched_case(), off_screen=True)
    try:
        assert viewer.scene.point_labels == ["Intake"]
        assert red_pixels(viewer.scene.screenshot()) > 0  # the marker
        viewer.press("Right")  # 1000 s: not yet
        assert viewer.scene.point_labels == ["Intake"]
        viewer.press("Right")  # 2000 s: reached at 1400 s
        (label,) = viewer.scene.point_labels
        first = viewer.player.watch.tracker.first[0]
        assert first == pytest.approx(ARRIVAL_S, abs=0.5 * 100 / GROWTH)
        assert label == f"Intake\nreached 01 Jul 06:{int(first // 60):02d} (+{first / 3600:.1f} h)"
        viewer.press("Left")  # back to 1000 s: the cached state, not reached then
        assert viewer.scene.point_labels == ["Intake"]
    finally:
        viewer.close()


@pytest.mark.plotting
def test_a_run_with_no_start_of_its_own_labels_the_arrival_by_elapsed_time():
    viewer = Viewer(dataclasses.replace(watched_case(), dated=False), off_screen=True)
    try:
        viewer.press("Right")
        viewer.press("Right")
        first = viewer.player.watch.tracker.first[0]
        assert viewer.scene.point_labels == [f"Intake\nreached +{first / 3600:.1f} h"]
    finally:
        viewer.close()


@pytest.mark.plotting
def test_a_shows_the_arrival_map_as_of_the_time_shown():
    viewer = Viewer(watched_case(), off_screen=True)
    try:
        viewer.press("Right")
        viewer.press("Right")  # 2000 s
        plain = viewer.scene.screenshot()
        viewer.press("a")
        shown = viewer.scene.screenshot()
        assert "layer arrival (h)" in viewer.plotter.actors
        shape = viewer.case.domain.shape
        hours = np.asarray(viewer.scene._layers["arrival (h)"]["arrival (h)"]).reshape(shape)
        arrival = np.asarray(viewer.case.simulation.arrival)
        assert np.array_equal(np.isfinite(hours), (arrival <= 2000.0) & ~viewer.case.domain.solid)
        assert np.nanmax(hours) <= 2000.0 / 3600.0 + 1e-9
        assert not np.array_equal(plain, shown)
        viewer.press("a")
        assert "layer arrival (h)" not in viewer.plotter.actors
    finally:
        viewer.close()


@pytest.mark.plotting
def test_picking_tells_lon_lat_cover_and_arrival(capsys):
    viewer = Viewer(watched_case(), off_screen=True)
    try:
        viewer.press("Right")
        viewer.press("Right")  # 2000 s
        x, y = CENTRE[0] + OFFSET, CENTRE[1]
        text = viewer.pick((x, y, 0.0))
        lon, lat = lonlat(x, y)
        match = re.fullmatch(
            r"([\d.]+), ([\d.]+): covered, reached 2024-07-01 06:(\d\d) "
            r"\(\+([\d.]+) h\)",
            text,
        )
        assert match, text
        assert float(match[1]) == pytest.approx(lon, abs=1e-5)
        assert float(match[2]) == pytest.approx(lat, abs=1e-5)
        assert float(match[4]) == pytest.approx(ARRIVAL_S / 3600, abs=0.06)
        assert capsys.readouterr().out.strip() == f"bloomfront: {text}"
        far = viewer.pick((CENTRE[0], CENTRE[1] + 2400.0))
        assert far.endswith(": clear, not reached yet")
        assert viewer.pick((100.0, 100.0)).endswith(": land")  # the test lake's corner
        assert viewer.pick((-1e6, 0.0)).endswith(": outside the lake's grid")
    finally:
        viewer.close()


def test_the_player_follows_the_watch_points_as_it_computes():
    player = Player(watched_case())
    player.go(player.last)
    assert player.watch.tracker.first[0] == pytest.approx(ARRIVAL_S, abs=0.5 * 100 / GROWTH)


SCRIPT = """
import sys, dataclasses
sys.path.insert(0, {tests!r})
from test_viewer_arrival import watched_case
from app.viewer import view
view(watched_case(size=(320, 240)))
print("viewer closed", flush=True)
"""


@pytest.mark.display
def test_a_right_click_in_a_real_window_tells_the_point(xserver, tmp_path):  # noqa: F811
    window = Window(xserver, tmp_path, script=SCRIPT)
    try:
        window.key("Right", "Right", "a")
        _, image = window.screenshot()
        assert image.shape == (240, 320, 3)
        # the patch's centre is the middle of the map, left of the side panel (a little low)
        x = str(round(160 * (1 - PANEL)))
        window.xdotool("mousemove", "--window", window.id, x, "128", "click", "3")
        deadline = time.monotonic() + 20
        while "covered, reached" not in window.output() and time.monotonic() < deadline:
            time.sleep(0.1)
        match = re.search(
            r"bloomfront: ([\d.]+), ([\d.]+): covered, reached 2024-07-01 "
            r"06:\d\d \(\+([\d.]+) h\)",
            window.output(),
        )
        assert match, window.output()
        # the clicked point's own arrival: its distance beyond the starting disc over growth
        x, y = PROJECTION.forward(np.array([float(match[1])]), np.array([float(match[2])]))
        expected = max(np.hypot(x[0] - CENTRE[0], y[0] - CENTRE[1]) - RADIUS, 0.0) / GROWTH
        assert float(match[3]) == pytest.approx(expected / 3600, abs=0.06)
    finally:
        assert window.close() == 0
    assert "Traceback" not in (tmp_path / "viewer.err").read_text()

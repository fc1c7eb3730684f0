"""The viewer's logic without a window: what each key does to the state, then to the scene."""

from __future__ import annotations

import numpy as np
import pytest
from test_render import DX, GROWTH, RADIUS, make_case

import app.viewer
from app.errors import DisplayError
from app.viewer import KEYS, PLAY_SPEEDS, Player, Viewer, view

# output times 0, 1000, ..., 4000 s (make_case)


@pytest.fixture
def player():
    return Player(make_case())


def test_player_starts_at_the_first_output_time(player):
    assert player.index == 0 and player.computed == 1 and not player.playing
    phi, time, area = player.state()
    assert time == 0.0 and area == pytest.approx(np.pi * RADIUS**2, rel=0.05)
    assert player.case.simulation.time == 0.0


def test_right_steps_forward_computing_once(player):
    sim = player.case.simulation
    assert player.press("Right") is True
    assert player.index == 1 and player.computed == 2 and sim.time == 1000.0
    radius = RADIUS + GROWTH * 1000.0
    assert player.state()[2] == pytest.approx(np.pi * radius**2, rel=0.05)


def test_left_steps_back_to_the_cached_state(player):
    first = player.state()[0].copy()
    player.press("Right")
    player.press("Right")
    sim = player.case.simulation
    assert player.press("Left") and player.press("Left")
    phi, time, _ = player.state()
    assert player.index == 0 and time == 0.0
    assert np.array_equal(phi, first)
    # the simulation is not rewound: forward again is a cache hit
    assert sim.time == 2000.0
    player.press("Right")
    assert sim.time == 2000.0 and np.array_equal(player.state()[0], player._phi[1])


def test_left_at_the_start_and_right_at_the_end_stay(player):
    assert player.press("Left") is False and player.index == 0
    player.go(player.last)
    assert player.press("Right") is False and player.index == player.last


def test_cached_states_are_copies(player):
    player.press("Right")
    cached = player.state()[0].copy()
    player.press("Right")
    assert np.array_equal(player._phi[1], cached)
    assert not np.shares_memory(player._phi[1], player.case.simulation.phi)


def test_home_end_and_seek(player):
    player.go(3)
    assert player.press("Home") and player.index == 0
    assert player.press("End") and player.index == player.last  # computed to the end
    assert player.computed == player.times.size
    assert player.seek(1400.0) and player.index == 1
    assert player.seek(1e9) and player.index == player.last


def test_space_plays_to_the_end_and_stops(player):
    player.press("space")
    assert player.playing
    ticks = 0
    while player.tick():
        ticks += 1
    assert ticks == player.last and player.index == player.last and not player.playing
    assert player.tick() is False
    player.press("space")  # from the end, playing starts again at the start
    assert player.playing and player.index == 0
    player.press("space")
    assert not player.playing


def test_camera_and_screenshot_keys_leave_the_state(player):
    for key in ("t", "o", "s", "x"):
        assert player.press(key) is False and player.index == 0


def test_areas_grow_under_growth(player):
    player.go(player.last)
    times, areas = player.areas()
    assert np.array_equal(times, player.times) and np.all(np.diff(areas) > 0)


def test_no_display_raises_before_any_window(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")

    def no_window(*args, **kwargs):
        raise AssertionError("a window was opened")

    monkeypatch.setattr(app.viewer, "Viewer", no_window)
    with pytest.raises(DisplayError, match=r"no display for the viewer.*bloomfront run"):
        view(make_case())


# -- the viewer, off-screen ------------------------------------------------------------------


@pytest.fixture
def viewer(tmp_path):
    v = Viewer(make_case(), off_screen=True, screenshot_dir=tmp_path)
    yield v
    v.close()


def front_radius(v: Viewer) -> float:
    x0, x1 = v.scene.front.bounds[:2]
    return (x1 - x0) / 2


@pytest.mark.plotting
def test_keys_redraw_the_scene_in_place(viewer):
    actors = dict(viewer.plotter.actors)
    front = viewer.scene.front
    assert abs(front_radius(viewer) - RADIUS) < DX
    viewer.press("Right")
    viewer.press("Right")
    assert abs(front_radius(viewer) - (RADIUS + 2000.0 * GROWTH)) < DX
    assert "06:33" in viewer.scene._text.input
    viewer.press("Left")
    viewer.press("Left")
    assert abs(front_radius(viewer) - RADIUS) < DX
    assert "06:00" in viewer.scene._text.input
    assert dict(viewer.plotter.actors) == actors and viewer.scene.front is front


@pytest.mark.plotting
def test_chart_and_slider_follow(viewer):
    viewer.press("Right")
    viewer.press("Right")
    x, y = viewer._line.x, viewer._line.y
    assert len(x) == 3 and np.all(np.diff(y) > 0)
    assert viewer.slider.GetRepresentation().GetValue() == pytest.approx(2000.0 / 3600.0)
    viewer._on_slider(1000.0 / 3600.0)  # scrubbing
    assert viewer.player.index == 1
    assert abs(front_radius(viewer) - (RADIUS + 1000.0 * GROWTH)) < DX


@pytest.mark.plotting
def test_s_saves_a_screenshot(viewer, tmp_path, capsys):
    viewer.press("s")
    viewer.press("s")
    out = capsys.readouterr().out.splitlines()
    paths = sorted(tmp_path.glob("*.png"))
    assert [p.name for p in paths] == [
        "bloomfront-test-lake-20240701-0600-1.png",
        "bloomfront-test-lake-20240701-0600.png",
    ]
    assert out == [
        f"screenshot saved to {tmp_path / name}"
        for name in (
            "bloomfront-test-lake-20240701-0600.png",
            "bloomfront-test-lake-20240701-0600-1.png",
        )
    ]


@pytest.mark.plotting
def test_camera_keys(viewer):
    viewer.press("o")
    assert viewer.scene.camera == "oblique" and not viewer.plotter.parallel_projection
    viewer.press("t")
    assert viewer.scene.camera == "top" and viewer.plotter.parallel_projection


def test_every_key_is_documented():
    assert set(KEYS) == {
        "space",
        "plus",
        "minus",
        "Right",
        "Left",
        "Home",
        "End",
        "t",
        "o",
        "r",
        "a",
        "i",
        "s",
        "h",
        "q",
    }


def test_s_creates_the_screenshot_folder(tmp_path, capsys):
    shots = tmp_path / "new" / "shots"
    v = Viewer(make_case(), off_screen=True, screenshot_dir=shots)
    try:
        v.press("s")
    finally:
        v.close()
    (path,) = shots.glob("*.png")
    assert capsys.readouterr().out.strip() == f"screenshot saved to {path}"


def test_end_computes_to_the_end_telling_its_progress(player):
    seen = []
    player.on_progress = lambda done, total: seen.append((done, total))
    assert player.press("End") and player.index == player.last
    assert seen == [(k, 5) for k in range(2, 6)]


@pytest.mark.plotting
def test_end_in_the_viewer_shows_the_last_time(viewer):
    viewer.press("End")
    assert viewer.player.index == viewer.player.last
    assert "07:06" in viewer.scene._text.input
    assert viewer._status.input == viewer.status_text()


@pytest.mark.plotting
def test_vtk_keys_that_wreck_the_scene_are_off(viewer):
    iren = viewer.plotter.iren
    # VTK's style acts on characters only in a window (test_viewer_window checks that);
    # off-screen, the filter ahead of it is there and PyVista's keys are gone
    assert iren.interactor.HasObserver("CharEvent")
    before = viewer.scene.screenshot()
    for key in "wpf3ejvb":
        iren._simulate_keypress(key)  # the character event VTK's interactor style acts on
        iren.interactor.SetKeySym(key)
        iren.interactor.KeyPressEvent()  # the key event PyVista's own keys hang on
    meshes = [
        a
        for a in viewer.plotter.actors.values()
        if hasattr(a, "GetProperty") and hasattr(a.GetProperty(), "GetRepresentationAsString")
    ]
    assert len(meshes) >= 4
    assert {a.GetProperty().GetRepresentationAsString() for a in meshes} == {"Surface"}
    assert viewer.scene.camera == "top" and viewer.plotter.parallel_projection
    assert np.array_equal(viewer.scene.screenshot(), before)


@pytest.mark.plotting
def test_r_resets_the_view(viewer):
    camera = viewer.plotter.camera
    start = camera.position
    camera.roll += 30.0
    camera.zoom(2.0)
    viewer.press("r")
    assert np.allclose(camera.position, start) and camera.roll == pytest.approx(0.0, abs=1e-6)


@pytest.mark.plotting
def test_h_shows_the_help_with_every_key(viewer):
    assert not viewer.help_shown and not viewer._help.GetVisibility()
    plain = viewer.scene.screenshot()
    viewer.press("h")
    assert viewer.help_shown and viewer._help.GetVisibility()
    for what in KEYS.values():
        assert what in viewer._help.input
    assert np.abs(viewer.scene.screenshot().astype(int) - plain).sum() > 0
    viewer.press("h")
    assert not viewer._help.GetVisibility()
    assert np.array_equal(viewer.scene.screenshot(), plain)


@pytest.mark.plotting
def test_play_speed_and_indicator(viewer):
    assert viewer.speed == 4 and "paused" in viewer._status.input
    viewer.press("plus")
    viewer.press("KP_Add")
    assert viewer.speed == 16 and "16 frames/s" in viewer._status.input
    viewer.press("plus")
    assert viewer.speed == PLAY_SPEEDS[-1]
    for _ in range(6):
        viewer.press("minus")
    assert viewer.speed == PLAY_SPEEDS[0]
    viewer.press("space")
    assert viewer.player.playing and "playing" in viewer._status.input
    viewer.press("space")
    assert "paused" in viewer._status.input

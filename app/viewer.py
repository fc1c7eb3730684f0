"""The interactive viewer: play, step and scrub through a simulation in a window.

Keys (:data:`KEYS`; ``h`` shows them in the window): ``space`` plays and pauses, ``+`` /
``-`` play faster and slower, ``Right`` / ``Left`` step forward and back through the output
times, ``Home`` / ``End`` jump to the first and the last one (``End`` computes what is
missing, with its progress on screen), ``t`` and ``o`` switch to the top and the oblique
camera, ``r`` resets the camera to the current one, ``a`` shows or hides the arrival-time
map, ``i`` the fronts at the earlier output times (thin lines, as the paper's Fig. 6),
``s`` saves a screenshot into the working folder and says where on screen, ``q`` closes
the window. VTK's own
keys that would change the scene (``w`` wireframe, ``p`` pick box, ``f`` fly to, ``3``
stereo, ``e`` exit, ``j`` joystick ...) and PyVista's (``v`` isometric view, ``+`` / ``-``
line width) are off. A right click on the lake tells the point's lon/lat, whether it is
covered and when the bloom reached it. A side panel on the right (:data:`PANEL`), which
the cameras keep the lake out of, holds a slider that scrubs through time and a chart of
the covered area over time as it is computed; a click on the chart seeks to that time.

What a key does is decided by :class:`Player`, which knows nothing of windows: it advances
the simulation to each output time once, keeps a copy of phi there, and hands back cached
states when the user steps back. :class:`Viewer` draws the player's current state into a
:class:`~app.scene.Scene` (actors updated in place) and wires the keys, the slider and a
VTK repeating timer to it. :func:`view` opens the window.
"""

from __future__ import annotations

import os
import re
import sys
from collections.abc import Callable
from datetime import timedelta
from pathlib import Path
from typing import TYPE_CHECKING

import imageio.v3 as iio
import numpy as np
import pyvista as pv
from scipy import ndimage

from app._atomic import atomic_path
from app.errors import DisplayError
from app.outputs.points import WatchPoints
from app.scene import Scene

if TYPE_CHECKING:
    from app.case import Case
    from app.ensemble.view import EnsembleView

__all__ = ["KEYS", "Player", "Viewer", "check_display", "no_display_reason", "view"]

#: Key (VTK key symbol) -> what it does, as the help overlay (``h``) lists them.
KEYS = {
    "space": "play / pause",
    "plus": "play faster",
    "minus": "play slower",
    "Right": "step forward",
    "Left": "step back",
    "Home": "first time",
    "End": "last time (computes to the end)",
    "t": "top view",
    "o": "oblique view",
    "r": "reset the view",
    "a": "arrival map on / off",
    "i": "past fronts on / off",
    "s": "save a screenshot",
    "h": "this help on / off",
    "q": "quit",
}
#: Other key symbols that do what a key of :data:`KEYS` does (the keypad's, ``=`` for ``+``).
ALIASES = {
    "KP_Add": "plus",
    "equal": "plus",
    "KP_Subtract": "minus",
    "KP_Home": "Home",
    "KP_End": "End",
    "KP_Right": "Right",
    "KP_Left": "Left",
}
#: Frames per second the play speed keys choose from; the default is 4.
PLAY_SPEEDS = (1, 2, 4, 8, 16)
#: Fraction of the window's width on the right kept for the chart and the slider: the
#: cameras keep the lake left of it.
PANEL = 0.3
CHART_RGB = (0.10, 0.30, 0.36)


class Player:
    """The viewer's state: which output time is shown, whether it plays, the cached states.

    Parameters
    ----------
    case : Case
        The case; its simulation is advanced, output time by output time, as the user
        moves forward, never backward.

    Attributes
    ----------
    index : int
        Index into ``times`` of the state shown.
    playing : bool
        Whether the timer moves forward.
    times : numpy.ndarray
        The case's output times, in seconds.
    watch : app.outputs.points.WatchPoints or None
        The case's watch points, followed as the simulation advances.
    on_progress : callable or None
        Called as ``on_progress(computed, total)`` after each output time computed (the
        viewer shows it while ``End`` computes to the end).
    """

    def __init__(self, case: Case) -> None:
        self.case = case
        self.times = np.asarray(case.output_times, dtype=float)
        if self.times.ndim != 1 or self.times.size == 0:
            raise ValueError("case.output_times must be a non-empty 1D array of seconds")
        self._phi: list[np.ndarray] = []
        self._area: list[float] = []
        sim = case.simulation
        self.watch = WatchPoints.place(case.points, sim, case.projection) if case.points else None
        self.index = 0
        self.playing = False
        self.on_progress: Callable[[int, int], None] | None = None
        self._compute(0)

    @property
    def last(self) -> int:
        """Index of the last output time."""
        return self.times.size - 1

    @property
    def computed(self) -> int:
        """How many output times have been computed (and are cached)."""
        return len(self._phi)

    def _compute(self, index: int) -> None:
        sim = self.case.simulation
        while self.computed <= index:
            target = self.times[self.computed]
            if target > sim.time:
                sim.advance(
                    float(target - sim.time),
                    on_step=None if self.watch is None else self.watch.update,
                )
            # float32 is plenty for display and halves the cache
            self._phi.append(np.array(sim.phi, dtype=np.float32, copy=True))
            self._area.append(float(sim.covered_area()))
            if self.on_progress is not None:
                self.on_progress(self.computed, self.times.size)

    def state(self) -> tuple[np.ndarray, float, float]:
        """Return the shown state: phi (ny, nx), time in seconds, covered area in m^2."""
        return self._phi[self.index], float(self.times[self.index]), self._area[self.index]

    def areas(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the computed output times (s) and their covered areas (m^2)."""
        return self.times[: self.computed], np.array(self._area)

    def go(self, index: int) -> bool:
        """Show an output time, computing up to it.

        Parameters
        ----------
        index : int
            Index into :attr:`times`, clamped to the first and the last.

        Returns
        -------
        bool
            Whether the shown state changed.
        """
        index = int(np.clip(index, 0, self.last))
        self._compute(index)
        changed = index != self.index
        self.index = index
        return changed

    def step(self, delta: int) -> bool:
        """Move through the output times.

        Parameters
        ----------
        delta : int
            How many output times forward (negative: back).

        Returns
        -------
        bool
            Whether it moved.
        """
        return self.go(self.index + delta)

    def seek(self, time: float) -> bool:
        """Show the output time nearest a time.

        Parameters
        ----------
        time : float
            Seconds since the start.

        Returns
        -------
        bool
            Whether the shown state changed.
        """
        return self.go(int(np.argmin(np.abs(self.times - float(time)))))

    def toggle(self) -> None:
        """Play or pause; playing from the last output time starts again from the first."""
        self.playing = not self.playing
        if self.playing and self.index == self.last:
            self.index = 0

    def tick(self) -> bool:
        """Advance one output time while playing (the timer's job); stop at the end.

        Returns
        -------
        bool
            Whether the shown state changed.
        """
        if not self.playing:
            return False
        moved = self.step(1)
        if self.index == self.last:
            self.playing = False
        return moved

    def press(self, key: str) -> bool:
        """Apply the state part of a key press.

        Parameters
        ----------
        key : str
            A VTK key symbol of :data:`KEYS`; camera and screenshot keys leave the state
            alone.

        Returns
        -------
        bool
            Whether the shown state changed (or playing started).
        """
        if key == "space":
            before = self.index
            self.toggle()
            return self.index != before or self.playing
        if key == "Right":
            return self.step(1)
        if key == "Left":
            return self.step(-1)
        if key == "Home":
            return self.go(0)
        if key == "End":
            return self.go(self.last)
        return False


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "-", name).strip("-").lower() or "bloom"


class Viewer:
    """A :class:`Player` drawn in a :class:`~app.scene.Scene`, with keys, slider and chart.

    Parameters
    ----------
    case : Case
        What to show.
    off_screen : bool, optional
        Build it without a window (for tests); :func:`view` uses False.
    screenshot_dir : str or pathlib.Path, optional
        Where ``s`` saves screenshots; the working folder by default.
    ensemble : app.ensemble.view.EnsembleView, optional
        An ensemble of this case: its P(covered) is drawn at each output time shown.

    Attributes
    ----------
    player : Player
        The state.
    scene : Scene
        The picture.
    speed : int
        Play speed in output times per second, one of :data:`PLAY_SPEEDS`.
    help_shown : bool
        Whether the help overlay is shown.
    """

    def __init__(
        self,
        case: Case,
        *,
        off_screen: bool = False,
        screenshot_dir: str | Path | None = None,
        ensemble: EnsembleView | None = None,
    ) -> None:
        self.case = case
        self.ensemble = ensemble
        self.player = Player(case)
        self.screenshot_dir = Path.cwd() if screenshot_dir is None else Path(screenshot_dir)
        self.scene = Scene(
            case, off_screen=off_screen, bottom=0.075, panel=PANEL, anti_aliasing=False
        )
        self.scene.watch = self.player.watch
        self.plotter = self.scene.plotter
        self._timer_id: int | None = None
        self.speed = PLAY_SPEEDS[2]
        self.help_shown = False
        self.past_fronts_shown = False
        self._fronts: dict[int, pv.PolyData] = {}
        self._add_chart()
        self._add_slider()
        size = case.render.size
        self._status = self.plotter.add_text(
            "", position=(0.015, 0.012), viewport=True, color=(0.1, 0.1, 0.12), name="status"
        )
        self._status.prop.font_size = max(8, int(round(size[1] / 60)))
        self._help = self.plotter.add_text(
            self.help_text(),
            position=(0.5, 0.5),
            viewport=True,
            color=(0.1, 0.1, 0.12),
            name="help",
        )
        self._help.prop.font_size = max(9, int(round(size[1] / 45)))
        self._help.prop.justification_horizontal = "center"
        self._help.prop.justification_vertical = "center"
        self._help.prop.font_family = "courier"
        self._help.prop.background_color = (1.0, 1.0, 1.0)
        self._help.prop.background_opacity = 0.88
        self._help.SetVisibility(False)
        self._safe_keys()
        self._picked = self.plotter.add_text(
            "", position=(0.015, 0.045), viewport=True, color=(0.1, 0.1, 0.12), name="picked"
        )
        self._picked.prop.font_size = max(8, int(round(size[1] / 55)))
        self.player.on_progress = self._progress
        self._chart_clicks()
        if not off_screen:
            self.plotter.enable_point_picking(
                callback=self.pick,
                picker="cell",
                show_message=False,
                show_point=False,
                left_clicking=False,
            )
        self.refresh()

    # -- widgets ------------------------------------------------------------------------

    def _safe_keys(self) -> None:
        """Bind :data:`KEYS`; turn off VTK's and PyVista's keys that would wreck the scene.

        VTK's interactor style acts on the character event (``w`` wireframe, ``p`` pick, ``e``
        exit ...): an observer ahead of it stops every character but ``q`` (quit). PyVista's
        own keys (``v``, ``b``, ``C``, ``+`` / ``-``) are cleared and ours bound instead.
        """
        iren = self.plotter.iren
        if iren is None:
            return
        iren.clear_key_event_callbacks()
        for key in (*KEYS, *ALIASES):
            if key != "q":
                iren.add_key_event(key, lambda key=key: self.press(key))

        def stop(caller, _event) -> None:
            if caller.GetKeySym() != "q":
                caller.GetCommand(tag).SetAbortFlag(1)

        tag = iren.interactor.AddObserver("CharEvent", stop, 100.0)

    def help_text(self) -> str:
        """Return the help overlay's text: every key of :data:`KEYS` and the mouse."""
        names = {"space": "space", "plus": "+", "minus": "-"}
        lines = [f"{names.get(key, key):>6}  {what}" for key, what in KEYS.items()]
        lines += ["", " mouse  left drag turns, wheel zooms,", "        right click tells a point"]
        width = max(len(line) for line in lines)
        return "\n".join(line.ljust(width) for line in lines)  # monospace: a neat column

    def status_text(self) -> str:
        """Return the status line: playing or paused, the play speed, how to get help."""
        state = "> playing" if self.player.playing else "|| paused"
        return f"{state}   {self.speed} frames/s   (+/- speed, h help)"

    def _progress(self, computed: int, total: int) -> None:
        if computed < total:
            self._status.input = f"computing output time {computed + 1} of {total} ..."
        else:
            self._status.input = self.status_text()
        self.plotter.render()

    def _add_chart(self) -> None:
        hours = self.player.times / 3600.0
        chart = pv.Chart2D(
            size=(PANEL - 0.02, 0.32),
            loc=(1.0 - PANEL + 0.01, 0.1),
            x_label="time (h)",
            y_label="bloom (km\u00b2)",
        )
        chart.background_color = (1.0, 1.0, 1.0, 0.7)
        font = max(7, int(round(self.case.render.size[1] / 48)))
        for axis in (chart.x_axis, chart.y_axis):
            axis.label_size = font
            axis.tick_label_size = font
        chart.x_range = [float(hours[0]), float(max(hours[-1], hours[0] + 1e-6))]
        self._line = chart.line([0.0], [0.0], color=CHART_RGB, width=2.0)
        self._marker = chart.scatter([0.0], [0.0], color=CHART_RGB, size=8, style="o")
        self.chart = chart
        self.plotter.add_chart(chart)

    def _add_slider(self) -> None:
        hours = self.player.times / 3600.0
        self.slider = self.plotter.add_slider_widget(
            self._on_slider,
            [float(hours[0]), float(max(hours[-1], hours[0] + 1e-6))],
            value=float(hours[0]),
            title="time (h)",
            pointa=(1.0 - PANEL + 0.03, 0.9),
            pointb=(0.97, 0.9),
            style="modern",
            interaction_event="always",
            fmt="%.1f",
            title_height=0.025,
            tube_width=0.004,
            slider_width=0.02,
        )

    def _chart_clicks(self) -> None:
        """Make a left click on the chart seek to the time under it (and turn nothing)."""
        iren = self.plotter.iren
        if iren is None:
            return

        def press(caller, _event) -> None:
            if self.click(*caller.GetEventPosition()):
                caller.GetCommand(tag).SetAbortFlag(1)

        tag = iren.interactor.AddObserver("LeftButtonPressEvent", press, 100.0)

    def chart_time(self, x: float, y: float) -> float | None:
        """Return the time (s) under a window pixel on the chart, or None off the chart.

        Parameters
        ----------
        x, y : float
            Pixel from the window's lower left corner, as VTK's events give it.
        """
        left, bottom, width, height = self.chart._geometry
        if not (left <= x <= left + width and bottom <= y <= bottom + height):
            return None
        (x0, _), (x1, _) = self.chart.GetPoint1(), self.chart.GetPoint2()
        if x1 <= x0:  # not drawn yet
            return None
        axis = self.chart.GetAxis(1)  # the bottom axis: hours
        share = float(np.clip((x - x0) / (x1 - x0), 0.0, 1.0))
        low, high = axis.GetMinimum(), axis.GetMaximum()
        return 3600.0 * (low + share * (high - low))

    def click(self, x: float, y: float) -> bool:
        """Seek to the output time nearest the one clicked on the chart.

        Parameters
        ----------
        x, y : float
            Pixel from the window's lower left corner.

        Returns
        -------
        bool
            Whether the click was on the chart.
        """
        time = self.chart_time(x, y)
        if time is None:
            return False
        if self.player.seek(time):
            self.refresh()
        return True

    def _on_slider(self, hours: float) -> None:
        if self.player.seek(hours * 3600.0):
            self.refresh()

    # -- actions ------------------------------------------------------------------------

    def refresh(self) -> None:
        """Draw the player's current state: scene, chart, slider (all in place)."""
        phi, time, area = self.player.state()
        self.scene.update(phi=phi, time=time, area_m2=area)
        if self.past_fronts_shown:
            self.scene.show_past_fronts(self.past_fronts())
        if self.ensemble is not None:
            self.ensemble.show(self.scene, self.player.index)
        times, areas = self.player.areas()
        hours, km2 = times / 3600.0, areas / 1e6
        self._line.update(hours, km2)
        self._marker.update([time / 3600.0], [area / 1e6])
        top = float(km2.max()) if km2.size else 0.0
        self.chart.y_range = [0.0, top * 1.15 if top > 0 else 1.0]
        self.slider.GetRepresentation().SetValue(time / 3600.0)
        self._status.input = self.status_text()
        self.plotter.render()

    def press(self, key: str) -> None:
        """Do what a key does, as a key press in the window would.

        Parameters
        ----------
        key : str
            A VTK key symbol of :data:`KEYS` or :data:`ALIASES`; others do nothing.
        """
        key = ALIASES.get(key, key)
        if key in ("t", "o", "r"):
            preset = {"t": "top", "o": "oblique"}.get(key, self.scene.camera)
            self.scene.set_camera(preset)
            self.plotter.render()
            return
        if key == "h":
            self.help_shown = not self.help_shown
            self._help.SetVisibility(self.help_shown)
            self.plotter.render()
            return
        if key in ("plus", "minus"):
            k = PLAY_SPEEDS.index(self.speed) + (1 if key == "plus" else -1)
            self.speed = PLAY_SPEEDS[min(max(k, 0), len(PLAY_SPEEDS) - 1)]
            self._restart_timer()
            self._status.input = self.status_text()
            self.plotter.render()
            return
        if key == "a":
            self.scene.show_arrival(not self.scene.arrival_shown)
            self.plotter.render()
            return
        if key == "i":
            self.past_fronts_shown = not self.past_fronts_shown
            self.scene.show_past_fronts(self.past_fronts() if self.past_fronts_shown else None)
            self.plotter.render()
            return
        if key == "s":
            self._picked.input = ""  # not in the picture
            try:
                message = f"screenshot saved to {self.save_screenshot()}"
                print(message, flush=True)
            except OSError as error:  # one line; the viewer goes on
                message = (
                    f"cannot save a screenshot into {str(self.screenshot_dir)!r}: "
                    f"{error.strerror or error}; start the viewer with --out DIR, a folder "
                    "you can write to"
                )
                print(f"bloomfront: {message}", file=sys.stderr, flush=True)
            self._picked.input = message  # confirmed on screen too
            self.plotter.render()
            return
        changed = self.player.press(key)
        if key == "space":
            self._sync_timer()
        if changed or key == "space":
            self.refresh()

    def past_fronts(self) -> list[pv.PolyData]:
        """Return the fronts at the output times before the one shown, the oldest first."""
        for k in range(self.player.index):
            if k not in self._fronts:
                self._fronts[k] = self.scene.front_of(self.player._phi[k])
        return [self._fronts[k] for k in range(self.player.index)]

    def pick(self, point) -> str:
        """Tell what is at a point of the lake at the time shown; print it and show it.

        Parameters
        ----------
        point : sequence of float
            (x, y[, z]) in the grid's metres, as a pick in the window gives.

        Returns
        -------
        str
            One line: lon/lat, and land, or covered or not, and when the bloom reached it.
        """
        case = self.case
        x, y = float(point[0]), float(point[1])
        lon, lat = (float(v[0]) for v in case.projection.inverse(np.array([x]), np.array([y])))
        phi, time, _ = self.player.state()
        domain = case.domain
        dx, dy = domain.spacing
        ox, oy = domain.grid.origin[:2]
        ny, nx = domain.shape
        i, j = (x - ox) / dx, (y - oy) / dy
        where = f"{lon:.5f}, {lat:.5f}"
        if not (0 <= i <= nx - 1 and 0 <= j <= ny - 1):
            text = f"{where}: outside the lake's grid"
        elif domain.solid[int(round(j)), int(round(i))]:
            text = f"{where}: land"
        else:
            inside = [[j], [i]]
            covered = ndimage.map_coordinates(np.asarray(phi, float), inside, order=1)[0] <= 0
            arrival = float(np.asarray(case.simulation.arrival)[int(round(j)), int(round(i))])
            if arrival <= time + 1e-6:
                when = case.start + timedelta(seconds=arrival)
                reached = f"reached {when:%Y-%m-%d %H:%M} (+{arrival / 3600:.1f} h)"
            else:
                reached = "not reached yet"
            text = f"{where}: {'covered' if covered else 'clear'}, {reached}"
        print(f"bloomfront: {text}", flush=True)
        self._picked.input = text
        self.plotter.render()
        return text

    def tick(self) -> None:
        """One timer tick: step forward while playing."""
        if self.player.tick():
            self.refresh()
        if not self.player.playing:
            self._sync_timer()

    def _sync_timer(self) -> None:
        iren = self.plotter.iren
        if iren is None or self.plotter.off_screen:
            return
        if self.player.playing and self._timer_id is None:
            self._timer_id = iren.create_timer(int(round(1000 / self.speed)), repeating=True)
        elif not self.player.playing and self._timer_id is not None:
            iren.destroy_timer(self._timer_id)
            self._timer_id = None

    def _restart_timer(self) -> None:
        iren = self.plotter.iren
        if self._timer_id is not None and iren is not None:
            iren.destroy_timer(self._timer_id)
            self._timer_id = None
        self._sync_timer()

    def save_screenshot(self) -> Path:
        """Save the window's picture as a PNG in :attr:`screenshot_dir`; return its path.

        Raises
        ------
        OSError
            Naming the folder or the file, when it cannot be written (nothing is left).
        """
        when = self.case.start + timedelta(seconds=float(self.player.state()[1]))
        stem = f"bloomfront-{_slug(self.case.name)}-{when:%Y%m%d-%H%M}"
        self.screenshot_dir.mkdir(parents=True, exist_ok=True)
        path = self.screenshot_dir / f"{stem}.png"
        n = 1
        while path.exists():
            path = self.screenshot_dir / f"{stem}-{n}.png"
            n += 1
        try:
            with atomic_path(path) as tmp:
                iio.imwrite(tmp, self.scene.screenshot(), extension=".png")
        except OSError as error:  # named by its final name, not the temporary one
            raise OSError(error.errno, error.strerror or str(error), str(path)) from None
        return path

    def show(self) -> None:
        """Open the window and run until it is closed."""
        iren = self.plotter.iren
        if iren is not None:
            iren.add_observer("TimerEvent", lambda *_: self.tick())
        try:
            self.plotter.show(title=f"bloomfront: {self.case.name}")
        finally:
            self.close()

    def close(self) -> None:
        """Close the window and release the scene."""
        self.scene.close()


def _x_display_opens(name: str) -> bool | None:
    """Whether X display ``name`` accepts a connection; None when libX11 is not found."""
    import ctypes
    import ctypes.util

    library = ctypes.util.find_library("X11")
    if library is None:
        return None
    x11 = ctypes.CDLL(library)
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    connection = x11.XOpenDisplay(name.encode())
    if not connection:
        return False
    x11.XCloseDisplay(connection)
    return True


def no_display_reason() -> str | None:
    """Say why no window can be opened here, or return None when one can.

    On Linux and the BSDs a window needs an X display: the ``DISPLAY`` variable must be
    set and its X server must accept a connection.

    Returns
    -------
    str or None
        What is missing, or None.
    """
    if not sys.platform.startswith(("linux", "freebsd", "openbsd", "netbsd")):
        return None
    display = os.environ.get("DISPLAY")
    if not display:
        return "DISPLAY is not set (no X server, e.g. over ssh without -X)"
    if _x_display_opens(display) is False:
        return f"cannot connect to the X server of DISPLAY={display}"
    return None


def check_display() -> None:
    """Raise :class:`~app.errors.DisplayError` when no window can be opened.

    Raises
    ------
    DisplayError
        Naming what is missing (see :func:`no_display_reason`) and suggesting
        ``bloomfront run``.
    """
    reason = no_display_reason()
    if reason is None:
        return
    raise DisplayError(
        f"no display for the viewer: {reason}; use `bloomfront run` to write frames and a "
        "movie instead"
    )


def view(
    case: Case,
    *,
    screenshot_dir: str | Path | None = None,
    ensemble: EnsembleView | None = None,
) -> None:
    """Open the interactive viewer on ``case`` and return when its window is closed.

    Parameters
    ----------
    case : Case
        What to show; its simulation is advanced as the user moves forward in time.
    screenshot_dir : str or pathlib.Path, optional
        Where the ``s`` key saves screenshots (created when needed); by default the
        current folder.
    ensemble : app.ensemble.view.EnsembleView, optional
        An ensemble of ``case`` whose P(covered) is drawn at each output time.

    Raises
    ------
    DisplayError
        When there is no display to open a window on (checked before any window opens).
    """
    check_display()
    Viewer(case, screenshot_dir=screenshot_dir, ensemble=ensemble).show()

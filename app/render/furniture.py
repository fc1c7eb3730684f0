"""Map furniture: scale bar, north arrow, legend, credit line and wind arrow.

What a print layout puts around a map (QGIS's, or a NOAA bloom bulletin's), drawn as 2D
actors over a :class:`~app.scene.Scene`. The scale bar and the arrows depend on the camera:
they are placed again before every render (an observer of the renderer's ``StartEvent``),
so that they follow the camera when the viewer's user turns or zooms it. The scale bar is
true at the camera's focal point (in an oblique view the scale changes across the picture).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pyvista as pv

from app import forcing

if TYPE_CHECKING:
    from app.case import Case
    from app.scenario import Scenario

__all__ = [
    "Furniture",
    "StationWind",
    "compass_point",
    "data_credits",
    "elapsed",
    "ground_to_display",
    "nice_length",
    "wind_function",
]

INK_RGB = (0.08, 0.08, 0.10)
PAPER_RGB = (1.0, 1.0, 1.0)
WIND_RGB = (0.10, 0.20, 0.55)
OSM_CREDIT = "lake outline \u00a9 OpenStreetMap contributors (ODbL)"
GSHHG_CREDIT = "lake outline GSHHG (Wessel & Smith, LGPL)"
_COMPASS = (
    "N",
    "NNE",
    "NE",
    "ENE",
    "E",
    "ESE",
    "SE",
    "SSE",
    "S",
    "SSW",
    "SW",
    "WSW",
    "W",
    "WNW",
    "NW",
    "NNW",
)
_OSM_MARKS = (b"openstreetmap", b"osm_id", b"osm_relation", b"osm_way", b"@osm")
_SNIFF_BYTES = 4 * 2**20


def elapsed(seconds: float) -> str:
    """Write an elapsed time as a map caption does: ``+1 d 06 h``, or ``+3 h 20 min``.

    Parameters
    ----------
    seconds : float
        Seconds since the start (>= 0).

    Returns
    -------
    str
        Days and hours from one day on, else hours and minutes.
    """
    seconds = max(float(seconds), 0.0)
    if seconds >= 23.5 * 3600:
        days, hours = divmod(int(round(seconds / 3600.0)), 24)
        return f"+{days} d {hours:02d} h"
    hours, minutes = divmod(int(round(seconds / 60.0)), 60)
    return f"+{hours} h {minutes:02d} min"


def nice_length(metres: float) -> float:
    """Return the longest 1, 2 or 5 times a power of ten that is at most ``metres`` (> 0)."""
    if not metres > 0:
        raise ValueError(f"metres must be > 0, not {metres!r}")
    power = 10.0 ** math.floor(math.log10(metres))
    return max(step * power for step in (1.0, 2.0, 5.0) if step * power <= metres * (1 + 1e-9))


def compass_point(degrees: float) -> str:
    """Name a direction (degrees clockwise from north) by its 16-point compass name."""
    return _COMPASS[int(round((float(degrees) % 360.0) / 22.5)) % 16]


def _names_osm(path: Path) -> bool:
    """Whether an outline file (or the .dbf beside a shapefile) says it is OpenStreetMap data."""
    candidates = [path]
    if path.suffix.lower() == ".shp":
        candidates += [path.with_suffix(s) for s in (".dbf", ".DBF", ".shp.xml")]
    for candidate in candidates:
        try:
            with open(candidate, "rb") as stream:
                head = stream.read(_SNIFF_BYTES).lower()
        except OSError:
            continue
        if any(mark in head for mark in _OSM_MARKS):
            return True
    return False


def data_credits(scenario: Scenario) -> tuple[str, ...]:
    """Credit the data a scenario draws: its lake outline, its DEM and its wind station.

    An outline file that names OpenStreetMap (its properties' ``source``, ``osm_id`` ...) is
    credited "(c) OpenStreetMap contributors", as the ODbL asks; the built-in lakes are
    GSHHG's. ``render.credit`` adds the user's own line (a satellite picture's, say).

    Parameters
    ----------
    scenario : Scenario
        The scenario.

    Returns
    -------
    tuple of str
        Short credits, in the order lake, terrain, wind, the user's.
    """
    lake, credits = scenario.lake, []
    if lake.file is not None:
        credits.append(OSM_CREDIT if _names_osm(lake.file) else f"lake outline {lake.file.name}")
    elif lake.image is not None:
        credits.append(f"lake from {lake.image.name}")
    else:
        credits.append(GSHHG_CREDIT)
    if scenario.terrain.show and scenario.terrain.dem is not None:
        credits.append(f"DEM {scenario.terrain.dem.name}")
    if scenario.drift.kind == "station" and scenario.drift.station is not None:
        credits.append(f"wind {scenario.drift.station.name}")
    if scenario.render.credit:
        credits.append(scenario.render.credit)
    return tuple(credits)


class StationWind:
    """The wind at a time from samples of its east and north components (m/s).

    Interpolated linearly in time as :class:`app.forcing.StationDrift` interpolates the
    drift, held before the first and after the last sample; a plain class, so that a
    :class:`~app.case.Case` holding it can be pickled.
    """

    def __init__(self, times: np.ndarray, east: np.ndarray, north: np.ndarray) -> None:
        self.times = np.atleast_1d(np.asarray(times, dtype=float))
        self.east = np.atleast_1d(np.asarray(east, dtype=float))
        self.north = np.atleast_1d(np.asarray(north, dtype=float))

    def __call__(self, t: float) -> tuple[float, float]:
        """Return the speed (m/s) and the direction it blows from (degrees) at ``t`` s."""
        u = float(np.interp(t, self.times, self.east))
        v = float(np.interp(t, self.times, self.north))
        return math.hypot(u, v), round(math.degrees(math.atan2(-u, -v)), 6) % 360.0


def wind_function(
    scenario: Scenario, drift: object, water: np.ndarray | None = None
) -> StationWind | None:
    """Return the wind of a scenario at a time, or None when the drift is no wind.

    Parameters
    ----------
    scenario : Scenario
        Its ``drift`` section.
    drift : object
        The drift argument built from it (:func:`app.setup.make_drift`): a
        :class:`app.forcing.StationDrift` for a station, a
        :class:`app.forcing.GriddedDrift` (or a steady pair of arrays) for a wind field, a
        :class:`app.forcing.CombinedDrift` of a current and a wind.
    water : numpy.ndarray of bool, optional
        The lake's water nodes (ny, nx), over which a gridded wind is averaged; all the
        grid's nodes without it.

    Returns
    -------
    StationWind or None
        ``wind(t) -> (speed in m/s, direction from in degrees)``: a station's samples, one
        sample of a constant wind, or the lake-mean wind of a wind field at its times
        (linear in between, as the field is). None also for a wind field with
        ``wind_factor = 0`` (its drift tells no wind), and for a steady wind field summed
        with a steady current field into one drift (the two cannot be told apart).
    """
    spec = scenario.drift
    if "wind" in spec.kinds:
        east, north = forcing.towards_vector(spec.wind_speed, spec.wind_from + 180.0)
        return StationWind(np.zeros(1), east, north)
    if "station" in spec.kinds:
        parts = drift.parts if isinstance(drift, forcing.CombinedDrift) else (drift,)
        for part in parts:
            if isinstance(part, forcing.StationDrift):
                series = part.series
                east, north = forcing.towards_vector(series.speed, series.direction + 180.0)
                return StationWind(part.t, east, north)
        return None
    if "wind_field" not in spec.kinds or spec.wind_factor == 0:
        return None
    part = _wind_part(spec, drift)
    if part is None:
        return None
    ux, uy, times = (
        (part.ux, part.uy, part.time_s)
        if isinstance(part, forcing.GriddedDrift)
        else (*part, None)
    )
    layers = [np.asarray(c, dtype=float) for c in (ux, uy)]
    if times is None:  # one layer
        layers = [c[None] for c in layers]
    shape = layers[0].shape[1:]
    mask = np.ones(shape, dtype=bool) if water is None else np.asarray(water, dtype=bool)
    # the mean of the drift interpolated in time is the mean's interpolation
    east, north = (c[:, mask].mean(axis=1) for c in layers)
    # the drift is the wind scaled by the wind factor and turned by the deflection
    east, north = forcing.rotate_clockwise(east, north, -spec.wind_deflection)
    east, north = east / spec.wind_factor, north / spec.wind_factor
    return StationWind(np.zeros(1) if times is None else times, east, north)


def _wind_part(spec, drift: object) -> object | None:
    """Return the wind field's own drift within ``drift`` (None where it was summed away)."""
    if isinstance(drift, forcing.CombinedDrift):
        return drift.parts[spec.kinds.index("wind_field")]
    if len(spec.kinds) == 1:
        return drift
    others = [kind for kind in spec.kinds if kind != "wind_field"]
    if others != ["constant"]:
        return None
    # a steady wind field and a constant current were summed: take the current off
    ux, uy = forcing.towards_vector(spec.speed, spec.towards)
    return np.asarray(drift[0]) - ux, np.asarray(drift[1]) - uy


def ground_to_display(renderer, direction: tuple[float, float]) -> tuple[float, float]:
    """Pixels per metre of a ground direction at the camera's focal point, on the screen.

    Parameters
    ----------
    renderer : vtkRenderer
        The renderer with its camera.
    direction : pair of float
        A direction on the ground (east, north), a unit vector.

    Returns
    -------
    tuple of float
        The screen vector (x right, y up) in pixels that one metre along it spans.
    """
    camera = renderer.GetActiveCamera()
    focal = np.array(camera.GetFocalPoint(), dtype=float)
    step = 1e-3 * (
        camera.GetParallelScale() if camera.GetParallelProjection() else camera.GetDistance()
    )
    ends = []
    for point in (focal, focal + step * np.array([direction[0], direction[1], 0.0])):
        renderer.SetWorldPoint(*point, 1.0)
        renderer.WorldToDisplay()
        ends.append(np.array(renderer.GetDisplayPoint()[:2]))
    dx, dy = (ends[1] - ends[0]) / step
    return float(dx), float(dy)


def _shape_actor(plotter: pv.Plotter, name: str) -> tuple[pv.PolyData, object]:
    """Add a 2D actor drawing a PolyData in pixels, coloured by its cells' ``rgb``."""
    poly = pv.PolyData()
    mapper = pv._vtk.vtkPolyDataMapper2D()
    mapper.SetInputData(poly)
    mapper.SetScalarModeToUseCellData()
    mapper.SetColorModeToDirectScalars()
    actor = pv._vtk.vtkActor2D()
    actor.SetMapper(mapper)
    plotter.add_actor(actor, name=name, reset_camera=False, pickable=False)
    return poly, actor


def _polygons(polygons: list[tuple[np.ndarray, tuple[float, float, float]]]) -> pv.PolyData:
    """PolyData of filled 2D polygons (pixel corners, colour), in drawing order."""
    points, faces, colours = [], [], []
    start = 0
    for corners, colour in polygons:
        corners = np.asarray(corners, dtype=float)
        points.append(np.column_stack([corners, np.zeros(len(corners))]))
        faces += [len(corners), *range(start, start + len(corners))]
        colours.append(colour)
        start += len(corners)
    poly = pv.PolyData(np.vstack(points), faces=faces)
    poly.cell_data["rgb"] = np.round(np.array(colours) * 255).astype(np.uint8)
    return poly


class Furniture:
    """Scale bar, north arrow, legend, credit line and wind arrow of a scene.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The scene's plotter.
    case : Case
        What is drawn: its render options, watch points, credits and wind.
    bottom : float, optional
        Fraction of the window's height kept free at the bottom (the viewer's help line).
    legend : list of (str, colour, face), optional
        The legend's entries (face: "rectangle", "-" for a line, "circle", "arrow").

    Attributes
    ----------
    scale_m : float
        The scale bar's length in metres.
    scale_px : float
        Its length in pixels.
    north : tuple of float
        Screen direction (x right, y up, unit) in which the north arrow points.
    north_centre, north_tip : tuple of float
        The north arrow's centre and tip, in pixels from the lower left corner.
    wind : tuple of float or None
        Wind speed (m/s) and direction from (degrees) drawn, or None without wind.
    wind_screen : tuple of float or None
        Screen direction (unit) in which the wind arrow points (downwind).
    credit : str
        The credit line as drawn ("" without credits).
    """

    def __init__(
        self,
        plotter: pv.Plotter,
        case: Case,
        *,
        bottom: float = 0.0,
        legend: list[tuple[str, tuple[float, float, float], str]] = (),
    ) -> None:
        self.plotter, self.case = plotter, case
        self.renderer = plotter.renderer
        self._bottom = float(bottom)
        height = case.render.size[1]
        self._font = max(8, int(round(height / 60)))
        self.scale_m = self.scale_px = 0.0
        self.north = (0.0, 1.0)
        self.north_centre = self.north_tip = (0.0, 0.0)
        self.wind = self.wind_screen = None
        self._time = 0.0

        self._bar, _ = _shape_actor(plotter, "furniture scale")
        self._bar_label = self._label("furniture scale label", "left")
        self._compass, _ = _shape_actor(plotter, "furniture north")
        self._north_label = self._label("furniture north label", "center", bold=True)
        self._wind_shape, _ = _shape_actor(plotter, "furniture wind")
        self._wind_label = self._label("furniture wind label", "left")
        self._wind_label.prop.font_size = max(9, int(round(height / 45)))

        self.credit = " \u00b7 ".join(case.credits)
        credit = plotter.add_text(
            self.credit,
            position=(0.99, 0.006),
            viewport=True,
            color=INK_RGB,
            name="furniture credit",
        )
        credit.prop.font_size = max(7, int(round(height / 80)))
        credit.prop.justification_horizontal = "right"
        credit.prop.background_color = PAPER_RGB
        credit.prop.background_opacity = 0.6

        if legend:
            plotter.add_actor(
                self._legend(legend), name="furniture legend", reset_camera=False, pickable=False
            )
        self.renderer.AddObserver("StartEvent", lambda *_: self._place())

    def _legend(self, entries: list[tuple[str, tuple[float, float, float], str]]):
        """Build a legend box: each entry's symbol in its colour, its text in ink."""
        box = pv._vtk.vtkLegendBoxActor()
        box.SetNumberOfEntries(len(entries))
        for k, (text, colour, face) in enumerate(entries):
            if face == "circle":
                angle = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
                corners = 0.35 * np.column_stack([np.cos(angle), np.sin(angle)])
            elif face == "arrow":  # pointing right; from the tip, so a fan of it is right
                corners = np.array(
                    [
                        [0.5, 0.0],
                        [0.15, 0.25],
                        [0.15, 0.06],
                        [-0.5, 0.06],
                        [-0.5, -0.06],
                        [0.15, -0.06],
                        [0.15, -0.25],
                    ]
                )
            else:
                half = 0.08 if face == "-" else 0.35
                corners = np.array([[-0.5, -half], [0.5, -half], [0.5, half], [-0.5, half]])
            # two unused corners give every symbol the same frame, so the same scale
            frame = np.vstack([corners, [[-0.5, -0.35], [0.5, 0.35]]])
            symbol = pv.PolyData(
                np.column_stack([frame, np.zeros(len(frame))]),
                faces=[len(corners), *range(len(corners))],
            )
            rgb = np.round(np.asarray(colour, dtype=float) * 255).astype(np.uint8)
            symbol.cell_data["rgb"] = np.tile(rgb, (symbol.n_cells, 1))
            box.SetEntry(k, symbol, text, INK_RGB)
        box.UseBackgroundOn()
        box.SetBackgroundColor(PAPER_RGB)
        box.SetBackgroundOpacity(0.75)
        box.BorderOn()
        box.GetProperty().SetColor(INK_RGB)
        box.GetEntryTextProperty().SetFontFamilyToArial()
        box.GetPositionCoordinate().SetCoordinateSystemToNormalizedViewport()
        box.GetPositionCoordinate().SetValue(0.012, self._bottom + 0.075)
        box.GetPosition2Coordinate().SetCoordinateSystemToNormalizedViewport()
        # entries of a fixed height, the box as wide as the longest name: the same font size
        # in every legend (VTK fits the text to the box)
        width, height = self.case.render.size
        longest = max(len(text) for text, _, _ in entries)
        row = 0.032
        box.GetPosition2Coordinate().SetValue(
            row * height * (1.6 + 0.55 * longest) / width, row * len(entries)
        )
        return box

    def _label(self, name: str, justify: str, bold: bool = False):
        text = self.plotter.add_text("", position=(0, 0), color=INK_RGB, name=name)
        text.prop.font_size = self._font
        text.prop.justification_horizontal = justify
        text.prop.justification_vertical = "center"
        text.prop.bold = bold
        return text

    def update(self, time: float) -> None:
        """Take the time shown (for the wind); the rest follows the camera at each render."""
        self._time = float(time)
        wind = self.case.wind
        self.wind = None if wind is None else wind(self._time)

    # -- placed before every render ---------------------------------------------------------

    def _place(self) -> None:
        width, height = self.renderer.GetSize()
        if width <= 0 or height <= 0:
            return
        unit = max(6.0, height / 48.0)
        self._place_scale(unit, height)
        self._place_north(width, height, unit)
        self._place_wind(height, unit)

    def _place_scale(self, unit: float, height: int) -> None:
        camera = self.renderer.GetActiveCamera()
        view = np.array(camera.GetDirectionOfProjection())
        right = np.cross(view, np.array(camera.GetViewUp()))[:2]
        if np.hypot(*right) < 1e-9:
            right = np.array([1.0, 0.0])
        right = right / np.hypot(*right)
        px_per_m = float(np.hypot(*ground_to_display(self.renderer, tuple(right))))
        width = self.renderer.GetSize()[0]
        if not px_per_m > 0:
            return
        self.scale_m = nice_length(0.2 * width / px_per_m)
        self.scale_px = self.scale_m * px_per_m
        x0, y0 = 0.012 * width + 0.5 * unit, self._bottom * height + 1.6 * unit
        bar = 0.45 * unit
        parts = [
            (
                np.array(
                    [
                        [x0 - 1, y0 - 1],
                        [x0 + self.scale_px + 1, y0 - 1],
                        [x0 + self.scale_px + 1, y0 + bar + 1],
                        [x0 - 1, y0 + bar + 1],
                    ]
                ),
                INK_RGB,
            )
        ]
        step = self.scale_px / 4
        for k in range(4):
            a, b = x0 + k * step, x0 + (k + 1) * step
            parts.append(
                (
                    np.array([[a, y0], [b, y0], [b, y0 + bar], [a, y0 + bar]]),
                    INK_RGB if k % 2 == 0 else PAPER_RGB,
                )
            )
        self._bar.copy_from(_polygons(parts))
        metres = self.scale_m
        self._bar_label.input = f"{metres / 1000:g} km" if metres >= 1000 else f"{metres:g} m"
        self._bar_label.position = (x0 + self.scale_px + 0.6 * unit, y0 + bar / 2)

    def _arrow_direction(self, east: float, north: float) -> np.ndarray:
        screen = np.array(ground_to_display(self.renderer, (east, north)))
        length = float(np.hypot(*screen))
        return screen / length if length > 0 else np.array([0.0, 1.0])

    def _place_north(self, width: int, height: int, unit: float) -> None:
        u = self._arrow_direction(0.0, 1.0)
        self.north = (float(u[0]), float(u[1]))
        v = np.array([u[1], -u[0]])
        centre = np.array([width - 0.045 * height - unit, height * 0.80])
        size = 1.6 * unit
        tip, notch = centre + size * u, centre - 0.35 * size * u
        left, right = centre - size * u - 0.6 * size * v, centre - size * u + 0.6 * size * v
        halo = 0.15 * size
        self._compass.copy_from(
            _polygons(
                [
                    (
                        np.array(
                            [
                                tip + halo * u,
                                left - halo * (u + v),
                                notch - halo * u,
                                right - halo * (u - v),
                            ]
                        ),
                        PAPER_RGB,
                    ),
                    (np.array([tip, left, notch]), INK_RGB),
                    (np.array([tip, notch, right]), (0.55, 0.55, 0.58)),
                ]
            )
        )
        self.north_centre, self.north_tip = tuple(centre), tuple(tip)
        self._north_label.input = "N"
        self._north_label.position = tuple(tip + 0.9 * unit * u)

    def _place_wind(self, height: int, unit: float) -> None:
        if self.wind is None:
            self._wind_shape.copy_from(pv.PolyData())
            self._wind_label.input = ""
            self.wind_screen = None
            return
        speed, origin = self.wind
        towards = math.radians(origin + 180.0)
        u = self._arrow_direction(math.sin(towards), math.cos(towards))
        self.wind_screen = (float(u[0]), float(u[1]))
        v = np.array([u[1], -u[0]])
        centre = np.array([0.012 * self.renderer.GetSize()[0] + 1.8 * unit, height * 0.84])
        size = 1.4 * unit
        shaft = 0.18 * size
        tail, neck, tip = centre - size * u, centre + 0.25 * size * u, centre + size * u
        self._wind_shape.copy_from(
            _polygons(
                [
                    (
                        np.array(
                            [
                                tail + shaft * v,
                                neck + shaft * v,
                                neck - shaft * v,
                                tail - shaft * v,
                            ]
                        ),
                        WIND_RGB,
                    ),
                    (np.array([tip, neck + 0.6 * size * v, neck - 0.6 * size * v]), WIND_RGB),
                ]
            )
        )
        self._wind_label.input = (
            f"wind {speed:.1f} m/s from {compass_point(origin)} ({origin:.0f}\u00b0)"
        )
        self._wind_label.position = (centre[0] + size + 0.8 * unit, centre[1])

"""The 3D scene: terrain, water, the bloom as a texture with alpha, its front and a caption.

The bloom is drawn the way the paper renders it (section V-C): the level set is turned into
an image with an alpha channel, transparent where phi > 0 and an algae texture where
phi <= 0, and that image is the 2D texture of a plane laid just above the water. Every actor
is added once; :meth:`Scene.update` rewrites the texture's pixels, the front's points and
the caption in place.
"""

from __future__ import annotations

import inspect
from datetime import timedelta
from typing import TYPE_CHECKING, Literal

import numpy as np
import pyvista as pv
import shapely
from scipy import ndimage

from app._interrupts import held
from app._texture import BloomImage
from app.render.antialias import smooth_edges
from app.render.arrows import ARROW_RGB, DriftArrows
from app.render.furniture import Furniture, elapsed

if TYPE_CHECKING:
    from app.case import Case

__all__ = [
    "CameraPreset",
    "Scene",
    "caption",
    "hillshade",
    "land_colors",
    "shore_lines",
    "water_polygon",
]

CameraPreset = Literal["oblique", "top"]

WATER_RGB = (0.13, 0.33, 0.52)
LAND_RGB = (0.70, 0.64, 0.47)
BACKGROUND_RGB = (0.80, 0.86, 0.92)
OBLIQUE_ELEVATION_DEG = 40.0
OBLIQUE_VIEW_ANGLE_DEG = 30.0
SKY_RGB = (0.45, 0.62, 0.85)
SHORE_RGB = (0.16, 0.22, 0.27)
TEXT_RGB = (0.08, 0.08, 0.10)
POINT_RGB = (0.85, 0.10, 0.10)  # watch points: red, apart from bloom, water and land
ARRIVAL_TITLE = "arrival (h)"
GROWTH_TITLE = "growth (m/h)"
# Height colour stops (metres above the water -> colour): sand, ochre, brown, rock, snow.
_LAND_STOPS = (
    (0.0, (0.72, 0.67, 0.49)),
    (40.0, (0.64, 0.56, 0.38)),
    (200.0, (0.50, 0.41, 0.30)),
    (800.0, (0.55, 0.52, 0.50)),
    (2000.0, (0.93, 0.93, 0.92)),
)


_SHADE_FLOOR = 0.45  # a hillshade's darkest, facing away from the light
# the plain beyond a DEM: its lowest colour, shaded as flat ground is
_FLAT_DEM_RGB = tuple(
    np.array(_LAND_STOPS[0][1]) * (_SHADE_FLOOR + (1 - _SHADE_FLOOR) * np.sin(np.pi / 4))
)


def _theme() -> pv.themes.Theme:
    """Make a fixed theme, so that frames do not depend on the user's global settings."""
    theme = pv.themes.Theme()
    theme.background = BACKGROUND_RGB
    theme.font.family = "arial"
    theme.font.color = TEXT_RGB
    theme.allow_empty_mesh = True
    theme.show_edges = False
    theme.smooth_shading = False
    theme.anti_aliasing = None
    theme.multi_samples = 0
    theme.lighting = True
    return theme


def land_colors(height: np.ndarray) -> np.ndarray:
    """Colour terrain by height with a land colour map (no greens, so the bloom stands out).

    Parameters
    ----------
    height : numpy.ndarray
        True heights in metres above the water (not exaggerated): sand at the shore,
        ochre and brown hills, grey rock from 800 m, snow at 2000 m.

    Returns
    -------
    numpy.ndarray
        uint8 RGB array (n, 3).
    """
    height = np.clip(np.asarray(height, dtype=float), 0.0, None)
    stops = np.array([s for s, _ in _LAND_STOPS])
    colours = np.array([c for _, c in _LAND_STOPS])
    rgb = np.stack([np.interp(height, stops, colours[:, k]) for k in range(3)], axis=-1)
    return np.round(rgb * 255.0).astype(np.uint8)


def hillshade(surface: pv.PolyData, azimuth: float = 315.0, altitude: float = 45.0) -> np.ndarray:
    """Lambertian shade of a surface lit from ``azimuth`` (degrees from north) and above.

    The cartographer's hillshade: the cosine between each point's normal and the
    direction of a sun at ``altitude`` degrees in the north-west by default.

    Parameters
    ----------
    surface : pyvista.PolyData
        The surface, z up (exaggerated as drawn).
    azimuth, altitude : float, optional
        Where the light comes from: degrees clockwise from north, and above the horizon.

    Returns
    -------
    numpy.ndarray
        Shade in [0, 1] at each point: 1 facing the light, 0 facing away or in its shadow.
    """
    geometry = surface.copy(deep=False)
    geometry.point_data.clear()  # normals of its own shape, not any it carries
    normals = geometry.compute_normals(
        cell_normals=False, split_vertices=False, consistent_normals=False
    ).point_data["Normals"]
    normals = normals * np.where(normals[:, 2:] < 0, -1.0, 1.0)  # all facing up
    a, h = np.radians(azimuth), np.radians(altitude)
    light = np.array([np.sin(a) * np.cos(h), np.cos(a) * np.cos(h), np.sin(h)])
    return np.clip(normals @ light, 0.0, 1.0)


def _zone(when) -> str:
    """`` CST (UTC+08:00)``: a clock's zone and offset, or "" for a time without a zone."""
    if when.tzinfo is None:
        return ""
    minutes = round(when.utcoffset().total_seconds() / 60)  # a local mean time has seconds
    sign, minutes = "+-"[minutes < 0], abs(minutes)
    offset = "UTC" + (f"{sign}{minutes // 60:02d}:{minutes % 60:02d}" if minutes else "")
    name = when.tzname() or ""
    if name[:1] in ("", "+", "-") or name.startswith("UTC"):  # no name but the offset
        return f" {offset}"
    return f" {name} ({offset})"


def caption(case: Case, time: float, area_m2: float) -> str:
    """Write the caption: case name, simulated date and time with the elapsed time, area.

    Parameters
    ----------
    case : Case
        The case (for its name, start time and lake area).
    time : float
        Simulated seconds since the start.
    area_m2 : float
        Covered area in m^2.

    Returns
    -------
    str
        Three lines of text.
    """
    clock = elapsed(time)  # a case with no start of its own: the elapsed time only
    if case.dated:
        when = case.start + timedelta(seconds=float(time))
        clock = f"{when:%Y-%m-%d %H:%M}{_zone(when)}   {clock}"
    percent = 100.0 * area_m2 / case.lake_area_m2 if case.lake_area_m2 > 0 else 0.0
    return (
        f"{case.name}\n{clock}\nbloom {area_m2 / 1e6:,.2f} km\u00b2 ({percent:.1f} % of the lake)"
    )


def _surface(mesh: pv.DataSet) -> pv.PolyData:
    """Return the outer surface of ``mesh`` as PolyData (a copy)."""
    if isinstance(mesh, pv.PolyData):
        return mesh.copy()
    if "algorithm" in inspect.signature(mesh.extract_surface).parameters:
        return mesh.extract_surface(algorithm=None)
    return mesh.extract_surface()


def _node_quads(nx: int, ny: int, points: np.ndarray) -> pv.PolyData:
    """Build the (nx, ny) grid of ``points`` (x fastest) as a PolyData of quads."""
    node = np.arange(nx * ny).reshape(ny, nx)
    a, b = node[:-1, :-1].ravel(), node[:-1, 1:].ravel()
    c, d = node[1:, 1:].ravel(), node[1:, :-1].ravel()
    faces = np.column_stack([np.full(a.size, 4), a, b, c, d]).ravel()
    return pv.PolyData(np.asarray(points, dtype=float), faces=faces)


def _soften(solid: np.ndarray) -> np.ndarray:
    """Land fraction (ny, nx) in [0, 1]: ``solid`` averaged with its 8 neighbours.

    Its 0.5 level is the drawn shoreline, smoother than the cells' staircase.
    """
    padded = np.pad(solid.astype(float), 1, mode="edge")
    ny, nx = solid.shape
    total = sum(
        padded[1 + a : 1 + a + ny, 1 + b : 1 + b + nx] for a in (-1, 0, 1) for b in (-1, 0, 1)
    )
    return 0.5 * solid + 0.5 * total / 9.0


def _fit_oblique(
    points: np.ndarray, elevation: float, view_angle: float, aspect: float
) -> tuple[float, float]:
    """Camera distance and vertical window shift that frame ``points`` from the south.

    The camera looks at the origin from ``elevation`` radians above the southern horizon;
    the points (relative to the focal point) are to fill about 90 % of the width and
    80 % of the height, a little below the middle (the caption sits at the top).
    """
    forward = np.array([0.0, np.cos(elevation), -np.sin(elevation)])
    up = np.array([0.0, np.sin(elevation), np.cos(elevation)])
    right = np.array([1.0, 0.0, 0.0])
    half = np.tan(np.radians(view_angle) / 2)
    size = float(np.ptp(points, axis=0).max()) or 1.0

    def extent(distance: float) -> tuple[float, float, float]:
        rel = points + distance * forward  # points seen from the camera
        depth = rel @ forward
        if np.any(depth <= 0):
            return np.inf, np.inf, 0.0
        sx = (rel @ right) / (depth * half * aspect)
        sy = (rel @ up) / (depth * half)
        low, high = float(sy.min()), float(sy.max())
        return float(np.abs(sx).max()), (high - low) / 2, (high + low) / 2

    low, high = 0.01 * size, 100.0 * size
    for _ in range(60):
        mid = 0.5 * (low + high)
        sx, sy, _ = extent(mid)
        if sx <= 0.9 and sy <= 0.8:
            high = mid
        else:
            low = mid
    middle = extent(high)[2]
    return high, middle + 0.06


def _coarsen(terrain: pv.DataSet, max_points: int) -> pv.DataSet:
    """Keep every k-th node of a structured terrain so that it has at most ``max_points``.

    A terrain with more nodes than the frame has pixels costs render time and shows
    nothing more; the last row and column are kept, so the extent does not change.
    """
    if not isinstance(terrain, pv.StructuredGrid) or terrain.n_points <= max_points:
        return terrain
    rate = int(np.ceil(np.sqrt(terrain.n_points / max_points)))
    nx, ny, nz = terrain.dimensions
    extract = pv._vtk.vtkExtractGrid()
    extract.SetInputData(terrain)
    extract.SetVOI(0, nx - 1, 0, ny - 1, 0, nz - 1)
    extract.SetSampleRate(rate, rate, 1)
    extract.IncludeBoundaryOn()
    extract.Update()
    return pv.wrap(extract.GetOutput())


def _segments(cells: np.ndarray) -> np.ndarray:
    """Split a VTK lines array ``[n, id0, ..., id(n-1), n, ...]`` into point pairs (m, 2)."""
    pairs = []
    k = 0
    while k < cells.size:
        count = int(cells[k])
        ids = cells[k + 1 : k + 1 + count]
        pairs.append(np.column_stack([ids[:-1], ids[1:]]))
        k += 1 + count
    return np.vstack(pairs) if pairs else np.empty((0, 2), dtype=np.int64)


def _skirt(surface: pv.PolyData, bottom: float) -> pv.PolyData | None:
    """Side walls from the rim of ``surface`` down to ``z = bottom`` (a block, not a sheet).

    The walls take the rim's ``"rgb"`` colours, darkened; None when there is no rim.
    """
    rim = surface.extract_feature_edges(
        boundary_edges=True, feature_edges=False, manifold_edges=False, non_manifold_edges=False
    )
    if rim.n_lines == 0:
        return None
    lines = _segments(np.asarray(rim.lines))
    n = rim.n_points
    top = np.asarray(rim.points, dtype=float)
    low = top.copy()
    low[:, 2] = np.minimum(bottom, top[:, 2])
    faces = np.column_stack(
        [np.full(len(lines), 4), lines[:, 0], lines[:, 1], lines[:, 1] + n, lines[:, 0] + n]
    ).ravel()
    walls = pv.PolyData(np.vstack([top, low]), faces=faces)
    rgb = np.asarray(rim.point_data["rgb"], dtype=float) * 0.75
    walls.point_data["rgb"] = np.round(np.vstack([rgb, rgb * 0.8])).astype(np.uint8)
    return walls


def _off_walls(line: pv.PolyData, clearance: np.ndarray, origin, spacing) -> pv.PolyData:
    """Keep the segments of ``line`` whose ends are at least a cell from land.

    ``clearance`` (ny, nx) is each node's distance to the nearest land node in cells; where
    a patch lies against a wall its phi = 0 line runs less than a cell from land: that is a
    shore, not a front, and is left out.
    """
    if line.n_points == 0:
        return line
    points = np.asarray(line.points)
    at = [(points[:, 1] - origin[1]) / spacing[1], (points[:, 0] - origin[0]) / spacing[0]]
    keep = ndimage.map_coordinates(clearance, at, order=1, mode="nearest") >= 1.0 - 1e-6
    return _keep_segments(line, keep)


def _keep_segments(line: pv.PolyData, keep: np.ndarray) -> pv.PolyData:
    """Keep the segments of ``line`` whose two ends are ``keep`` (a bool per point)."""
    pairs = _segments(np.asarray(line.lines))
    pairs = pairs[keep[pairs].all(axis=1)]
    used, index = np.unique(pairs, return_inverse=True)
    cells = np.column_stack([np.full(len(pairs), 2), index.reshape(-1, 2)]).ravel()
    kept = pv.PolyData(np.asarray(line.points)[used], lines=cells if len(pairs) else None)
    for name in line.point_data.keys():
        kept.point_data[name] = np.asarray(line.point_data[name])[used]
    return kept


def water_polygon(shore: shapely.MultiPolygon, z: float) -> pv.PolyData:
    """Triangulate the outline's water at height ``z``, islands left out.

    A constrained Delaunay triangulation of the rings' own vertices: its edge is the
    outline, not the grid's cells.

    Parameters
    ----------
    shore : shapely.MultiPolygon
        The water in the grid's metres (:attr:`app.case.Case.shore`).
    z : float
        Height of the surface.

    Returns
    -------
    pyvista.PolyData
        Triangles.
    """
    corners = shapely.get_coordinates(shapely.constrained_delaunay_triangles(shore))
    corners = corners.reshape(-1, 4, 2)[:, :3].reshape(-1, 2)  # drop each closing vertex
    n = len(corners) // 3
    faces = np.column_stack([np.full(n, 3), np.arange(3 * n).reshape(n, 3)]).ravel()
    return pv.PolyData(np.column_stack([corners, np.full(len(corners), z)]), faces=faces)


def shore_lines(shore: shapely.MultiPolygon, z: float) -> pv.PolyData:
    """Draw the outline's rings (shores and islands) as closed polylines at height ``z``.

    Parameters
    ----------
    shore : shapely.MultiPolygon
        The water in the grid's metres.
    z : float
        Height of the lines.

    Returns
    -------
    pyvista.PolyData
        One closed polyline per ring; its points are the rings' vertices, in order.
    """
    points, lines, start = [], [], 0
    for polygon in shore.geoms:
        for ring in (polygon.exterior, *polygon.interiors):
            xy = np.asarray(ring.coords)[:-1]
            points.append(xy)
            lines += [len(xy) + 1, *range(start, start + len(xy)), start]
            start += len(xy)
    xy = np.vstack(points)
    return pv.PolyData(np.column_stack([xy, np.full(len(xy), z)]), lines=lines)


def carried(case: Case, times: np.ndarray) -> np.ndarray:
    """How far the drift has carried the water since the start, at ``times``.

    The drift averaged over the lake's water, integrated in time (trapezoids over a quarter
    of the output interval); the bloom's texture moves this far, so that a drifting patch
    carries its texture.

    Parameters
    ----------
    case : Case
        Its ``drift``, ``output_times`` and water.
    times : numpy.ndarray
        Seconds since the start.

    Returns
    -------
    numpy.ndarray
        (len(times), 2): east and north metres.
    """
    water = ~np.asarray(case.domain.solid, dtype=bool)
    times = np.atleast_1d(np.asarray(times, dtype=float))

    def mean(drift) -> np.ndarray:
        return np.array(
            [
                float(np.mean(np.broadcast_to(np.asarray(u, float), water.shape)[water]))
                for u in drift
            ]
        )

    if not callable(case.drift):
        return times[:, None] * mean(case.drift)[None, :]
    end = float(max(case.output_times[-1], times.max(initial=0.0)))
    samples = np.linspace(0.0, end, int(np.clip(4 * len(case.output_times), 2, 2001)))
    velocity = np.array([mean(case.drift(float(t))) for t in samples])
    steps = 0.5 * (velocity[1:] + velocity[:-1]) * np.diff(samples)[:, None]
    distance = np.vstack([np.zeros(2), np.cumsum(steps, axis=0)])
    return np.column_stack([np.interp(times, samples, distance[:, k]) for k in (0, 1)])


def _inside(lines: pv.PolyData, shore: shapely.MultiPolygon) -> pv.PolyData:
    """Keep the segments of ``lines`` whose two ends lie in the water of ``shore``."""
    if lines.n_points == 0:
        return lines
    points = np.asarray(lines.points)
    return _keep_segments(lines, shapely.contains_xy(shore, points[:, 0], points[:, 1]))


def _widen(bounds, fraction: float) -> tuple[float, float, float, float]:
    """Return shapely-style ``bounds`` (x0, y0, x1, y1) as (x0, x1, y0, y1), widened.

    Each side moves out by ``fraction`` of the longer side.
    """
    x0, y0, x1, y1 = bounds
    pad = fraction * max(x1 - x0, y1 - y0)
    return x0 - pad, x1 + pad, y0 - pad, y1 + pad


def _quad(bounds: tuple[float, float, float, float], z: float) -> pv.PolyData:
    x0, x1, y0, y1 = bounds
    points = np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]], dtype=float)
    return pv.PolyData(points, faces=[4, 0, 1, 2, 3])


class Scene:
    """The picture of a case: terrain, water, bloom texture, front line and caption.

    Parameters
    ----------
    case : Case
        What to draw; ``case.simulation`` is read on each :meth:`update`.
    off_screen : bool, optional
        Render without a window (frames and movies); the viewer passes False.
    bottom : float, optional
        Fraction of the window's height that the furniture leaves free at the bottom (the
        viewer's status line).
    panel : float, optional
        Fraction of the window's width on the right that the cameras keep the lake out of
        (the viewer's side panel of chart and slider).
    anti_aliasing : bool, optional
        Smooth the edges of each :meth:`screenshot` when ``render.anti_aliasing`` is on too
        (frames: :func:`app.render.antialias.smooth_edges`); the viewer turns it off, as
        its window shows the render itself.

    Attributes
    ----------
    plotter : pyvista.Plotter
        The plotter holding every actor.
    bloom : app._texture.BloomImage
        The RGBA image behind the bloom texture (``bloom.rgba``, rows south to north).
    front : pyvista.PolyData
        The phi = 0 isoline as drawn (updated in place).
    past_fronts : pyvista.PolyData or None
        Earlier fronts drawn as thin lines (:meth:`show_past_fronts`), None when hidden.
    shore : pyvista.PolyData or None
        The shore drawn from the lake outline (its projected rings), None without one
        (a lake from an image: the shore is then the grid's, smoothed).
    watch : app.outputs.points.WatchPoints or None
        Followed watch points: their first arrival, shown beside each once reached (set by
        the run and the viewer; without it the points are marked with their names only).
    point_labels : list of str
        The watch points' labels as drawn.
    furniture : app.render.furniture.Furniture or None
        Scale bar, north arrow, legend, credit line and wind arrow (None with
        ``render.furniture = false``).
    arrows : app.render.arrows.DriftArrows or None
        The drift's arrows and their key (``render.drift_arrows``; None without).
    """

    def __init__(
        self,
        case: Case,
        *,
        off_screen: bool = True,
        bottom: float = 0.0,
        panel: float = 0.0,
        anti_aliasing: bool = True,
    ) -> None:
        self.case = case
        self._panel = float(panel)
        options = case.render
        domain = case.domain
        nx, ny, _ = domain.grid.dimensions
        dx, dy, _ = domain.grid.spacing
        ox, oy, _ = domain.grid.origin
        self._solid = np.asarray(domain.solid, dtype=bool).reshape(ny, nx)
        self._land = _soften(self._solid)
        self._shore = case.shore
        # each land node's nearest water node: with an outline, the bloom reaches its shore
        self._nearest_water = (
            ndimage.distance_transform_edt(
                self._solid, return_distances=False, return_indices=True
            )
            if self._shore is not None and self._solid.any() and not self._solid.all()
            else None
        )
        self._cell = float(min(dx, dy))
        self._clearance = (
            ndimage.distance_transform_edt(~self._solid)
            if self._solid.any()
            else np.full(self._solid.shape, np.inf)
        )
        self.bounds = (ox, ox + (nx - 1) * dx, oy, oy + (ny - 1) * dy)
        extent = max(self.bounds[1] - self.bounds[0], self.bounds[3] - self.bounds[2], 1e-9)
        self._lift = 2e-4 * extent  # keeps the overlays off the water in depth

        self.plotter = pv.Plotter(
            off_screen=off_screen, window_size=list(options.size), theme=_theme()
        )
        self.plotter.enable_lightkit()
        # on the read-back picture: OSMesa renders no MSAA, VTK's FXAA leaves the 2D
        # furniture jagged, and SSAA draws five times the pixels (app.render.antialias)
        self._anti_aliasing = anti_aliasing and options.anti_aliasing
        self.plotter.set_background(BACKGROUND_RGB, top=SKY_RGB)

        # Display copy of phi on the grid's geometry (the viewer shows cached states).
        self._grid = pv.ImageData(
            dimensions=(nx, ny, 1), spacing=(dx, dy, 1.0), origin=(ox, oy, 0)
        )
        self._grid.point_data["phi"] = np.zeros(nx * ny)
        self._phi = self._grid.point_data["phi"].reshape(ny, nx)

        self._top = 0.0
        self._frame = self.bounds  # what the cameras fit: the grid, and the terrain if any
        self._add_land(case, options.vertical_exaggeration)
        if self._shore is not None:
            # the cameras fit the lake (a 4 % margin); the land goes on beyond the grid
            self._frame = _widen(self._shore.bounds, 0.04)
            x0, x1, y0, y1 = _widen(self._shore.bounds, 3.0)
            self.plotter.add_mesh(
                _quad((x0, x1, y0, y1), -2.0 * self._lift),
                color=LAND_RGB if case.terrain is None else _FLAT_DEM_RGB,
                lighting=False,
                name="land",
            )
        x0, x1, y0, y1 = self._frame
        self._corners = np.array(
            [[x, y, z] for x in (x0, x1) for y in (y0, y1) for z in (0.0, self._top)]
        )
        water = (
            _quad(self.bounds, 0.0)
            if self._shore is None
            else water_polygon(self._shore, 0.5 * self._lift)
        )
        self.plotter.add_mesh(water, color=WATER_RGB, ambient=0.2, specular=0.3, name="water")
        self._water = water
        self.shore = None
        if self._shore is not None:
            self.shore = shore_lines(self._shore, 1.8 * self._lift)
            self.plotter.add_mesh(
                self.shore,
                color=SHORE_RGB,
                line_width=max(1.0, options.size[1] / 640.0),
                lighting=False,
                name="shore",
            )
        self._add_bloom(options, water)
        self.front = pv.PolyData()
        front = self.plotter.add_mesh(
            self.front,
            color=options.front_color,
            line_width=float(np.clip(options.size[1] / 480.0, 1.0, 3.0)),
            lighting=False,
            name="front",
        )
        front.visibility = options.front
        self._text = self.plotter.add_text(
            "", position=(0.015, 0.985), viewport=True, color=TEXT_RGB, name="caption"
        )
        self._text.prop.font_size = max(9, int(round(options.size[1] / 40)))
        self._text.prop.justification_vertical = "top"
        self.watch = None
        self._carry: tuple[np.ndarray, np.ndarray] | None = None
        self.past_fronts = None
        self.arrival_shown = False
        self._layers: dict[str, pv.ImageData] = {}
        self.point_labels: list[str] = []
        self._points_xyz = np.zeros((len(case.points), 3))
        if case.points:
            x, y = case.projection.forward(
                np.array([p.lon for p in case.points]), np.array([p.lat for p in case.points])
            )
            self._points_xyz[:, 0], self._points_xyz[:, 1] = x, y
            self._points_xyz[:, 2] = 3.0 * self._lift
        self.arrows = None
        if options.drift_arrows:
            self.arrows = DriftArrows(
                self.plotter, case, 1.7 * self._lift, bottom=bottom, panel=self._panel
            )
        if options.growth_underlay and np.ndim(case.growth) == 2:
            self._show_growth(np.asarray(case.growth, dtype=float))
        self.furniture = None
        if options.furniture:
            self.furniture = Furniture(
                self.plotter, case, bottom=bottom, legend=self._legend(case)
            )
        self.set_camera(options.camera)
        self.update()

    # -- construction -------------------------------------------------------------------

    def _legend(self, case: Case) -> list[tuple[str, tuple[float, float, float], str]]:
        options = case.render
        land = LAND_RGB if case.terrain is None else tuple(land_colors([20.0])[0] / 255.0)
        entries = [("bloom", options.bloom_color, "rectangle")]
        if options.front:
            entries.append(("front", options.front_color, "-"))
        if case.basemap is None or case.terrain is not None:  # a picture shows its own
            entries += [("water", WATER_RGB, "rectangle"), ("land", land, "rectangle")]
        if case.points:
            entries.append(("watch point", POINT_RGB, "circle"))
        if options.drift_arrows:
            entries.append(("drift", ARROW_RGB, "arrow"))
        return entries

    def _add_land(self, case: Case, exaggeration: float) -> None:
        if case.terrain is not None:
            width, height = case.render.size
            # a terrain node per 2 x 2 pixels at most
            land = _surface(_coarsen(case.terrain, width * height // 4))
            height = np.asarray(land.points[:, 2], dtype=float)
            points = land.points.copy()
            # land above the water is exaggerated; anything at or below it sinks under it
            points[:, 2] = np.where(height > 0, height * exaggeration, height - self._lift)
            land.points = points
            self._top = float(max(points[:, 2].max(), 0.0))
            b = land.bounds
            self._frame = (
                min(self.bounds[0], b[0]),
                max(self.bounds[1], b[1]),
                min(self.bounds[2], b[2]),
                max(self.bounds[3], b[3]),
            )
            if self._shore is not None:
                # land within a cell and a half of water: a flat beach at the water level,
                # under the outline's water, whose edge is then the shore drawn
                near = self._beach(np.asarray(land.points))
                points[near, 2] = np.minimum(points[near, 2], 0.0)
                land.points = points
            shade = _SHADE_FLOOR + (1 - _SHADE_FLOOR) * hillshade(land)  # none left black
            colour = land_colors(np.maximum(height, 0.0)) * shade[:, None]
            land.point_data["rgb"] = np.round(colour).astype(np.uint8)
            # the shade is the map's (lit from the north-west), not the scene's lights
            self.plotter.add_mesh(land, scalars="rgb", rgb=True, lighting=False, name="terrain")
            skirt = _skirt(land, -self._lift)
            if skirt is not None:
                self.plotter.add_mesh(skirt, scalars="rgb", rgb=True, name="terrain_sides")
            return
        if self._shore is not None:
            return  # the land is the plain under the whole scene
        if case.basemap is not None:
            self._add_basemap(*case.basemap)
            return  # the picture shows the land
        if not self._solid.any():
            return
        ny, nx = self._solid.shape
        flat = _node_quads(nx, ny, self._grid.points)
        flat.point_data["solid"] = self._land.ravel()
        land = flat.clip_scalar(scalars="solid", value=0.5, invert=False)
        land.points[:, 2] = 0.5 * self._lift
        self.plotter.add_mesh(land, color=LAND_RGB, name="land")

    def _add_basemap(self, rgb: np.ndarray, extent: tuple[float, float, float, float]) -> None:
        """Drape the lake's picture (rows south to north) over ``extent``, under the bloom.

        Unlit, so that the frame shows the picture's own colours; above the water's plane,
        which it hides, as the paper composites the pollutant over the real scene.
        """
        height, width = rgb.shape[:2]
        image = pv.ImageData(dimensions=(width, height, 1))
        image.point_data["rgb"] = np.ascontiguousarray(rgb, dtype=np.uint8).reshape(-1, 3)
        texture = pv.Texture(image)
        texture.interpolate = True
        texture.repeat = False
        ground = _quad(extent, 0.5 * self._lift)
        ground.active_texture_coordinates = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
        self.plotter.add_mesh(ground, texture=texture, lighting=False, name="basemap")

    def _beach(self, points: np.ndarray) -> np.ndarray:
        """Whether each point (n, 3) is within a cell and a half of a water node."""
        dx, dy, _ = self._grid.spacing
        ox, oy, _ = self._grid.origin
        at = [(points[:, 1] - oy) / dy, (points[:, 0] - ox) / dx]
        inland = ndimage.distance_transform_edt(self._solid)  # cells to the nearest water
        return ndimage.map_coordinates(inland, at, order=1, mode="nearest") <= 1.5

    def _density(self) -> np.ndarray | None:
        """Return the observed density to draw (beyond the grid's water: its nearest's)."""
        density = self.case.observed_density
        if density is None or self._nearest_water is None:
            return density
        return np.asarray(density)[tuple(self._nearest_water)]

    def _add_bloom(self, options, water: pv.PolyData) -> None:
        self.bloom = BloomImage(
            # an outline clips the bloom itself; without one, the grid's land does
            self._land if self._shore is None else np.zeros_like(self._land),
            (self._grid.spacing[0], self._grid.spacing[1]),
            options.bloom_color,
            options.bloom_opacity,
            feather=options.feather,
            density=self._density(),
        )
        height, width = self.bloom.shape
        image = pv.ImageData(dimensions=(width, height, 1))
        image.point_data["rgba"] = self.bloom.rgba.reshape(-1, 4)
        # the image's array is the BloomImage buffer's copy; keep a view of VTK's memory
        self._texels = image.point_data["rgba"].reshape(height, width, 4)
        self.bloom.rgba = self._texels
        self._texture_image = image
        self.texture = pv.Texture(image)
        self.texture.interpolate = True
        self.texture.mipmap = False
        self.texture.repeat = False
        overlay = self._overlay(water, self._lift, (height, width))
        self.plotter.add_mesh(overlay, texture=self.texture, lighting=False, name="bloom")

    def _overlay(self, water: pv.PolyData, z: float, texels: tuple[int, int]) -> pv.PolyData:
        """Copy ``water`` to height ``z``, mapping an image of ``texels`` onto the grid.

        The first and last texel centres lie on the grid's edges.
        """
        height, width = texels
        overlay = water.copy()
        overlay.points[:, 2] = z
        x0, x1, y0, y1 = self.bounds
        fx = (overlay.points[:, 0] - x0) / max(x1 - x0, 1e-12)
        fy = (overlay.points[:, 1] - y0) / max(y1 - y0, 1e-12)
        overlay.active_texture_coordinates = np.column_stack(
            [(0.5 + fx * (width - 1)) / width, (0.5 + fy * (height - 1)) / height]
        )
        return overlay

    # -- per frame ----------------------------------------------------------------------

    def update(
        self,
        phi: np.ndarray | None = None,
        time: float | None = None,
        area_m2: float | None = None,
    ) -> None:
        """Redraw from the simulation, or from a given state, updating actors in place.

        Parameters
        ----------
        phi : numpy.ndarray, optional
            Level set (ny, nx) to show; by default the simulation's current ``phi``.
        time : float, optional
            Simulated seconds for the caption; by default the simulation's ``time``.
        area_m2 : float, optional
            Covered area for the caption; by default the simulation's ``covered_area()``
            when showing its own state, else the area of the water nodes with phi <= 0.
        """
        sim = self.case.simulation
        own = phi is None
        phi = np.asarray(sim.phi if own else phi, dtype=float).reshape(self._phi.shape)
        time = float(sim.time) if time is None else float(time)
        if area_m2 is None:
            if own:
                area_m2 = float(sim.covered_area())
            else:
                dx, dy, _ = self._grid.spacing
                area_m2 = float(np.count_nonzero((phi <= 0) & ~self._solid) * dx * dy)

        self._phi[...] = self._shown(phi)
        self._grid.point_data["phi"].Modified()

        self.bloom.update(self._phi, self._carried(time))
        self._texture_image.point_data["rgba"].Modified()
        self._texture_image.Modified()

        self.front.copy_from(self._front_of(self._grid, 2.0 * self._lift))
        self._text.input = caption(self.case, time, area_m2)
        self._draw_points(time)
        if self.furniture is not None:
            self.furniture.update(time)
        if self.arrows is not None:
            self.arrows.update(time)
        if self.arrival_shown:
            self._draw_arrival(time)
        self.time = time
        self.area_m2 = area_m2

    def _carried(self, time: float) -> tuple[float, float]:
        """How far the drift has carried the water by ``time`` (east, north metres)."""
        if self._carry is None:  # once: at the output times, linear in between
            times = np.asarray(self.case.output_times, dtype=float)
            self._carry = (times, carried(self.case, times))
        times, distance = self._carry
        east, north = (float(np.interp(time, times, distance[:, k])) for k in (0, 1))
        return east, north

    def _shown(self, phi: np.ndarray) -> np.ndarray:
        """Return the phi drawn for a state: land takes its nearest water, or is a wall."""
        if self._nearest_water is not None:
            # the outline's water beyond the grid's takes its nearest water node's state
            return phi[tuple(self._nearest_water)]
        # land is a wall: no bloom and no front on it
        return np.where(self._solid, np.maximum(phi, 0.5 * self._cell), phi)

    def _front_of(self, grid: pv.ImageData, z: float) -> pv.PolyData:
        """Contour the drawn phi of ``grid`` at 0, left out along walls, at height ``z``."""
        front = grid.contour([0.0], scalars="phi", method="contour")
        front = _off_walls(front, self._clearance, self._grid.origin, self._grid.spacing)
        if front.n_points:
            front.points[:, 2] = z
        return front

    def front_of(self, phi: np.ndarray) -> pv.PolyData:
        """Return the front of a state as :meth:`update` would draw it (for past fronts).

        Parameters
        ----------
        phi : numpy.ndarray
            Level set (ny, nx).

        Returns
        -------
        pyvista.PolyData
            Its phi = 0 line, left out where it runs along a wall.
        """
        grid = pv.ImageData(
            dimensions=self._grid.dimensions,
            spacing=self._grid.spacing,
            origin=self._grid.origin,
        )
        shown = self._shown(np.asarray(phi, dtype=float).reshape(self._phi.shape))
        grid.point_data["phi"] = shown.ravel()
        return self._front_of(grid, 1.9 * self._lift)

    def show_past_fronts(self, fronts: list[pv.PolyData] | None) -> None:
        """Draw earlier fronts as thin lines (the paper's Fig. 6), or hide them with None.

        Parameters
        ----------
        fronts : list of pyvista.PolyData or None
            Fronts from :meth:`front_of`, the oldest first; None or an empty list hides
            them.
        """
        lines = pv.merge([f for f in fronts or () if f.n_points]) if fronts else None
        if lines is None or lines.n_points == 0:
            self.plotter.remove_actor("past fronts", render=False)
            self.past_fronts = None
            return
        colour = tuple(0.6 * np.asarray(self.case.render.front_color, dtype=float))
        self.plotter.add_mesh(
            lines,
            color=colour,
            line_width=0.75,
            lighting=False,
            name="past fronts",
            reset_camera=False,
        )
        self.past_fronts = lines

    def show_arrival(self, shown: bool) -> None:
        """Show or hide the arrival-time map (hours, with a colour bar) over the water.

        It shows the simulation's :attr:`solver.Simulation.arrival` as of the time drawn:
        points first covered later than that are left clear.
        """
        self.arrival_shown = bool(shown)
        if self.arrival_shown:
            self._draw_arrival(self.time)
        else:
            self.show_layer(ARRIVAL_TITLE, None)

    def _draw_arrival(self, time: float) -> None:
        arrival = np.asarray(self.case.simulation.arrival)
        hours = np.where(arrival <= time + 1e-6, arrival / 3600.0, np.nan)
        top = max(float(self.case.output_times[-1]) / 3600.0, 1e-6)
        self.show_layer(
            ARRIVAL_TITLE,
            hours,
            clim=(0.0, top),
            cmap="viridis",
            fmt="%.0f" if top >= 5 else "%.1f",
        )

    def _show_growth(self, growth: np.ndarray) -> None:
        """Draw the growth raster (m/s at the nodes) under the bloom, in m/h."""
        per_hour = growth * 3600.0
        water = per_hour[~self._solid]
        low, high = (float(water.min()), float(water.max())) if water.size else (0.0, 1.0)
        if low < 0 < high:  # growth and die-off: white at 0
            top = max(-low, high)
            low, high, cmap = -top, top, "RdBu_r"
        else:
            cmap = "YlOrRd"
        if high - low < 1e-9:
            low, high = low - 0.5, high + 0.5
        self.show_layer(
            GROWTH_TITLE,
            per_hour,
            clim=(low, high),
            cmap=cmap,
            fmt="%.0f" if high - low >= 20 else "%.1f",
            under=True,
        )

    def show_layer(
        self,
        title: str,
        values: np.ndarray | None,
        *,
        clim: tuple[float, float] = (0.0, 1.0),
        cmap: str = "viridis",
        levels: tuple[float, ...] = (),
        fmt: str = "%.1f",
        clear: np.ndarray | None = None,
        under: bool = False,
    ) -> None:
        """Show a colour-mapped field over the water with a colour bar; None hides it.

        Parameters
        ----------
        title : str
            The layer's name and its colour bar's title ("arrival (h)", "P(covered)").
        values : ndarray (ny, nx) or None
            Values at the grid's points; NaN (and land) is left clear. None removes the
            layer. Calling again with new values updates it in place.
        clim : pair of float, optional
            The colour map's range.
        cmap : str, optional
            A matplotlib colour map name.
        levels : tuple of float, optional
            Values at which contour lines are drawn over it (where there is no value, the
            nearest value is taken, so that lines stop at a shore instead of following it).
        fmt : str, optional
            The colour bar's number format.
        clear : ndarray of bool (ny, nx), optional
            Points left clear whose values the contour lines still follow (P = 0 around
            an ensemble's probability).
        under : bool, optional
            Draw the layer under the bloom (a growth raster) instead of over it. Each
            layer's colour bar goes left of those already shown.
        """
        layer = self._layers.get(title)
        if values is None:
            if layer is not None:
                self.plotter.remove_actor(f"layer {title}")
                self.plotter.remove_actor(f"layer {title} clipped")
                self.plotter.remove_actor(f"layer {title} lines")
                self.plotter.remove_scalar_bar(title)
                del self._layers[title]
            return
        shown = np.where(self._solid, np.nan, np.asarray(values, dtype=float)).ravel()
        coloured = shown if clear is None else np.where(np.ravel(clear), np.nan, shown)
        if layer is None:
            nx, ny, _ = self._grid.dimensions
            # over the bloom (or over the water, under it), under the front
            layer = pv.ImageData(
                dimensions=(nx, ny, 1),
                spacing=self._grid.spacing,
                origin=(*self._grid.origin[:2], (0.75 if under else 1.5) * self._lift),
            )
            layer.point_data[title] = coloured
            bars = len(self._layers)
            self._layers[title] = layer
            self.plotter.add_mesh(
                layer,
                scalars=title,
                cmap=cmap,
                clim=clim,
                nan_opacity=0.0,
                lighting=False,
                name=f"layer {title}",
                opacity=0.85,
                scalar_bar_args={
                    "title": title,
                    "vertical": True,
                    "position_x": 0.9 - 0.1 * bars,
                    "position_y": 0.3,
                    "height": 0.4,
                    "width": 0.05,
                    "color": TEXT_RGB,
                    "fmt": fmt,
                    "n_labels": 5,
                    "label_font_size": max(8, round(self.case.render.size[1] / 55)),
                    "title_font_size": max(8, round(self.case.render.size[1] / 50)),
                },
            )
        else:
            layer.point_data[title][:] = coloured
            layer.point_data[title].Modified()
        if self._shore is not None:
            self._clip_layer(title, coloured)
        if levels:
            # where there is no value (land), the nearest value: lines do not follow shores
            blank = np.isnan(shown).reshape(self._solid.shape)
            filled = np.asarray(shown).reshape(blank.shape)
            if blank.any() and not blank.all():
                nearest = ndimage.distance_transform_edt(
                    blank, return_distances=False, return_indices=True
                )
                filled = filled[tuple(nearest)]
            source = layer.copy(deep=False)
            source.point_data.clear()
            source.point_data[title] = filled.ravel()
            lines = source.contour(list(levels), scalars=title, method="contour")
            if self._shore is not None:
                lines = _inside(lines, self._shore)
            if lines.n_points:
                lines.points[:, 2] = 1.8 * self._lift
            self.plotter.add_mesh(
                lines,
                color=TEXT_RGB,
                line_width=1.5,
                lighting=False,
                name=f"layer {title} lines",
                reset_camera=False,
            )

    def _clip_layer(self, title: str, coloured: np.ndarray) -> None:
        """Draw layer ``title`` as a texture on the outline's water, not on the grid.

        The grid's actor then only holds the colour map (its colour bar) and is hidden;
        the outline's water beyond the grid's takes its nearest water node's colour.
        """
        actor = self.plotter.actors[f"layer {title}"]
        actor.visibility = False
        ny, nx = self._solid.shape
        values = np.asarray(coloured, dtype=float).reshape(ny, nx)
        if self._nearest_water is not None:
            values = np.where(self._solid, values[tuple(self._nearest_water)], values)
        table = actor.mapper.lookup_table
        rgba = pv.convert_array(table.MapScalars(pv.convert_array(values.ravel()), 0, -1))
        rgba[np.isnan(values.ravel()), 3] = 0  # clear, as nan_opacity = 0 leaves it
        name = f"layer {title} clipped"
        if name in self.plotter.actors:
            texture = self.plotter.actors[name].texture
            image = texture.to_image()
            image.point_data[image.point_data.active_scalars_name][:] = rgba
            image.point_data[image.point_data.active_scalars_name].Modified()
            texture.Modified()
            return
        image = pv.ImageData(dimensions=(nx, ny, 1))
        image.point_data["rgba"] = rgba
        texture = pv.Texture(image)
        texture.interpolate = True
        texture.repeat = False
        self.plotter.add_mesh(
            self._overlay(self._water, self._layers[title].origin[2], (ny, nx)),
            texture=texture,
            lighting=False,
            opacity=actor.prop.opacity,
            name=name,
            reset_camera=False,
        )

    def _draw_points(self, time: float) -> None:
        """Mark the watch points with their names, and their arrival once reached."""
        if not self.case.points:
            return
        first = None if self.watch is None else self.watch.tracker.first
        labels = []
        for k, p in enumerate(self.case.points):
            if first is not None and first[k] <= time + 1e-6:
                reached = f"+{first[k] / 3600:.1f} h"  # no start of its own: elapsed only
                if self.case.dated:
                    when = self.case.start + timedelta(seconds=float(first[k]))
                    reached = f"{when:%d %b %H:%M} ({reached})"
                labels.append(f"{p.name}\nreached {reached}")
            else:
                labels.append(p.name)
        if labels == self.point_labels:
            return
        self.point_labels = labels
        size = self.case.render.size[1]
        self.plotter.add_point_labels(
            self._points_xyz,
            labels,
            name="points",
            font_size=max(9, round(size / 55)),
            point_size=max(6.0, size / 90),
            point_color=POINT_RGB,
            text_color=TEXT_RGB,
            shape_color="white",
            shape_opacity=0.75,
            render_points_as_spheres=False,
            always_visible=True,
            margin=2,
        )

    def set_camera(self, preset: CameraPreset) -> None:
        """Point the camera: ``"top"`` (map view, north up) or ``"oblique"`` (from the south).

        Parameters
        ----------
        preset : {"top", "oblique"}
            The camera preset.
        """
        if preset not in ("top", "oblique"):
            raise ValueError(f"camera preset must be 'top' or 'oblique', not {preset!r}")
        x0, x1, y0, y1 = self._frame
        centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2, 0.0])
        width, depth = x1 - x0, y1 - y0
        camera = self.plotter.camera
        # the map's part of the window: its left, beside any side panel
        aspect = self.case.render.size[0] / self.case.render.size[1] * (1.0 - self._panel)
        if preset == "top":
            self.plotter.enable_parallel_projection()
            # a little low: the caption is at the top; left of a panel
            camera.SetWindowCenter(self._panel, 0.05)
            camera.focal_point = tuple(centre)
            camera.position = tuple(centre + [0.0, 0.0, 2.0 * max(width, depth)])
            camera.up = (0.0, 1.0, 0.0)
            camera.parallel_scale = 0.5 * max(depth, width / aspect) / 0.88
        else:
            self.plotter.disable_parallel_projection()
            elevation = np.radians(OBLIQUE_ELEVATION_DEG)
            toward = np.array([0.0, -np.cos(elevation), np.sin(elevation)])
            distance, shift = _fit_oblique(
                self._corners - centre, elevation, OBLIQUE_VIEW_ANGLE_DEG, aspect
            )
            camera.view_angle = OBLIQUE_VIEW_ANGLE_DEG
            camera.focal_point = tuple(centre)
            camera.position = tuple(centre + distance * toward)
            camera.up = (0.0, 0.0, 1.0)
            camera.SetWindowCenter(self._panel, shift)
        self.plotter.reset_camera_clipping_range()
        self.camera = preset

    def screenshot(self) -> np.ndarray:
        """Render and return the picture, its edges smoothed when anti-aliasing is on.

        Returns
        -------
        numpy.ndarray
            uint8 array (height, width, 3).
        """
        with held():  # the furniture's observers run inside VTK's render
            self.plotter.render()
            image = self.plotter.screenshot(return_img=True)
        image = np.ascontiguousarray(image[..., :3], dtype=np.uint8)
        return smooth_edges(image) if self._anti_aliasing else image

    def close(self) -> None:
        """Release the plotter and its window."""
        self.plotter.close()

    def __enter__(self) -> Scene:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

"""From a scenario to a ready-to-run :class:`~app.case.Case`: lake, grid, patches, forcing.

This is where the packages meet (gis -> solver -> app): the lake outline is projected and
rasterised by gis, the patches and forcing are put on the grid, and a solver.Simulation is
built at time 0.
"""

from __future__ import annotations

import dataclasses
from datetime import datetime, timezone

import numpy as np
import shapely
from scipy import ndimage

import gis
import solver
from app import forcing, units
from app.case import Case
from app.errors import ScenarioError
from app.render.density import observed_density
from app.render.furniture import data_credits, wind_function
from app.scenario import DEFAULT_START, Scenario
from gis.bloom import BloomStart, read_bloom_phi
from gis.gazetteer import lake_name, time_zone

__all__ = [
    "MAX_RUN_STEPS",
    "auto_seed",
    "build_case",
    "grid_lonlat",
    "initial_phi",
    "initial_start",
    "lake_grid",
    "local_start",
    "make_drift",
    "make_growth",
    "make_terrain",
    "picture_on_grid",
    "place_name",
    "projected_shore",
    "start_time",
]


#: Most solver steps a run may take (at a few milliseconds a step, about an hour): a
#: duration or max_dt that asks for more would not end in any useful time.
MAX_RUN_STEPS = 1_000_000
#: Grid cells a seed's radius needs for its area and drift not to depend on the grid.
SEED_CELLS = 2
#: Most texels along a side of the picture draped under an image lake (a 1280x960 frame
#: shows the lake on fewer pixels than this).
BASEMAP_TEXELS = 1024


def lake_grid(
    scenario: Scenario,
    notes: list[str] | None = None,
    shore: list | None = None,
    basemap: list | None = None,
) -> tuple[solver.Domain, gis.Projection, str]:
    """Return the boundary grid, the projection and a name for the scenario's lake.

    Parameters
    ----------
    scenario : Scenario
        Its ``lake`` and ``grid`` sections are used.
    notes : list of str, optional
        Where to add the outline's notes (what was repaired or left out of it).
    shore : list, optional
        Where to add the outline's water projected to the grid's metres, a
        shapely.MultiPolygon (nothing for a lake from an image).
    basemap : list, optional
        Where to add, for a lake from an image, the picture placed on the grid as
        :func:`picture_on_grid` gives it (nothing for an outline).

    Returns
    -------
    domain : solver.Domain
        The boundary grid in the projection's metres.
    projection : gis.Projection
        Azimuthal equidistant about the lake's centre.
    name : str
        The lake's name, as the outline file gives it; for a built-in lake (whose GSHHG
        name is an id) or a file without a name, the gazetteer's name of the lake
        (:func:`gis.gazetteer.lake_name`), else its place and area (:func:`place_name`).
    """
    lake, grid = scenario.lake, scenario.grid
    if lake.image is not None:
        return _image_grid(scenario, basemap)
    if lake.file is not None:
        if not lake.file.is_file():
            raise ScenarioError(f"lake outline file {str(lake.file)!r} not found")
        outline = gis.read_outline(lake.file)
    else:
        outline = gis.lake_at(*lake.lake_at)
    if notes is not None:
        notes.extend(outline.notes)
    projection = gis.Projection.for_outline(outline)
    size = {"spacing": grid.spacing} if grid.spacing is not None else {"cells": grid.cells}
    solid, spacing, origin = gis.rasterize(outline, projection, margin=grid.margin, **size)
    if shore is not None:
        shore.append(projected_shore(outline, projection))
    if solid.all():
        raise ScenarioError(
            f"{scenario.source}: the lake has no water cell on a grid of {spacing:g} m; "
            "use more cells or a smaller spacing"
        )
    domain = solver.Domain(solid, spacing, origin)
    name = outline.name if lake.file is not None else ""
    if not name:
        west, south, east, north = outline.bounds
        lon, lat = lake.lake_at or ((west + east) / 2, (south + north) / 2)
        area = domain.water_area()
        name = lake_name(outline.bounds, area, (lon, lat)) or place_name(lon, lat, area)
    return domain, projection, name


def place_name(lon: float, lat: float, area_m2: float) -> str:
    """Name a lake by its place and area: ``lake at 6.50 E 46.45 N, 538 km²``.

    Parameters
    ----------
    lon, lat : float
        A point of the lake, degrees.
    area_m2 : float
        Its water area (the one the captions' "% of the lake" use).

    Returns
    -------
    str
        The title.
    """
    ew = f"{abs(lon):.2f} {'W' if lon < 0 else 'E'}"
    ns = f"{abs(lat):.2f} {'S' if lat < 0 else 'N'}"
    return f"lake at {ew} {ns}, {area_m2 / 1e6:,.0f} km\u00b2"


def projected_shore(outline: gis.Outline, projection: gis.Projection) -> shapely.MultiPolygon:
    """Return an outline's water in a projection's metres: its rings, islands as holes.

    Parameters
    ----------
    outline : gis.Outline
        The lake in lon/lat.
    projection : gis.Projection
        Lon/lat to metres.

    Returns
    -------
    shapely.MultiPolygon
        One polygon per outline polygon, every vertex projected (none added or removed).
    """

    def ring(lonlat: np.ndarray) -> np.ndarray:
        return np.column_stack(projection.forward(lonlat[:, 0], lonlat[:, 1]))

    return shapely.MultiPolygon(
        [(ring(p.exterior), [ring(h) for h in p.holes]) for p in outline.polygons]
    )


def picture_on_grid(
    image: gis.GeoImage, domain: solver.Domain, projection: gis.Projection | None = None
) -> tuple[np.ndarray, tuple[float, float, float, float]]:
    """Place a lake's picture on its grid, to drape it under the bloom.

    A georeferenced picture is sampled as :func:`gis.voxelize_geoimage` samples it for the
    boundary grid (each texel's centre through the projection to the picture's pixel),
    at about the picture's own resolution and at most :data:`BASEMAP_TEXELS` a side; one
    without georeference covers the whole grid, as :func:`gis.voxelize_image` lays it.

    Parameters
    ----------
    image : gis.GeoImage
        The lake's picture.
    domain : solver.Domain
        The grid built from it.
    projection : gis.Projection, optional
        The grid's projection; needed for a georeferenced picture.

    Returns
    -------
    rgb : numpy.ndarray
        uint8 (h, w, 3), row 0 south; grey off the picture.
    extent : tuple of float
        (x0, x1, y0, y1), the outer edges of the texels in the grid's metres: the grid's
        cells' outer edges.
    """
    ny, nx = domain.shape
    dx, dy = domain.spacing
    ox, oy = domain.origin
    extent = (ox - dx / 2, ox + (nx - 0.5) * dx, oy - dy / 2, oy + (ny - 0.5) * dy)
    pixels = _rgb8(image.pixels)
    h, w = image.shape
    if not image.georeferenced:
        step = int(np.ceil(max(h, w) / BASEMAP_TEXELS))
        return np.ascontiguousarray(pixels[::-1][::step, ::step]), extent
    image = dataclasses.replace(image, pixels=pixels)
    a, d, b, e, _, _ = image.transform
    pixel = np.sqrt(abs(a * e - b * d))  # the picture's pixel, in its CRS's units
    if image.crs is None or not image.crs.is_projected:
        pixel *= 111_320.0 * np.cos(np.radians(projection.lat0))  # degrees: about, in metres
    per_cell = np.clip(np.ceil(max(dx, dy) / pixel), 1, BASEMAP_TEXELS)
    texels = min(BASEMAP_TEXELS, int(max(nx, ny) * per_cell))
    scale = texels / max(nx, ny)
    tx, ty = max(1, round(nx * scale)), max(1, round(ny * scale))
    sx, sy = (extent[1] - extent[0]) / tx, (extent[3] - extent[2]) / ty
    rgb, inside = gis.sample_image(
        image, projection, (ty, tx), (sx, sy), (extent[0] + sx / 2, extent[2] + sy / 2)
    )
    rgb = np.where(inside[..., None], rgb, np.uint8(200))
    return np.ascontiguousarray(rgb, dtype=np.uint8), extent


def _rgb8(pixels: np.ndarray) -> np.ndarray:
    """Return a picture's pixels as uint8 RGB (h, w, 3), to show.

    One band is drawn grey; pixels of another type than uint8 (a float GeoTIFF) are
    stretched from their lowest value to their highest, as :func:`gis.read_image` stretches
    a 16-bit PNG (a cast would wrap them, or make a float picture black).
    """
    pixels = np.asarray(pixels)
    if pixels.dtype != np.uint8:
        values = pixels.astype(float)
        finite = np.isfinite(values)
        low, high = (values[finite].min(), values[finite].max()) if finite.any() else (0, 0)
        scale = 255.0 / (high - low) if high > low else 0.0
        pixels = np.rint((np.where(finite, values, low) - low) * scale).astype(np.uint8)
    if pixels.ndim == 2:
        pixels = pixels[..., None]
    return pixels[..., :3] if pixels.shape[2] >= 3 else np.repeat(pixels[..., :1], 3, 2)


def _image_grid(
    scenario: Scenario, basemap: list | None = None
) -> tuple[solver.Domain, gis.Projection, str]:
    """Return the boundary grid of a top-view image: georeferenced, or scaled by lake.width."""
    from gis.image import read_image, voxelize_geoimage, voxelize_image

    lake, grid = scenario.lake, scenario.grid
    image = read_image(lake.image, crs=lake.crs, world_file=lake.world_file)
    name = lake.image.stem
    if image.georeferenced:
        h, w = image.shape
        cols = np.array([-0.5, w - 0.5, w - 0.5, -0.5, (w - 1) / 2])
        rows = np.array([-0.5, -0.5, h - 0.5, h - 0.5, (h - 1) / 2])
        a, d, b, e, c, f = image.transform
        lon, lat = a * cols + b * rows + c, d * cols + e * rows + f
        if image.crs is not None:
            import pyproj

            to_lonlat = pyproj.Transformer.from_crs(image.crs, 4326, always_xy=True)
            lon, lat = to_lonlat.transform(lon, lat)
        projection = gis.Projection(float(lon[-1]), float(lat[-1]))
        x, y = projection.forward(lon[:4], lat[:4])
        spacing = grid.spacing or max(np.ptp(x), np.ptp(y)) / grid.cells
        nx = max(2, int(np.ceil(np.ptp(x) / spacing)))
        ny = max(2, int(np.ceil(np.ptp(y) / spacing)))
        origin = (float(x.min()) + spacing / 2, float(y.min()) + spacing / 2)
        solid = voxelize_geoimage(image, projection, (ny, nx), spacing, origin)
    else:
        if lake.width is None:
            raise ScenarioError(
                f"{lake.image}: the image has no world file; give lake.width (its ground "
                'width, such as "56 km") or a world file (.pgw)'
            )
        cells = grid.cells if grid.spacing is None else max(2, round(lake.width / grid.spacing))
        solid = voxelize_image(image, cells)
        ny, nx = solid.shape
        spacing = lake.width / nx
        origin = (-(nx - 1) / 2 * spacing, -(ny - 1) / 2 * spacing)
        projection = gis.Projection(*(lake.center or (0.0, 0.0)))
    if solid.all():
        raise ScenarioError(f"{lake.image}: no water found in the image on this grid")
    domain = solver.Domain(solid, spacing, origin)
    if basemap is not None:
        basemap.append(picture_on_grid(image, domain, projection))
    return domain, projection, name


def grid_lonlat(domain: solver.Domain, projection: gis.Projection):
    """Return the lon and lat of every grid point.

    Parameters
    ----------
    domain : solver.Domain
        The grid.
    projection : gis.Projection
        The grid's metres to lon/lat.

    Returns
    -------
    lon, lat : numpy.ndarray
        Degrees, each (ny, nx).
    """
    x, y = domain.coordinates()
    xx, yy = np.meshgrid(x, y)
    return projection.inverse(xx, yy)


def _check_seed(
    name: str, x: float, y: float, domain: solver.Domain, projection: gis.Projection
) -> None:
    """Raise when the seed ``name`` at (x, y) is off the grid or on land."""
    point = domain.nearest_point(x, y)
    if point is None:
        raise ScenarioError(f"{name} is outside the lake's grid; move it onto the lake")
    if not domain.solid[point]:
        return
    j, i = point
    _, (jj, ii) = ndimage.distance_transform_edt(domain.solid, return_indices=True)
    wx, wy = domain.coordinates()[0][ii[j, i]], domain.coordinates()[1][jj[j, i]]
    lon, lat = projection.inverse(wx, wy)
    away = float(np.hypot(wx - x, wy - y))
    raise ScenarioError(
        f"{name} is on land at this grid's resolution; the nearest water "
        f"is {units.format_length(away)} away, at lon {float(lon):.4f}, lat {float(lat):.4f}"
    )


def initial_phi(
    scenario: Scenario, domain: solver.Domain, projection: gis.Projection
) -> np.ndarray:
    """Return the initial level set (negative inside the patches) of a scenario.

    Parameters
    ----------
    scenario : Scenario
        Its ``seeds`` (discs in lon/lat) and ``seed_map`` (an observed bloom map).
    domain : solver.Domain
        The grid.
    projection : gis.Projection
        Lon/lat to the grid's metres.

    Returns
    -------
    numpy.ndarray
        phi0 (ny, nx) in metres.

    See Also
    --------
    initial_start : the same, with what cleaning the bloom map did.

    Raises
    ------
    ScenarioError
        When a seed is outside the grid or on land (naming the nearest water), or the bloom
        map covers no water.
    """
    return initial_start(scenario, domain, projection)[0]


def initial_start(
    scenario: Scenario, domain: solver.Domain, projection: gis.Projection
) -> tuple[np.ndarray, BloomStart | None]:
    """Return the initial level set and, with a ``seed_map``, what its cleaning did.

    Parameters
    ----------
    scenario : Scenario
        Its ``seeds`` and ``seed_map``.
    domain : solver.Domain
        The grid.
    projection : gis.Projection
        Lon/lat to the grid's metres.

    Returns
    -------
    phi : numpy.ndarray
        phi0 (ny, nx) in metres, as :func:`initial_phi`.
    bloom : gis.bloom.BloomStart or None
        The bloom map's start and the areas its cleaning removed and added; None without
        a ``seed_map``.

    Raises
    ------
    ScenarioError
        As :func:`initial_phi`.
    """
    bloom = None
    phi = np.full(domain.shape, np.inf)
    if scenario.seeds:
        lon = np.array([s.lon for s in scenario.seeds])
        lat = np.array([s.lat for s in scenario.seeds])
        x, y = projection.forward(lon, lat)
        x, y = np.atleast_1d(x), np.atleast_1d(y)
        for k, seed in enumerate(scenario.seeds, start=1):
            name = f"{scenario.source}: seed {k} (lon {seed.lon:.4f}, lat {seed.lat:.4f})"
            _check_seed(name, float(x[k - 1]), float(y[k - 1]), domain, projection)
        discs = [
            (float(a), float(b), s.radius) for a, b, s in zip(x, y, scenario.seeds, strict=True)
        ]
        phi = np.minimum(phi, solver.seeds_to_phi(domain, discs))
    if scenario.seed_map is not None:
        bloom = _map_start(scenario, domain, projection)
        phi = np.minimum(phi, bloom.phi)
    if not scenario.seeds and scenario.seed_map is None:
        phi = solver.seeds_to_phi(domain, [auto_seed(domain)])
    return phi, bloom


def small_seed_notes(scenario: Scenario, domain: solver.Domain) -> list[str]:
    """Return a note naming the seeds whose radius the grid does not resolve (or none).

    A disc narrower than :data:`SEED_CELLS` cells across its radius starts with an area
    and a shape that depend on where it falls on the grid, and drifts with them.
    """
    h = max(domain.spacing)
    small = [
        (k, s.radius) for k, s in enumerate(scenario.seeds, start=1) if s.radius < SEED_CELLS * h
    ]
    if not small:
        return []
    names = ", ".join(str(k) for k, _ in small)
    least = min(r for _, r in small)
    enough = int(np.ceil(max(domain.shape) * SEED_CELLS * h / least))
    return [
        f"seed{'s' if len(small) > 1 else ''} {names} (radius from "
        f"{units.format_length(least)}) {'are' if len(small) > 1 else 'is'} under "
        f"{SEED_CELLS} grid cells of {units.format_length(h)}: the grid does not resolve "
        f"{'them' if len(small) > 1 else 'it'}, so areas and drift are rough; use --cells "
        f"{enough} or more"
    ]


def auto_seed(domain: solver.Domain) -> tuple[float, float, float]:
    """Return one patch where the water is farthest from any shore.

    Parameters
    ----------
    domain : solver.Domain
        The grid, with at least one water cell.

    Returns
    -------
    tuple of float
        (x, y, radius) in metres; the radius is a fifth of the distance to the shore, at
        least two cells.
    """
    distance = ndimage.distance_transform_edt(~domain.solid, sampling=domain.spacing[::-1])
    j, i = np.unravel_index(int(np.argmax(distance)), distance.shape)
    x, y = domain.coordinates()
    radius = max(0.2 * float(distance[j, i]), 2.0 * max(domain.spacing))
    return float(x[i]), float(y[j]), radius


def _map_start(
    scenario: Scenario, domain: solver.Domain, projection: gis.Projection
) -> BloomStart:
    """Return the cleaned observed bloom map's signed distance on the grid (and its areas)."""
    spec = scenario.seed_map
    for path in (spec.file, spec.prior):
        if path is not None and not path.is_file():
            raise ScenarioError(f"bloom map file {str(path)!r} not found")
    start = read_bloom_phi(
        spec.file,
        projection,
        domain.shape,
        domain.spacing,
        domain.origin,
        min_patch=spec.min_patch,
        threshold=spec.threshold,
        colormap=None if spec.colormap.lower() == "none" else spec.colormap,
        crs=spec.crs,
        world_file=spec.world_file,
        solid=domain.solid,
        product=spec.product,
        valid_range=spec.valid_range,
        prior=spec.prior,
    )
    if not (start.phi <= 0).any():
        hint = (
            f"; the cleaning at seed_map.min_patch = {units.format_length(spec.min_patch)} "
            f"removed all {start.map_area_m2 / 1e6:.3g} km^2 of it, give a smaller min_patch"
            if start.map_area_m2 > 0 and start.area_m2 == 0
            else ""
        )
        raise ScenarioError(
            f"{spec.file}: the bloom map covers no water of the lake's grid{hint}; check its "
            "world file and crs, or lower seed_map.threshold"
        )
    return start


def _cleaning_note(bloom: BloomStart) -> str:
    """One line on what cleaning the bloom map did."""
    if bloom.min_patch == 0:
        return (
            f"seed_map: not cleaned (min_patch 0 m); the map covers "
            f"{bloom.map_area_m2 / 1e6:.1f} km^2"
        )
    return (
        f"seed_map: cleaned at min_patch {units.format_length(bloom.min_patch)} on a "
        f"{bloom.work_spacing[0]:.0f} m grid: removed {bloom.removed_m2 / 1e6:.1f} km^2 "
        f"(patches and spurs narrower), added {bloom.added_m2 / 1e6:.1f} km^2 (gaps closed); "
        f"{bloom.map_area_m2 / 1e6:.1f} -> {bloom.area_m2 / 1e6:.1f} km^2"
    )


def make_growth(
    scenario: Scenario,
    domain: solver.Domain,
    projection: gis.Projection,
    notes: list[str] | None = None,
) -> float | np.ndarray:
    """Return the normal speed of the patch edge: the scenario's value, or its raster.

    Parameters
    ----------
    scenario : Scenario
        Its ``growth`` section.
    domain : solver.Domain
        The grid the raster is sampled on.
    projection : gis.Projection
        The grid's metres to lon/lat.
    notes : list of str, optional
        Where to add a note when the raster covers only part of the lake.

    Returns
    -------
    float or numpy.ndarray
        m/s, negative for die-off; an array (ny, nx) for a raster (0 where it has no data).

    Raises
    ------
    ScenarioError
        When the raster is missing, does not hold one array ``value``, misses the lake, has
        no data on it, or holds a speed beyond :data:`app.units.MAX_GROWTH_SPEED`.
    """
    spec = scenario.growth
    if spec.raster is None:
        return spec.speed
    scale = units.unit_factor(spec.unit or "m/s", "speed", name="growth.unit")
    lon, lat = grid_lonlat(domain, projection)
    if spec.raster.suffix.lower() in gis.RASTER_SUFFIXES:
        value, found = forcing.sample_raster_on_lake(
            spec.raster,
            lon,
            lat,
            ~domain.solid,
            scale=scale,
            limit=units.MAX_GROWTH_SPEED,
            what="growth",
            assumed="growth 0",
        )
    else:
        field = forcing.read_lonlat_grid(spec.raster)
        if "value" not in field.values or field.time_s is not None:
            raise ScenarioError(f"{spec.raster}: a growth raster holds one array, 'value'")
        forcing.check_speeds(field, "value", scale, units.MAX_GROWTH_SPEED, "growth")
        value, found = forcing.sample_on_lake(
            field, "value", lon, lat, ~domain.solid, assumed="growth 0"
        )
    if notes is not None:
        notes.extend(found)
    return scale * value


def start_time(scenario: Scenario) -> datetime:
    """Return the simulated clock at t = 0.

    Parameters
    ----------
    scenario : Scenario
        Its ``start``, else its wind station's first sample time.

    Returns
    -------
    datetime
        The scenario's start, the station's first time, or :data:`DEFAULT_START`.
    """
    if scenario.start is not None:
        return scenario.start
    if scenario.drift.station is not None:
        return forcing.read_station_csv(
            scenario.drift.station, speed_unit=scenario.drift.speed_unit or "m/s"
        ).times[0]
    return DEFAULT_START


def local_start(scenario: Scenario, start: datetime, projection: gis.Projection) -> datetime:
    """Return the clock at t = 0 as the lake's frames and files show it: in the lake's zone.

    A ``start`` (or a station's first time) is shown in the time zone of the lake's centre
    (:func:`gis.gazetteer.time_zone`): one with an offset as the same instant there, one
    without as that wall-clock time there; the zone's offset and name at the start hold
    for the whole run (a run across a change to or from summer time keeps the start's
    offset, so that every time written is the right instant). With neither, the clock is
    :data:`~app.scenario.DEFAULT_START`, in UTC (frames then show the elapsed time only).
    Where no zone is known (a picture placed nowhere, a point in no zone), ``start`` as it
    is.

    Parameters
    ----------
    scenario : Scenario
        Its ``start``, ``drift.station`` and ``lake``.
    start : datetime
        :func:`start_time`'s clock at t = 0.
    projection : gis.Projection
        Its centre is the lake's place.

    Returns
    -------
    datetime
        The same instant, in the lake's zone where one is known.
    """
    lake = scenario.lake
    placed = lake.image is None or lake.center is not None or lake.width is None
    if start is DEFAULT_START or not placed:
        return start
    zone = time_zone(projection.lon0, projection.lat0)
    if zone is None:
        return start
    local = start.replace(tzinfo=zone) if start.tzinfo is None else start.astimezone(zone)
    # the zone's offset and name at the start, fixed for the run: adding hours to a
    # zoneinfo time adds wall-clock hours, which across a DST change is not the instant
    return local.replace(tzinfo=timezone(local.utcoffset(), local.tzname()))


def make_drift(
    scenario: Scenario,
    domain: solver.Domain,
    projection: gis.Projection,
    start: datetime,
    notes: list[str] | None = None,
) -> forcing.DriftArg:
    """Return the drift argument of :class:`solver.Simulation` for a scenario.

    Parameters
    ----------
    scenario : Scenario
        Its ``drift`` section.
    domain : solver.Domain
        The grid (for gridded fields).
    projection : gis.Projection
        Lon/lat of the grid (for gridded fields).
    start : datetime
        Simulated clock at t = 0 (for station series).
    notes : list of str, optional
        Where to add notes: rows merged, and forcing that covers only part of the lake or
        of the run (and what is assumed beyond).

    Returns
    -------
    tuple or callable
        ``(ux, uy)`` in m/s (floats or arrays), or ``drift(t) -> (ux, uy)``.

    Raises
    ------
    ScenarioError
        When a station or field misses the run's period or the lake, has no data on it, or
        holds a speed beyond any wind or current.
    """
    spec = scenario.drift
    notes = [] if notes is None else notes
    parts = [_drift_part(kind, scenario, domain, projection, start, notes) for kind in spec.kinds]
    if not parts:
        return 0.0, 0.0
    if len(parts) == 1:
        return parts[0]
    if not any(callable(part) for part in parts):  # steady: one pair
        return sum(p[0] for p in parts), sum(p[1] for p in parts)
    return forcing.CombinedDrift(parts)


def _drift_part(
    kind: str,
    scenario: Scenario,
    domain: solver.Domain,
    projection: gis.Projection,
    start: datetime,
    notes: list[str],
) -> forcing.DriftArg:
    """Return the drift of one form of the ``drift`` section (see :func:`make_drift`)."""
    spec = scenario.drift
    if kind == "constant":
        ux, uy = forcing.towards_vector(spec.speed, spec.towards)
        return float(ux), float(uy)
    if kind == "wind":
        ux, uy = forcing.wind_drift(
            spec.wind_speed, spec.wind_from, spec.wind_factor, spec.wind_deflection
        )
        return float(ux), float(uy)
    if kind == "station":
        series = forcing.read_station_csv(spec.station, speed_unit=spec.speed_unit or "m/s")
        drift = forcing.StationDrift(series, start, spec.wind_factor, spec.wind_deflection)
        shown = [series.times[0].isoformat(), series.times[-1].isoformat()]
        note = forcing.check_times(drift.t, scenario.duration, f"{spec.station}", shown)
        notes.extend([*series.notes, *([note] if note else [])])
        return drift
    if kind == "field" and spec.field.suffix.lower() != ".nc":
        return _npz_drift(scenario, domain, projection, notes)
    wind = kind == "wind_field"
    lon, lat = grid_lonlat(domain, projection)
    field = forcing.read_cf_field(
        spec.wind_field if wind else spec.field,
        "wind" if wind else "current",
        start=start,
        duration=scenario.duration,
        box=(float(lon.min()), float(lon.max()), float(lat.min()), float(lat.max())),
        names=(spec.wind_u, spec.wind_v) if wind else (spec.u, spec.v),
        level=spec.level,
        speed_unit=spec.speed_unit,
        keys=("wind_u", "wind_v") if wind else ("u", "v"),
    )
    ux, uy, found = forcing.sample_cf_on_lake(
        field, lon, lat, ~domain.solid, assumed="no wind" if wind else "no current"
    )
    notes.extend([*field.notes, *found])
    if wind:
        ux, uy = forcing.rotate_clockwise(
            spec.wind_factor * ux, spec.wind_factor * uy, spec.wind_deflection
        )
    else:
        ux, uy = spec.field_factor * ux, spec.field_factor * uy
    drift = forcing.GriddedDrift(ux, uy, field.time_s)
    return drift.steady if drift.steady is not None else drift


def _npz_drift(
    scenario: Scenario, domain: solver.Domain, projection: gis.Projection, notes: list[str]
) -> forcing.DriftArg:
    """Return the drift of a ``.npz`` (or ``.asc``) field on lon/lat."""
    spec = scenario.drift
    field = forcing.read_lonlat_grid(spec.field)
    if not {"u", "v"} <= set(field.values):
        raise ScenarioError(f"{spec.field}: a drift field holds arrays 'u' and 'v' (m/s)")
    scale = spec.field_factor * units.unit_factor(
        spec.speed_unit or "m/s", "speed", name="drift.speed_unit"
    )
    for key in ("u", "v"):
        forcing.check_speeds(field, key, scale, units.MAX_DRIFT_SPEED, "drift")
    if field.time_s is not None and field.time_s.size > 1:
        shown = [f"{field.time_s[0]:g} s", f"{field.time_s[-1]:g} s after the start"]
        note = forcing.check_times(field.time_s, scenario.duration, f"{spec.field}", shown)
        notes.extend([note] if note else [])
    lon, lat = grid_lonlat(domain, projection)
    (ux, found), (uy, _) = (
        forcing.sample_on_lake(field, key, lon, lat, ~domain.solid, assumed="no drift")
        for key in ("u", "v")
    )
    notes.extend(found)
    drift = forcing.GriddedDrift(scale * ux, scale * uy, field.time_s)
    return drift.steady if drift.steady is not None else drift


def make_terrain(scenario: Scenario, domain: solver.Domain, projection: gis.Projection):
    """Return the land surface around the lake.

    Parameters
    ----------
    scenario : Scenario
        Its ``terrain`` section (a DEM, or the synthetic relief's height).
    domain : solver.Domain
        The grid and its land mask.
    projection : gis.Projection
        The grid's metres to lon/lat (for a DEM).

    Returns
    -------
    pyvista.DataSet or None
        Heights in metres, not exaggerated, water level at z = 0; None (flat land) when
        ``terrain.show`` is false, or with no DEM and no synthetic ``terrain.height``.

    Raises
    ------
    ScenarioError
        When the DEM file is missing.
    """
    spec = scenario.terrain
    if not spec.show or (spec.dem is None and spec.height == 0):
        return None  # build_case notes a DEM that is not drawn
    if spec.dem is not None and not spec.dem.is_file():
        raise ScenarioError(f"terrain DEM file {str(spec.dem)!r} not found")
    return gis.terrain(
        np.asarray(domain.solid),
        domain.spacing,
        domain.origin,
        projection,
        dem=spec.dem,
        lake_level=spec.lake_level,
        height=spec.height,
    )


def _max_dt(scenario: Scenario, drift: object) -> dict:
    """Half the time between forcing samples, so that a still spell is not stepped over."""
    if scenario.solver.max_dt is not None:
        return {"max_dt": scenario.solver.max_dt}
    gaps = []
    for part in drift.parts if isinstance(drift, forcing.CombinedDrift) else (drift,):
        times = None
        if isinstance(part, forcing.StationDrift):
            times = part.t
        elif isinstance(part, forcing.GriddedDrift) and part.time_s is not None:
            times = part.time_s
        if times is not None and len(times) > 1:
            gaps.append(float(np.min(np.diff(times))))
    return {"max_dt": 0.5 * min(gaps)} if gaps else {}


def _fastest_drift(drift: object) -> float:
    """Return the fastest drift speed (m/s) a drift argument reaches at any time, anywhere."""
    if isinstance(drift, forcing.CombinedDrift):  # at most the sum of its parts'
        return sum(_fastest_drift(part) for part in drift.parts)
    if isinstance(drift, forcing.StationDrift | forcing.GriddedDrift):
        return float(np.max(np.hypot(drift.ux, drift.uy), initial=0.0))
    ux, uy = drift
    return float(np.max(np.hypot(ux, uy), initial=0.0))


def _check_steps(
    scenario: Scenario, simulation: solver.Simulation, growth: object, drift: object
) -> None:
    """Refuse a run whose CFL-limited steps (at the fastest forcing) exceed MAX_RUN_STEPS."""
    h = min(simulation.domain.spacing)
    limits = {"solver.max_dt": simulation.max_dt}
    speed = _fastest_drift(drift)
    if speed > 0:
        limits["the fastest drift"] = simulation.cfl * h / speed
    gmax = float(np.max(np.abs(growth), initial=0.0))
    if gmax > 0:
        limits["the fastest growth"] = 0.5 * h / gmax  # the solver's half a cell a step
    why, dt = min(limits.items(), key=lambda item: item[1])
    if not np.isfinite(dt):
        why, dt = "nothing moving", 3600.0  # the solver's step when nothing moves
    steps = scenario.duration / dt
    if steps <= MAX_RUN_STEPS:
        return
    if why == "solver.max_dt":
        given = scenario.solver.max_dt is not None
        key = f"solver.max_dt = {dt:.3g} s" if given else "the forcing's sample times"
        fix = "give a longer max_dt" if given else "set a longer solver.max_dt"
    else:
        key = f"duration = {units.format_duration(scenario.duration)}"
        fix = "shorten the duration or use a coarser grid"
    raise ScenarioError(
        f"{scenario.source}: {key} asks for about {steps:.3g} steps of {dt:.3g} s (the step "
        f"{why} allows on this {h:.3g} m grid); a run takes at most {MAX_RUN_STEPS:,}: {fix}"
    )


def build_case(scenario: Scenario) -> Case:
    """Build the ready-to-run case of a scenario (simulation at t = 0).

    Parameters
    ----------
    scenario : Scenario
        What to simulate.

    Returns
    -------
    Case
        The simulation, projection, lake area, output times, start and render options.

    Raises
    ------
    ScenarioError, gis.GISError, solver.SolverError
        On bad input, with a message naming the value.
    """
    notes: list[str] = []
    shore: list = []
    basemap: list = []
    domain, projection, name = lake_grid(scenario, notes, shore, basemap)
    start = start_time(scenario)
    phi0, bloom = initial_start(scenario, domain, projection)
    notes.extend(small_seed_notes(scenario, domain))
    if bloom is not None:
        notes.append(_cleaning_note(bloom))
        if bloom.cloud_share is not None:
            fate = (
                f"filled from {scenario.seed_map.prior}"
                if bloom.cloud_filled
                else "left out (no bloom starts there; give seed_map.prior to fill it)"
            )
            notes.append(
                f"seed_map: {scenario.seed_map.file} is clouded over "
                f"{100 * bloom.cloud_share:.1f}% of the lake's water; {fate}"
            )
    drift = make_drift(scenario, domain, projection, start, notes)
    settings = {**scenario.solver.kwargs(), **_max_dt(scenario, drift)}
    growth = make_growth(scenario, domain, projection, notes)
    try:
        simulation = solver.Simulation(domain, phi0, growth=growth, drift=drift, **settings)
    except solver.SolverError as error:  # a [solver] setting the solver refuses
        raise ScenarioError(f"{scenario.source}: {error}") from None
    _check_steps(scenario, simulation, growth, drift)
    if not scenario.terrain.show and scenario.terrain.dem is not None:
        notes.append(
            f"terrain.show = false: the DEM {scenario.terrain.dem} is not read or drawn (flat "
            "land); drop show = false to draw it"
        )
    return Case(
        name=scenario.name or name,
        simulation=simulation,
        projection=projection,
        lake_area_m2=domain.water_area(),
        output_times=scenario.output_times,
        start=local_start(scenario, start, projection),
        dated=start is not DEFAULT_START,
        terrain=make_terrain(scenario, domain, projection),
        render=scenario.render,
        seed_map_cleaning=None
        if bloom is None
        else {
            "min_patch_m": bloom.min_patch,
            "work_spacing_m": bloom.work_spacing[0],
            "map_km2": bloom.map_area_m2 / 1e6,
            "cleaned_km2": bloom.area_m2 / 1e6,
            "removed_km2": bloom.removed_m2 / 1e6,
            "added_km2": bloom.added_m2 / 1e6,
        },
        notes=tuple(notes),
        points=scenario.points,
        shore_segment=scenario.output.shore_segment,
        isochrone_every=scenario.output.isochrone_every,
        credits=data_credits(scenario),
        wind=wind_function(scenario, drift, ~domain.solid),
        shore=shore[0] if shore else None,
        basemap=basemap[0] if basemap else None,
        drift=drift,
        growth=growth,
        observed_density=observed_density(scenario.seed_map, domain, projection),
    )

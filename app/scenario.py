"""Scenario files (TOML): what to simulate, read into frozen, validated dataclasses.

A scenario names the lake, the grid, the initial patches, how they grow and drift, how long
to run and what to write. Every value with a unit is written the way people write it
("2 m/h", "0.5 km/day", "3 days") and converted to SI here. See README.md for the format;
:data:`DEFAULT_TOML` is the built-in default (Taihu, three bays, two days).
"""

from __future__ import annotations

import dataclasses
import re
import tomllib
from dataclasses import dataclass
from datetime import UTC, date, datetime, time
from pathlib import Path
from typing import Any, ClassVar, Literal

import numpy as np

from app._params import check, from_table, param, unknown_key
from app.errors import ScenarioError
from app.units import MAX_DRIFT_SPEED, MAX_GROWTH_SPEED, MAX_WIND_SPEED, format_duration, parse

__all__ = [
    "AUTO_CELLS",
    "DEFAULT_START",
    "DEFAULT_TOML",
    "MAX_ISOCHRONES",
    "MAX_OUTPUT_TIMES",
    "DriftSpec",
    "EnsembleSpec",
    "GridSpec",
    "GrowthSpec",
    "LakeSpec",
    "OutputSpec",
    "PointSpec",
    "RenderSpec",
    "Scenario",
    "SeedMapSpec",
    "SeedSpec",
    "SolverSpec",
    "TerrainSpec",
    "default_scenario",
    "load_scenario",
    "parse_scenario",
    "parse_size",
]

#: Simulated clock at time 0 when a scenario gives no ``start`` (and no station series):
#: a fixed instant in UTC (the one the default scenario starts at), for the files' time
#: columns; frames then show the elapsed time only.
DEFAULT_START = datetime(2021, 5, 30, 0, 0, tzinfo=UTC)

#: Cells along the lake's longer side when ``grid.cells`` is not given (or is "auto"): a
#: cell of at most 1/600 of the lake, which draws its shore crisply in a 1280x960 frame;
#: 600 x 600 nodes take a few MB and a solver step of tens of milliseconds on two cores.
AUTO_CELLS = 600

#: Most output times a run may record: each is a frame and a .vti file of the whole grid.
MAX_OUTPUT_TIMES = 5000
#: Most isochrones a run draws (each is a contour of the whole arrival map).
MAX_ISOCHRONES = 500

#: The built-in default scenario (also ``examples/taihu.toml``).
DEFAULT_TOML = """\
# Taihu (the built-in GSHHG outline): bloom patches in the three northern bays,
# growing for two days and drifting out into the open lake with a light north-easterly breeze.
name = "Taihu, northern bays"
start = 2021-05-30T08:00:00+08:00
duration = "2 days"

[lake]
lake_at = [120.2, 31.2]

[grid]
cells = 300

[[seeds]]   # Meiliang Bay
lon = 120.19
lat = 31.44
radius = "1.2 km"

[[seeds]]   # Zhushan Bay
lon = 120.00
lat = 31.38
radius = "1.2 km"

[[seeds]]   # Gonghu Bay
lon = 120.35
lat = 31.40
radius = "1.5 km"

[growth]
speed = "1 km/day"     # the patch edge moves outwards along its normal

[drift]
wind_speed = "2 m/s"
wind_from = 45         # degrees clockwise from north the wind blows FROM (north-east)
wind_factor = 0.03

[output]
frames = 49

[render]
size = "1280x960"
camera = "oblique"
"""


def _one_of(obj: Any, names: tuple[str, ...], section: str, required: bool) -> None:
    given = [n for n in names if getattr(obj, n) is not None]
    if len(given) > 1:
        raise ScenarioError(
            f"[{section}] gives {' and '.join(given)}; give only one of {', '.join(names)}"
        )
    if required and not given:
        raise ScenarioError(f"[{section}] needs one of {', '.join(names)}")


@dataclass(frozen=True)
class _Section:
    """A table of a scenario file: its declared ranges are checked when it is made."""

    SECTION: ClassVar[str] = ""

    def __post_init__(self) -> None:
        check(self, self.SECTION)
        self._validate()

    def _validate(self) -> None:
        """Check what the declared ranges cannot say (nothing by default)."""


@dataclass(frozen=True)
class LakeSpec(_Section):
    """Where the lake comes from: exactly one of an outline file, a point, or a top-view image.

    Parameters
    ----------
    file : pathlib.Path, optional
        Outline (GeoJSON or ESRI Shapefile) in lon/lat.
    lake_at : tuple of float, optional
        (lon, lat) of a point on the built-in world lake map (GSHHG).
    image : pathlib.Path, optional
        Top-view picture of the lake (PNG/JPEG), water told from land by segmentation.
    world_file : pathlib.Path, optional
        World file of ``image`` (.pgw/.jgw); by default the image's name with that suffix.
    crs : str, optional
        Coordinate system of the world file, for example ``"EPSG:32651"`` (default lon/lat,
        or the ``.prj`` beside the image).
    width : float, optional
        Ground width of an image without world file, in metres ("56 km").
    center : tuple of float, optional
        (lon, lat) of the centre of an image without world file (where the results are
        placed on the map); default (0, 0).
    """

    SECTION: ClassVar[str] = "lake"
    file: Path | None = param(kind="path")
    lake_at: tuple[float, float] | None = param(kind="pair")
    image: Path | None = param(kind="path")
    world_file: Path | None = param(kind="path")
    crs: str | None = param(kind="str")
    width: float | None = param(unit="length", lo=1.0, hi=1e7)
    center: tuple[float, float] | None = param(kind="pair")

    def _validate(self) -> None:
        _one_of(self, ("file", "lake_at", "image"), self.SECTION, required=True)
        if self.lake_at is not None:
            lon, lat = self.lake_at
            if not (-180 <= lon <= 360 and -90 <= lat <= 90):
                raise ScenarioError(f"lake.lake_at = {list(self.lake_at)} is not a lon, lat")
        image_only = ("world_file", "crs", "width", "center")
        if self.image is None and any(getattr(self, n) is not None for n in image_only):
            raise ScenarioError(f"lake.{', lake.'.join(image_only)} go with lake.image")


def _digits(text: str) -> bool:
    """Whether ``text`` is ASCII digits (``str.isdigit`` also takes "²", which int refuses)."""
    return text.isascii() and text.isdigit()


@dataclass(frozen=True)
class GridSpec(_Section):
    """The simulation grid: a number of cells across the lake, or a cell size.

    Parameters
    ----------
    cells : int
        Cells along the longer side of the lake's bounding box (used unless ``spacing``);
        ``"auto"`` (the default) is :data:`AUTO_CELLS`.
    spacing : float, optional
        Cell size in metres ("200 m").
    margin : int
        Cells of land added around the lake's bounding box on every side.
    """

    SECTION: ClassVar[str] = "grid"
    cells: int = param(AUTO_CELLS, lo=16, hi=4000)
    spacing: float | None = param(unit="length", lo=1.0, hi=1e5)
    margin: int = param(2, kind="int", lo=0, hi=1000)

    def __post_init__(self) -> None:
        cells = self.cells  # "auto", or a whole number, before its range is checked
        if isinstance(cells, str):
            text = cells.strip().lower()
            cells = AUTO_CELLS if text == "auto" else int(text) if _digits(text) else cells
        elif isinstance(cells, float) and cells.is_integer():
            cells = int(cells)
        if isinstance(cells, bool) or not isinstance(cells, int):
            raise ScenarioError(
                f"grid.cells = {self.cells!r} is not a whole number; give one from 16 to 4000, "
                'or "auto"'
            )
        object.__setattr__(self, "cells", cells)
        super().__post_init__()


@dataclass(frozen=True)
class SeedSpec(_Section):
    """One initial bloom patch: a disc on the water.

    Parameters
    ----------
    lon, lat : float
        Centre in degrees (WGS84).
    radius : float
        Radius in metres ("1.5 km").
    """

    SECTION: ClassVar[str] = "seeds"
    lon: float = param(None, kind="float", lo=-180.0, hi=360.0)
    lat: float = param(None, kind="float", lo=-90.0, hi=90.0)
    radius: float = param(1000.0, unit="length", lo=0.0, hi=1e5, lo_open=True)

    def _validate(self) -> None:
        if self.lon is None or self.lat is None:
            raise ScenarioError("every [[seeds]] entry needs lon and lat")


@dataclass(frozen=True)
class PointSpec(_Section):
    """A watch point (a water intake, a beach), where the run reports the bloom's arrival.

    Parameters
    ----------
    name : str
        Its name, as shown in frames and in points.csv.
    lon, lat : float
        Where it is, in degrees (WGS84).
    """

    SECTION: ClassVar[str] = "points"
    name: str = param(None, kind="str")
    lon: float = param(None, kind="float", lo=-180.0, hi=360.0)
    lat: float = param(None, kind="float", lo=-90.0, hi=90.0)

    def _validate(self) -> None:
        if not self.name or self.lon is None or self.lat is None:
            raise ScenarioError("every [[points]] entry needs name, lon and lat")


@dataclass(frozen=True)
class SeedMapSpec(_Section):
    """Initial patches from an observed bloom map (a georeferenced satellite picture).

    Parameters
    ----------
    file : pathlib.Path
        The bloom picture (PNG), bloom bright or green over darker water.
    world_file : pathlib.Path, optional
        Its world file; by default the picture's name with ``.pgw``.
    crs : str, optional
        Coordinate system of the world file, for example ``"EPSG:32651"``.
    threshold : float, optional
        Bloom where the map's index is at least this (default: 0.6 of a colour-mapped
        picture's range, Otsu's threshold for a one-band index image).
    colormap : str
        Colormap of an index picture ("viridis"), or "none" for a black and white mask.
    min_patch : float
        Cleaning length in metres ("500 m", the default; "0 m" turns cleaning off). The
        map is cleaned on a fine working grid of its own (half a pixel) by a closing then
        an opening with a disc of diameter ``min_patch``: patches narrower than that are
        dropped and gaps narrower than that closed, on purpose, so that the start does
        not depend on the lake grid. The run reports the area this removed and added.
    product : {"cyan"}, optional
        A satellite product: "cyan" decodes NOAA CyAN's 8-bit cyanobacteria index GeoTIFF
        (CI = 10^(3/250 DN - 4.2); ``threshold`` in CI, default any detection). Its clouds
        are unknown: filled from ``prior``, or left out (no bloom starts there); the run
        says how much of the lake was clouded.
    valid_range : pair of float, optional
        For a one-band index GeoTIFF (NDVI, FAI, an OLCI or MODIS index): its valid values
        (others are no data), cut at ``threshold``.
    prior : pathlib.Path, optional
        An earlier bloom map (any kind ``file`` may be) that fills the product's clouds.

    Notes
    -----
    The map may also be a GeoJSON or Shapefile outline of the bloom.
    """

    SECTION: ClassVar[str] = "seed_map"
    file: Path | None = param(kind="path")
    world_file: Path | None = param(kind="path")
    crs: str | None = param(kind="str")
    threshold: float | None = param(kind="float")
    colormap: str = param("viridis", kind="str")
    min_patch: float = param(500.0, unit="length", lo=0.0, hi=1e5)
    product: str | None = param(kind="str")
    valid_range: tuple[float, float] | None = param(kind="pair")
    prior: Path | None = param(kind="path")

    def _validate(self) -> None:
        if self.file is None:
            raise ScenarioError("[seed_map] needs file")
        if self.product is not None and self.product != "cyan":
            raise ScenarioError(f'seed_map.product = {self.product!r}; the one known is "cyan"')
        if self.valid_range is not None:
            if self.product is not None:
                raise ScenarioError("seed_map.valid_range is for an index map, not a product")
            if self.threshold is None or not self.valid_range[0] < self.valid_range[1]:
                raise ScenarioError(
                    f"seed_map.valid_range = {list(self.valid_range)} needs a low below its "
                    "high, and seed_map.threshold"
                )
        if self.prior is not None and self.product is None:
            raise ScenarioError("seed_map.prior fills a product's clouds; give product")


@dataclass(frozen=True)
class GrowthSpec(_Section):
    """How fast the patch edge moves along its normal: one speed, or a raster of speeds.

    Parameters
    ----------
    speed : float
        Normal speed in m/s ("0.5 m/h", "0.25 km/day"); negative for die-off. At most
        :data:`app.units.MAX_GROWTH_SPEED` (1 m/s) either way.
    raster : pathlib.Path, optional
        A grid of speeds: a one-band GeoTIFF in any CRS (read with rasterio; nodata is
        no data), or on lon/lat an ESRI ASCII .asc or an .npz with lon, lat, value.
    unit : str, optional
        Unit of the raster's values and of a speed written as a bare number ("m/h");
        by default m/s. Given with neither, it is an error.
    """

    SECTION: ClassVar[str] = "growth"
    speed: float = param(
        0.0, unit="speed", lo=-MAX_GROWTH_SPEED, hi=MAX_GROWTH_SPEED, unit_key="unit"
    )
    raster: Path | None = param(kind="path")
    unit: str | None = param(kind="unit", unit="speed", applies_to=("raster",))

    def _validate(self) -> None:
        if self.raster is not None and self.speed != 0.0:
            raise ScenarioError("[growth] gives speed and raster; give only one")


@dataclass(frozen=True)
class DriftSpec(_Section):
    """How the patches drift: one of four forms.

    Directions are degrees clockwise from north. A drift goes TOWARDS its direction (as
    currents are reported); a wind blows FROM its direction (as wind sensors report it), so
    ``wind_from = 225`` (south-west wind) drifts the patches towards the north-east.

    Parameters
    ----------
    speed, towards : float, optional
        Constant surface drift: speed in m/s ("2 km/h", at most
        :data:`app.units.MAX_DRIFT_SPEED`, 10 m/s) and the direction it goes towards.
    wind_speed, wind_from : float, optional
        Constant wind: speed in m/s (at most :data:`app.units.MAX_WIND_SPEED`, 75 m/s)
        and the direction it blows from.
    station : pathlib.Path, optional
        Wind station time series, CSV with columns time, speed, direction (from).
    speed_unit : str, optional
        Unit of the station's speed column, of the field's u and v, and of a speed or
        wind_speed written as a bare number ("m/s", the default, "km/h", "knots"); a unit
        in the station's header wins. Given with none of them, it is an error.
    wind_factor : float
        Surface drift as a fraction of the wind speed (about 0.03).
    field : pathlib.Path, optional
        Gridded current: CF-NetCDF (``.nc``; ``eastward_sea_water_velocity``, ``uo``/``vo``,
        ``u``/``v``; units from the file) or ``.npz`` (lon, lat, u, v, optionally time_s)
        in m/s (or ``speed_unit``).
    field_factor : float
        Factor applied to the field (1 for currents; about 0.03 for a wind field).
    wind_field : pathlib.Path, optional
        Gridded wind (CF-NetCDF ``.nc``, ERA5's ``u10``/``v10`` or any ``eastward_wind``),
        turned into drift by ``wind_factor`` and ``wind_deflection``.
    wind_deflection : float
        Angle of the wind drift to the right of the wind's direction, degrees (negative: to
        the left), as OpenDrift's and GNOME's wind drift has; for every wind form.
    u, v : str, optional
        Names of the east and north variables in the ``field``'s NetCDF file (found by CF
        standard_name or common names when not given).
    wind_u, wind_v : str, optional
        The same for the ``wind_field``.
    level : int, optional
        Index along a depth or level axis of the NetCDF files (0: the first level).

    Notes
    -----
    A current (``speed``/``towards`` or ``field``) and a wind (``wind_speed``/``wind_from``,
    ``station`` or ``wind_field``) may be given together: their drifts add up.
    """

    SECTION: ClassVar[str] = "drift"
    speed: float | None = param(unit="speed", lo=0.0, hi=MAX_DRIFT_SPEED, unit_key="speed_unit")
    towards: float | None = param(kind="float", lo=-360.0, hi=360.0)
    wind_speed: float | None = param(
        unit="speed", lo=0.0, hi=MAX_WIND_SPEED, unit_key="speed_unit"
    )
    wind_from: float | None = param(kind="float", lo=-360.0, hi=360.0)
    station: Path | None = param(kind="path")
    speed_unit: str | None = param(
        kind="unit", unit="speed", applies_to=("station", "field", "wind_field")
    )
    wind_factor: float = param(0.03, kind="float", lo=0.0, hi=1.0)
    field: Path | None = param(kind="path")
    field_factor: float = param(1.0, kind="float", lo=-10.0, hi=10.0)
    wind_field: Path | None = param(kind="path")
    wind_deflection: float = param(0.0, kind="float", lo=-90.0, hi=90.0)
    u: str | None = param(kind="str")
    v: str | None = param(kind="str")
    wind_u: str | None = param(kind="str")
    wind_v: str | None = param(kind="str")
    level: int | None = param(kind="int", lo=0, hi=100000)

    def _validate(self) -> None:
        _one_of(self, ("speed", "field"), self.SECTION, required=False)
        _one_of(self, ("wind_speed", "station", "wind_field"), self.SECTION, required=False)
        for key, given in (
            ("u", "field"),
            ("v", "field"),
            ("wind_u", "wind_field"),
            ("wind_v", "wind_field"),
        ):
            if getattr(self, key) is not None and getattr(self, given) is None:
                raise ScenarioError(f"[drift] {key} names a variable of {given}; give {given}")
        if (self.speed is None) != (self.towards is None):
            raise ScenarioError("[drift] speed and towards go together; give both")
        if (self.wind_speed is None) != (self.wind_from is None):
            raise ScenarioError("[drift] wind_speed and wind_from go together; give both")

    @property
    def kinds(self) -> tuple[str, ...]:
        """Return the forms given, current first, then wind (empty without drift).

        A current is "constant" or "field"; a wind "wind", "station" or "wind_field".
        """
        forms = (
            ("speed", "constant"),
            ("field", "field"),
            ("wind_speed", "wind"),
            ("station", "station"),
            ("wind_field", "wind_field"),
        )
        return tuple(kind for name, kind in forms if getattr(self, name) is not None)

    @property
    def kind(self) -> str:
        """Return the one form given, "none", or "combined" (a current and a wind).

        The forms are "constant", "field", "wind", "station" and "wind_field".
        """
        kinds = self.kinds
        return kinds[0] if len(kinds) == 1 else ("none" if not kinds else "combined")


@dataclass(frozen=True)
class OutputSpec(_Section):
    """When results are recorded and what else is written.

    Parameters
    ----------
    frames : int
        Number of output times, evenly spaced from 0 to the duration (both included); at
        most :data:`MAX_OUTPUT_TIMES`, as for ``every`` and ``times``.
    every : float, optional
        Time between output times in seconds ("1 h"), instead of ``frames``.
    times : tuple of float, optional
        Explicit output times in seconds (["0 h", "6 h", "1 day"]); 0 and the duration are
        added.
    movie : pathlib.Path, optional
        Movie file to write (.mp4 or .gif), relative to the output folder.
    fps : int
        Frames per second of the movie.
    isochrone_every : float, optional
        Time between the arrival-time isochrones in seconds ("6 h"); by default chosen
        from the duration.
    shore_segment : float
        Length of the shore segments of shore.csv in metres ("1 km").
    """

    SECTION: ClassVar[str] = "output"
    frames: int = param(25, kind="int", lo=2, hi=MAX_OUTPUT_TIMES)
    every: float | None = param(unit="time", lo=0.0, lo_open=True)
    times: tuple[float, ...] | None = param(kind="list", unit="time", lo=0.0)
    movie: Path | None = param(kind="outpath")
    fps: int = param(10, kind="int", lo=1, hi=120)
    isochrone_every: float | None = param(unit="time", lo=0.0, lo_open=True)
    shore_segment: float = param(1000.0, unit="length", lo=0.0, hi=1e5, lo_open=True)

    def _validate(self) -> None:
        if self.every is not None and self.times is not None:
            raise ScenarioError("[output] gives every and times; give only one")
        if self.times is not None and len(self.times) > MAX_OUTPUT_TIMES:
            raise ScenarioError(
                f"output.times lists {len(self.times)} times; a run records at most "
                f"{MAX_OUTPUT_TIMES}"
            )
        if self.movie is not None and self.movie.suffix.lower() not in (".mp4", ".gif"):
            raise ScenarioError(f"movie {str(self.movie)!r} must end in .mp4 or .gif")

    def times_for(self, duration: float) -> np.ndarray:
        """Return the increasing output times in seconds, from 0 to ``duration``.

        Parameters
        ----------
        duration : float
            Simulated duration in seconds.

        Returns
        -------
        numpy.ndarray
            Output times, the first 0 and the last ``duration``.

        Raises
        ------
        ScenarioError
            When they would be more than :data:`MAX_OUTPUT_TIMES`.
        """
        self.check_count(duration)
        if self.times is not None:
            inner = [t for t in self.times if 0 < t < duration]
            times = np.unique(np.array([0.0, *inner, duration]))
        elif self.every is not None:
            times = np.arange(0.0, duration, self.every)
            times = np.append(times[times < duration - 1e-9 * duration], duration)
        else:
            times = np.linspace(0.0, duration, self.frames)
        return times

    def check_count(self, duration: float) -> None:
        """Raise when the output times or isochrones over ``duration`` are more than a run makes.

        Parameters
        ----------
        duration : float
            Simulated duration in seconds.

        Raises
        ------
        ScenarioError
            Naming the key, what it asks for and :data:`MAX_OUTPUT_TIMES` (or
            :data:`MAX_ISOCHRONES`).
        """
        if self.isochrone_every is not None and duration / self.isochrone_every > MAX_ISOCHRONES:
            raise ScenarioError(
                f"output.isochrone_every = {format_duration(self.isochrone_every)} over "
                f"{format_duration(duration)} asks for "
                f"{duration / self.isochrone_every:.3g} isochrones; a run draws at most "
                f"{MAX_ISOCHRONES}: give a longer isochrone_every"
            )
        if self.every is None or self.times is not None:
            return  # frames and times are bounded by their own ranges
        count = duration / self.every + 1
        if count > MAX_OUTPUT_TIMES:
            raise ScenarioError(
                f"output.every = {format_duration(self.every)} over "
                f"{format_duration(duration)} asks for {count:.3g} output times; a run records "
                f"at most {MAX_OUTPUT_TIMES} (a frame and a .vti file each): give a longer "
                "every or fewer frames"
            )


def parse_size(value: Any, name: str = "render.size") -> tuple[int, int]:
    """Read a frame size written as ``"1280x960"`` or ``[1280, 960]``.

    Parameters
    ----------
    value : str or sequence of int
        The size.
    name : str, optional
        Its name, for messages.

    Returns
    -------
    tuple of int
        (width, height) in pixels.

    Raises
    ------
    ScenarioError
        When it is not two whole numbers between 16 and 8192.
    """
    if isinstance(value, str):
        match = re.fullmatch(r"\s*(\d+)\s*[xX×]\s*(\d+)\s*", value)
        size = (int(match.group(1)), int(match.group(2))) if match else None
    elif (
        isinstance(value, list | tuple)
        and len(value) == 2
        and all(isinstance(v, int) and not isinstance(v, bool) for v in value)
    ):
        size = (int(value[0]), int(value[1]))
    else:
        size = None
    if size is None or not all(16 <= s <= 8192 for s in size):
        raise ScenarioError(
            f"{name} = {value!r} is not a frame size; write WIDTHxHEIGHT, such as 1280x960 "
            "(each 16 to 8192 pixels)"
        )
    return size


def _colour(value: Any, name: str) -> tuple[float, float, float]:
    if isinstance(value, str):
        match = re.fullmatch(r"#?([0-9a-fA-F]{6})", value.strip())
        if match:
            h = match.group(1)
            return tuple(int(h[i : i + 2], 16) / 255.0 for i in (0, 2, 4))
    elif isinstance(value, list | tuple) and len(value) == 3:
        rgb = tuple(float(v) for v in value if isinstance(v, int | float))
        if len(rgb) == 3 and all(0.0 <= c <= 1.0 for c in rgb):
            return rgb
    raise ScenarioError(
        f'{name} = {value!r} is not a colour; write "#5c9e29" or [0.36, 0.62, 0.16]'
    )


@dataclass(frozen=True)
class RenderSpec(_Section):
    """How a case is drawn (the ``[render]`` table; also :attr:`app.case.Case.render`).

    Parameters
    ----------
    size : tuple of int
        Frame size (width, height) in pixels, written "1280x960".
    bloom_color, front_color : tuple of float
        Colours of the bloom and of the phi = 0 line, each component in [0, 1]; written
        "#rrggbb" or [r, g, b].
    bloom_opacity : float
        Opacity of the bloom where phi <= 0, in (0, 1].
    camera : {"oblique", "top"}
        Initial camera preset.
    vertical_exaggeration : float
        Factor on terrain heights.
    furniture : bool
        Draw the map furniture: scale bar, north arrow, legend, credit line, wind arrow.
    front : bool
        Draw the front line (phi = 0) over the bloom.
    credit : str, optional
        A credit line of the user's added to the data's (a satellite picture's, say).
    anti_aliasing : bool
        Smooth edges in frames (FXAA's edge blend on the rendered picture, about 0.007 s a
        1280x960 frame); false leaves shores, lines and furniture jagged.
    feather : float, optional
        Width in metres ("150 m", 0 to 100 km) over which the bloom's opacity ramps up from
        0 at its front; "0 m" draws a hard edge. By default two grid cells
        (:data:`app._texture.FEATHER_CELLS`).
    drift_arrows : bool
        Draw the drift (currents plus the wind's share, as the solver gets it, at the
        frame's time) as arrows over the water, with a key giving the length of a round
        speed (:mod:`app.render.arrows`).
    growth_underlay : bool
        Draw the growth raster (``[growth] raster``) under the bloom, with a colour bar
        in m/h.
    """

    SECTION: ClassVar[str] = "render"
    size: tuple[int, int] = param((1280, 960))
    bloom_color: tuple[float, float, float] = param((0.36, 0.62, 0.16))
    front_color: tuple[float, float, float] = param((0.95, 0.85, 0.1))
    bloom_opacity: float = param(0.85, kind="float", lo=0.0, hi=1.0, lo_open=True)
    camera: Literal["oblique", "top"] = param("oblique", kind="str")
    vertical_exaggeration: float = param(10.0, kind="float", lo=0.0, hi=1000.0)
    furniture: bool = param(True, kind="bool")
    front: bool = param(True, kind="bool")
    credit: str | None = param(kind="str")
    anti_aliasing: bool = param(True, kind="bool")
    feather: float | None = param(unit="length", lo=0.0, hi=1e5)
    drift_arrows: bool = param(False, kind="bool")
    growth_underlay: bool = param(False, kind="bool")

    def _validate(self) -> None:
        object.__setattr__(self, "size", parse_size(self.size))
        for name in ("bloom_color", "front_color"):
            object.__setattr__(self, name, _colour(getattr(self, name), f"render.{name}"))
        if self.camera not in ("oblique", "top"):
            raise ScenarioError(f'render.camera = {self.camera!r}; use "oblique" or "top"')


@dataclass(frozen=True)
class TerrainSpec(_Section):
    """The land drawn around the lake.

    Parameters
    ----------
    show : bool
        Draw terrain at all (false: flat land).
    dem : pathlib.Path, optional
        Elevation model (a GeoTIFF, an ESRI ASCII grid .asc or an SRTM .hgt tile; see
        :func:`gis.read_dem`), drawn hillshaded; without one the land is flat.
    lake_level : float, optional
        The lake surface in the DEM's datum, metres (default: estimated from the shore).
    height : float
        Without a DEM, the hill height of a synthetic relief rising from the shore, metres;
        0 (the default) draws flat land rather than invented hills.
    """

    SECTION: ClassVar[str] = "terrain"
    show: bool = param(True, kind="bool")
    dem: Path | None = param(kind="path")
    lake_level: float | None = param(unit="length", lo=-1000.0, hi=9000.0)
    height: float = param(0.0, unit="length", lo=0.0, hi=9000.0)


@dataclass(frozen=True)
class SolverSpec(_Section):
    """Numerical settings handed to :class:`solver.Simulation` (its defaults when not given).

    Parameters
    ----------
    cfl : float, optional
        Courant number of each step.
    reinit_every : int, optional
        Steps between reinitialisations of phi to a signed distance.
    scheme : {"cubic", "bilinear"}, optional
        Interpolation of the semi-Lagrangian backtrace.
    max_dt : float, optional
        Longest step in seconds ("10 min"); by default half the time between samples of
        forcing that changes in time, else unlimited.
    walls : {"congestion", "paper"}, optional
        How the shore acts: patches touching land are mats that the drift cannot push into
        it (default), or the paper's wall rule alone (kept for comparison).
    """

    SECTION: ClassVar[str] = "solver"
    cfl: float | None = param(kind="float", lo=0.0, lo_open=True)  # the solver caps it
    reinit_every: int | None = param(kind="int", lo=0, hi=100000)
    scheme: str | None = param(kind="str")
    max_dt: float | None = param(unit="time", lo=0.0, lo_open=True)
    walls: str | None = param(kind="str")

    def _validate(self) -> None:
        if self.scheme is not None and self.scheme not in ("cubic", "bilinear"):
            raise ScenarioError(f'solver.scheme = {self.scheme!r}; use "cubic" or "bilinear"')
        if self.walls is not None and self.walls not in ("congestion", "paper"):
            raise ScenarioError(
                f'solver.walls = {self.walls!r}; use "congestion" (mats kept at the shore) or '
                '"paper" (the paper\'s wall rule alone)'
            )

    def kwargs(self) -> dict[str, Any]:
        """Return the settings that were given, as keyword arguments."""
        return {
            f.name: getattr(self, f.name)
            for f in dataclasses.fields(self)
            if getattr(self, f.name) is not None
        }


@dataclass(frozen=True)
class EnsembleSpec(_Section):
    """Members of ``bloomfront ensemble`` and how each is perturbed (the ``[ensemble]`` table).

    Member 0 is always the unperturbed run; every other member draws its perturbations
    from ``numpy.random.SeedSequence(seed)`` spawned per member (see
    :mod:`app.ensemble.perturb`).

    Parameters
    ----------
    members : int
        Number of members, the unperturbed one included.
    seed : int
        Seed of the members' random numbers: the same seed gives the same ensemble.
    wind_speed_sd : float
        Standard deviation (m/s, "0.5 m/s") of an offset added to the wind speed: one per
        member, or a red-noise series with ``wind_correlation``.
    wind_correlation : float, optional
        Correlation time ("6 h") of the wind's offsets: they then change along the run.
    wind_direction_sd : float
        Standard deviation of an offset added to the wind's direction, degrees.
    wind_factor : pair of float, optional
        Range [lo, hi] from which each member draws its wind factor (uniform).
    growth_sd : float
        Standard deviation of a factor on the growth speed, in percent ("20 %"): a member's
        growth is ``growth * max(0, 1 + growth_sd / 100 * z)``, z standard normal.
    start_map_dilate_sd : float
        Standard deviation (m, "200 m") of a distance by which the start's patches grow
        (or shrink, when negative): the uncertainty of the observed start.
    """

    SECTION: ClassVar[str] = "ensemble"
    members: int = param(32, kind="int", lo=1, hi=100000)
    seed: int = param(0, kind="int", lo=0)
    wind_speed_sd: float = param(0.0, unit="speed", lo=0.0, hi=MAX_WIND_SPEED)
    wind_correlation: float | None = param(unit="time", lo=0.0, lo_open=True)
    wind_direction_sd: float = param(0.0, kind="float", lo=0.0, hi=360.0)
    wind_factor: tuple[float, float] | None = param(kind="pair", lo=0.0, hi=1.0)
    growth_sd: float = param(0.0)
    start_map_dilate_sd: float = param(0.0, unit="length", lo=0.0, hi=1e6)

    def _validate(self) -> None:
        sd = self.growth_sd
        if isinstance(sd, str):  # "20 %", or a bare "20"
            text = sd.strip().removesuffix("%").strip()
            try:
                sd = float(text)
            except ValueError:
                sd = None
        if isinstance(sd, bool) or not isinstance(sd, int | float) or not 0 <= sd <= 1000:
            raise ScenarioError(
                f"ensemble.growth_sd = {self.growth_sd!r} is not a percentage from 0 to 1000; "
                'write "20 %"'
            )
        object.__setattr__(self, "growth_sd", float(sd))
        if self.wind_factor is not None and self.wind_factor[0] > self.wind_factor[1]:
            raise ScenarioError(
                f"ensemble.wind_factor = {list(self.wind_factor)} is not a range [lo, hi] "
                "with lo <= hi"
            )


@dataclass(frozen=True)
class Scenario:
    """A whole scenario file.

    Parameters
    ----------
    name : str
        Title shown in the viewer and exports.
    duration : float
        Simulated time in seconds ("2 days").
    start : datetime, optional
        Simulated clock at time 0 (a TOML date-time); by default the station series' first
        time, else :data:`DEFAULT_START`.
    lake, grid, growth, drift, output, render, solver, terrain, ensemble
        The sections.
    seeds : tuple of SeedSpec
        Initial discs (``[[seeds]]``). With neither seeds nor a seed map, one patch is
        put where the water is farthest from any shore.
    seed_map : SeedMapSpec, optional
        Initial patches from an observed bloom map, instead of (or as well as) seeds.
    points : tuple of PointSpec
        Watch points (``[[points]]``), reported in points.csv and marked in frames.
    source : str
        Where the scenario came from, for messages.
    """

    name: str
    duration: float
    lake: LakeSpec
    start: datetime | None = None
    grid: GridSpec = GridSpec()
    seeds: tuple[SeedSpec, ...] = ()
    seed_map: SeedMapSpec | None = None
    points: tuple[PointSpec, ...] = ()
    growth: GrowthSpec = GrowthSpec()
    drift: DriftSpec = DriftSpec()
    output: OutputSpec = OutputSpec()
    render: RenderSpec = RenderSpec()
    solver: SolverSpec = SolverSpec()
    terrain: TerrainSpec = TerrainSpec()
    ensemble: EnsembleSpec = EnsembleSpec()
    source: str = "<scenario>"

    def __post_init__(self) -> None:
        if not (np.isfinite(self.duration) and self.duration > 0):
            raise ScenarioError(f"{self.source}: duration must be more than 0 s")
        try:
            self.output.check_count(self.duration)
        except ScenarioError as error:
            raise ScenarioError(f"{self.source}: {error}") from None
        if self.render.growth_underlay and self.growth.raster is None:
            raise ScenarioError(
                f"{self.source}: render.growth_underlay = true draws the growth raster, and "
                "[growth] gives one speed; give growth.raster or drop growth_underlay"
            )
        late = [t for t in self.output.times or () if t > self.duration]
        if late:
            raise ScenarioError(
                f"{self.source}: output.times has {format_duration(late[0])}, after the "
                f"duration ({format_duration(self.duration)}); lengthen the duration"
            )

    @property
    def output_times(self) -> np.ndarray:
        """Output times in seconds, from 0 to the duration."""
        return self.output.times_for(self.duration)

    def replace(self, **changes: Any) -> Scenario:
        """Return a copy with the given fields changed (validated again)."""
        return dataclasses.replace(self, **changes)


_SECTIONS = {
    "lake": LakeSpec,
    "grid": GridSpec,
    "seed_map": SeedMapSpec,
    "growth": GrowthSpec,
    "drift": DriftSpec,
    "output": OutputSpec,
    "render": RenderSpec,
    "solver": SolverSpec,
    "terrain": TerrainSpec,
    "ensemble": EnsembleSpec,
}
_TOP = ["name", "start", "duration", "seeds", "points", *_SECTIONS]


def _start(value: Any, where: str) -> datetime:
    if isinstance(value, datetime):
        return value
    if isinstance(value, date):  # a TOML date: midnight
        return datetime.combine(value, time())
    if isinstance(value, str):
        try:
            return datetime.fromisoformat(value)
        except ValueError:
            pass
    shown = repr(value) if isinstance(value, str) else value
    raise ScenarioError(
        f"{where}: start = {shown} is not a date and time; write 2021-05-30T08:00:00+08:00"
    )


def parse_scenario(
    data: dict[str, Any], *, source: str = "<scenario>", base: Path | None = None
) -> Scenario:
    """Build a :class:`Scenario` from a parsed TOML document.

    Parameters
    ----------
    data : dict
        The document (as from :func:`tomllib.loads`).
    source : str, optional
        Where it came from, for messages.
    base : pathlib.Path, optional
        Folder that relative file names are resolved against.

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    ScenarioError
        For an unknown key (with the closest valid one suggested), a missing section, a bad
        unit or a value out of range.
    """
    for key in data:
        if key not in _TOP:
            raise unknown_key(key, _TOP, source)
    if "lake" not in data:
        raise ScenarioError(f"{source}: no [lake]; add lake_at = [lon, lat], file or image")
    if "duration" not in data:
        raise ScenarioError(f'{source}: no duration; add duration = "2 days"')
    kw: dict[str, Any] = {"source": source}
    kw["name"] = data.get("name", Path(source).stem)
    if not isinstance(kw["name"], str):
        raise ScenarioError(f"{source}: name = {kw['name']!r} is not text")
    try:
        kw["duration"] = parse(data["duration"], "time", name="duration")
    except ScenarioError as error:
        raise ScenarioError(f"{source}: {error}") from None
    if "start" in data:
        kw["start"] = _start(data["start"], source)
    for key, cls in _SECTIONS.items():
        if key in data:
            kw[key] = from_table(cls, data[key], section=key, where=source, base=base)
    for key, cls, columns in (
        ("seeds", SeedSpec, "lon, lat, radius"),
        ("points", PointSpec, "name, lon, lat"),
    ):
        tables = data.get(key, [])
        if isinstance(tables, dict):
            tables = [tables]
        if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
            raise ScenarioError(f"{source}: {key} must be [[{key}]] tables with {columns}")
        kw[key] = tuple(from_table(cls, t, section=key, where=source, base=base) for t in tables)
    names = [p.name for p in kw["points"]]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ScenarioError(f"{source}: two [[points]] are named {twice[0]!r}; name each once")
    return Scenario(**kw)


def load_scenario(path: str | Path) -> Scenario:
    """Read a scenario file.

    Parameters
    ----------
    path : str or pathlib.Path
        The TOML file; relative file names inside it are relative to its folder.

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    ScenarioError
        When the file is missing, unreadable or not valid TOML, or its content is bad.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")  # a byte-order mark is not a statement
    except FileNotFoundError:
        raise ScenarioError(f"scenario file {str(path)!r} not found") from None
    except UnicodeDecodeError as error:
        line = path.read_bytes()[: error.start].count(b"\n") + 1
        raise ScenarioError(
            f"{path}, line {line}: the file is not UTF-8 (byte 0x{error.object[error.start]:02x}"
            "); save it as UTF-8"
        ) from None
    except OSError as error:
        reason = getattr(error, "strerror", None) or str(error)
        raise ScenarioError(f"cannot read scenario file {str(path)!r}: {reason}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError(f"{path}: not valid TOML: {error}") from None
    return parse_scenario(data, source=str(path), base=path.resolve().parent)


def default_scenario() -> Scenario:
    """Return the built-in default: Taihu, three northern bays, two days."""
    return parse_scenario(tomllib.loads(DEFAULT_TOML), source="built-in default")

"""Azimuthal equidistant projection about the lake, and geodesic areas (GeographicLib).

Both use Karney's geodesic algorithms on the WGS84 ellipsoid of ``geographiclib``'s
``Geodesic.WGS84``. For speed on arrays they run GeographicLib's C implementation that PROJ
ships (``pyproj.Geod``: ``geod_inverse``, ``geod_direct``, ``geod_polygonarea``); the pure
Python ``geographiclib`` gives the same numbers (to 1e-9 m) and is used with
``engine="geographiclib"``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import pyproj
from geographiclib.geodesic import Geodesic
from geographiclib.polygonarea import PolygonArea

from ._checks import shown
from ._crs import check_lonlat
from ._errors import GISError
from .outline import Outline, check_outline

__all__ = ["Projection", "check_projection", "geodesic_area"]

Engine = Literal["proj", "geographiclib"]
_WGS84 = Geodesic.WGS84
_GEOD = pyproj.Geod(a=_WGS84.a, f=_WGS84.f)


def _pair(a: object, b: object, where: str) -> tuple[np.ndarray, np.ndarray]:
    """Two float64 arrays broadcast together, or a GISError naming ``where``."""
    try:
        return np.broadcast_arrays(np.asarray(a, float), np.asarray(b, float))
    except (TypeError, ValueError):
        raise GISError(
            f"{where}: ({shown(a, 40)}, {shown(b, 40)}) must be numbers or arrays of numbers "
            "of matching shapes"
        ) from None


def _check_engine(engine: str) -> None:
    if engine not in ("proj", "geographiclib"):
        raise GISError(f"engine={engine!r} is unknown; use 'proj' or 'geographiclib'")


@dataclass(frozen=True)
class Projection:
    """Azimuthal equidistant projection about ``(lon0, lat0)`` on WGS84.

    A point at geodesic distance ``s`` and azimuth ``alpha`` (clockwise from north) from the
    centre maps to ``x = s sin(alpha)``, ``y = s cos(alpha)`` metres: x east, y north.
    Forward uses the geodesic Inverse problem, inverse uses the Direct problem.

    Parameters
    ----------
    lon0, lat0 : float
        The centre in degrees.
    engine : {"proj", "geographiclib"}
        ``"proj"`` (default) runs GeographicLib's C geodesic vectorised through pyproj;
        ``"geographiclib"`` loops over points with the pure-Python package (slower, the
        same numbers).

    Raises
    ------
    GISError
        When the centre is not two numbers in lon/lat.
    """

    lon0: float
    lat0: float
    engine: Engine = field(default="proj", compare=False)

    def __post_init__(self) -> None:
        lon0, lat0 = _pair(self.lon0, self.lat0, "Projection centre")
        if lon0.shape != ():
            raise GISError(f"Projection centre ({self.lon0!r}, {self.lat0!r}) must be two numbers")
        check_lonlat(np.array([[lon0, lat0]]), "Projection centre")
        _check_engine(self.engine)
        object.__setattr__(self, "lon0", float(lon0))
        object.__setattr__(self, "lat0", float(lat0))

    @classmethod
    def for_outline(cls, outline: Outline, *, engine: Engine = "proj") -> Projection:
        """Return the projection centred on the middle of an outline's lon/lat bounds.

        Parameters
        ----------
        outline : Outline
            The lake.
        engine : {"proj", "geographiclib"}
            As for :class:`Projection`.

        Returns
        -------
        Projection
            Centred at ``((lon_min + lon_max) / 2, (lat_min + lat_max) / 2)`` (across the
            antimeridian, that longitude taken back to -180..180).
        """
        lon_min, lat_min, lon_max, lat_max = check_outline(
            outline, "Projection.for_outline"
        ).bounds
        lon0 = 0.5 * (lon_min + lon_max)
        lon0 = lon0 - 360.0 if lon0 > 180.0 else lon0
        return cls(lon0, 0.5 * (lat_min + lat_max), engine=engine)

    @property
    def crs(self) -> pyproj.CRS:
        """The same projection as a CRS, for georeferenced files (GeoTIFF, NetCDF).

        PROJ's ellipsoidal ``aeqd`` solves the same geodesic problems (GeographicLib's
        algorithms), so a GIS that reads this CRS places the grid where it is here.
        """
        return pyproj.CRS.from_proj4(
            f"+proj=aeqd +lat_0={self.lat0!r} +lon_0={self.lon0!r} +x_0=0 +y_0=0 "
            "+datum=WGS84 +units=m +no_defs"
        )

    def forward(self, lon: object, lat: object) -> tuple[np.ndarray, np.ndarray]:
        """Project lon/lat degrees to x/y metres.

        Parameters
        ----------
        lon, lat : array_like
            Degrees, broadcast together.

        Returns
        -------
        x, y : numpy.ndarray
            Metres east and north of the centre, float64, of the broadcast shape.

        Raises
        ------
        GISError
            When a value is not a finite number, or |lon| > 180 or |lat| > 90.
        """
        lon, lat = _pair(lon, lat, "Projection.forward")
        shape = lon.shape
        lon, lat = lon.ravel(), lat.ravel()
        check_lonlat(np.column_stack([lon, lat]), "Projection.forward")
        if self.engine == "proj":
            az, _, s = _GEOD.inv(
                np.full_like(lon, self.lon0), np.full_like(lat, self.lat0), lon, lat
            )
            az, s = np.radians(np.asarray(az)), np.asarray(s)
        else:
            mask = Geodesic.DISTANCE | Geodesic.AZIMUTH
            res = [
                _WGS84.Inverse(self.lat0, self.lon0, b, a, mask)
                for a, b in zip(lon.tolist(), lat.tolist(), strict=True)
            ]
            az = np.radians(np.array([r["azi1"] for r in res], dtype=float))
            s = np.array([r["s12"] for r in res], dtype=float)
        x, y = s * np.sin(az), s * np.cos(az)
        return x.reshape(shape)[()], y.reshape(shape)[()]

    def inverse(self, x: object, y: object) -> tuple[np.ndarray, np.ndarray]:
        """Unproject x/y metres to lon/lat degrees.

        Parameters
        ----------
        x, y : array_like
            Metres east and north of the centre, broadcast together.

        Returns
        -------
        lon, lat : numpy.ndarray
            Degrees, float64, of the broadcast shape.

        Raises
        ------
        GISError
            When a value is not a finite number.
        """
        x, y = _pair(x, y, "Projection.inverse")
        shape = x.shape
        x, y = x.ravel(), y.ravel()
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise GISError("Projection.inverse: x/y contain NaN or infinity")
        s = np.hypot(x, y)
        az = np.degrees(np.arctan2(x, y))
        if self.engine == "proj":
            lon, lat, _ = _GEOD.fwd(np.full_like(s, self.lon0), np.full_like(s, self.lat0), az, s)
            lon, lat = np.asarray(lon, float), np.asarray(lat, float)
        else:
            mask = Geodesic.LATITUDE | Geodesic.LONGITUDE | Geodesic.LONG_UNROLL
            res = [
                _WGS84.Direct(self.lat0, self.lon0, a, d, mask)
                for a, d in zip(az.tolist(), s.tolist(), strict=True)
            ]
            lon = np.array([r["lon2"] for r in res], dtype=float)
            lat = np.array([r["lat2"] for r in res], dtype=float)
            lon = (lon + 180.0) % 360.0 - 180.0
        return lon.reshape(shape)[()], lat.reshape(shape)[()]


def check_projection(projection: object, where: str) -> Projection:
    """Return ``projection`` when it is a :class:`Projection`, else raise saying how to get one.

    Parameters
    ----------
    projection : object
        What the caller was given.
    where : str
        The caller, for the message.

    Returns
    -------
    Projection
        ``projection`` itself.

    Raises
    ------
    GISError
        When ``projection`` is not a :class:`Projection` (a name such as ``"aeqd"``, or a
        pyproj object, most likely).
    """
    if isinstance(projection, Projection):
        return projection
    raise GISError(
        f"{where}: projection={shown(projection)} (type {type(projection).__name__}) is not "
        "a gis.Projection; give gis.Projection.for_outline(outline) or gis.Projection(lon0, "
        "lat0) (the projection is always azimuthal equidistant about the lake)"
    )


def _ring_area(ring: np.ndarray, engine: Engine) -> float:
    if engine == "proj":
        area, _ = _GEOD.polygon_area_perimeter(ring[:, 0], ring[:, 1])
        return abs(float(area))
    poly = PolygonArea(_WGS84)
    for lon, lat in ring.tolist():
        poly.AddPoint(lat, lon)
    _, _, area = poly.Compute(reverse=False, sign=True)
    return abs(float(area))


def geodesic_area(outline: Outline, *, engine: Engine = "proj") -> float:
    """Compute the water area of an outline on the WGS84 ellipsoid, islands subtracted.

    Parameters
    ----------
    outline : Outline
        The lake.
    engine : {"proj", "geographiclib"}
        ``"proj"`` runs GeographicLib's C ``geod_polygonarea`` through pyproj;
        ``"geographiclib"`` its pure-Python ``PolygonArea`` (slower, the same area).

    Returns
    -------
    float
        Square metres: the sum over polygons of the exterior's area minus its holes'.

    Raises
    ------
    GISError
        When ``outline`` is not an :class:`Outline`, or ``engine`` is unknown.
    """
    _check_engine(engine)
    total = 0.0
    for polygon in check_outline(outline, "geodesic_area").polygons:
        total += _ring_area(polygon.exterior, engine)
        total -= sum(_ring_area(h, engine) for h in polygon.holes)
    return total

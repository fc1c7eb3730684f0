"""A small gazetteer of the world's large (and some well-studied) lakes, and time zones.

The built-in lake map (GSHHG) has no names, only ids; :func:`lake_name` finds the name of
a lake from its place and size. Each entry is a lake's English name as Wikipedia's article
on it titles it, a point on its water (the article's coordinates, rounded to about 0.05
degrees and moved onto open water where they fell on an island), and its surface area in
km^2 (the article's; for lakes whose area swings with the seasons or the years, such as
Poyang, Tonle Sap, Great Salt Lake or Urmia, a middle value). Every point was checked to
lie on the water of a GSHHG lake whose area is within :data:`AREA_FACTOR` of the entry's;
lakes that GSHHG does not hold as lakes (Maracaibo and Pontchartrain are sea there) or
holds in part (Dongting) are left out.
"""

from __future__ import annotations

import math
import zoneinfo
from typing import NamedTuple

__all__ = ["LAKES", "Lake", "lake_name", "time_zone"]


class Lake(NamedTuple):
    """A gazetteer entry: ``name``, a point ``lon``, ``lat`` on its water, ``area_km2``."""

    name: str
    lon: float
    lat: float
    area_km2: float


#: The gazetteer, largest first.
LAKES: tuple[Lake, ...] = tuple(
    Lake(*entry)
    for entry in (
        ("Caspian Sea", 50.5, 41.7, 371_000),
        ("Lake Superior", -87.5, 47.7, 82_100),
        ("Lake Victoria", 33.0, -1.0, 59_947),
        ("Lake Huron", -82.4, 44.8, 59_600),
        ("Lake Michigan", -87.0, 44.0, 58_000),
        ("Lake Tanganyika", 29.5, -6.0, 32_600),
        ("Lake Baikal", 108.1, 53.5, 31_722),
        ("Great Bear Lake", -121.0, 66.0, 31_153),
        ("Lake Malawi", 34.6, -12.0, 29_600),
        ("Great Slave Lake", -114.5, 61.7, 27_200),
        ("Lake Erie", -81.2, 42.2, 25_700),
        ("Lake Winnipeg", -97.8, 52.5, 24_514),
        ("Lake Ontario", -77.9, 43.7, 18_960),
        ("Lake Ladoga", 31.5, 60.9, 17_700),
        ("Lake Balkhash", 74.5, 46.3, 16_400),
        ("Lake Onega", 35.5, 61.7, 9_720),
        ("Lake Titicaca", -69.3, -15.8, 8_372),
        ("Lake Nicaragua", -85.4, 11.6, 8_264),
        ("Lake Athabasca", -109.5, 59.3, 7_850),
        ("Reindeer Lake", -102.2, 57.2, 6_650),
        ("Lake Turkana", 36.0, 3.6, 6_405),
        ("Issyk-Kul", 77.3, 42.4, 6_236),
        ("Lake Vänern", 13.3, 58.9, 5_655),
        ("Lake Kariba", 27.9, -17.0, 5_580),
        ("Lake Winnipegosis", -100.0, 52.8, 5_374),
        ("Lake Albert", 30.9, 1.7, 5_300),
        ("Lake Urmia", 45.5, 37.7, 5_200),
        ("Lake Mweru", 28.7, -9.0, 5_120),
        ("Lake Nipigon", -88.5, 49.8, 4_848),
        ("Lake Manitoba", -98.8, 50.9, 4_624),
        ("Great Salt Lake", -112.5, 41.2, 4_400),
        ("Lake Saimaa", 28.5, 61.2, 4_400),
        ("Lake of the Woods", -94.9, 49.3, 4_350),
        ("Qinghai Lake", 100.2, 36.9, 4_317),
        ("Lake Khanka", 132.4, 45.0, 4_190),
        ("Lake Van", 42.9, 38.6, 3_755),
        ("Lake Tana", 37.3, 12.0, 3_673),
        ("Lake Peipus", 27.5, 58.7, 3_555),
        ("Poyang Lake", 116.3, 29.1, 3_210),
        ("Tonlé Sap", 104.0, 12.9, 2_700),
        ("Lake Kivu", 29.2, -2.0, 2_700),
        ("Lake Tai (Taihu)", 120.2, 31.2, 2_250),
        ("Hongze Lake", 118.7, 33.3, 1_960),
        ("Lake Okeechobee", -80.8, 26.95, 1_900),
        ("Lake Vättern", 14.55, 58.35, 1_893),
        ("Lake Champlain", -73.3, 44.5, 1_269),
        ("Lake Sevan", 45.3, 40.4, 1_242),
        ("Lake Toba", 98.9, 2.6, 1_130),
        ("Lake Chapala", -103.0, 20.2, 1_100),
        ("Lake Ilmen", 31.3, 58.27, 982),
        ("Chaohu", 117.55, 31.55, 770),
        ("Lake Biwa", 136.1, 35.25, 670),
        ("Lake Taupō", 175.9, -38.8, 616),
        ("Dead Sea", 35.5, 31.5, 605),
        ("Lake Balaton", 17.7, 46.85, 592),
        ("Lake Geneva", 6.5, 46.45, 580),
        ("Lake Winnebago", -88.4, 44.0, 557),
        ("Lake Constance", 9.4, 47.6, 536),
        ("Lake Tahoe", -120.04, 39.09, 496),
        ("Lough Neagh", -6.4, 54.6, 392),
        ("Lake Garda", 10.7, 45.65, 370),
        ("Lake Ohrid", 20.75, 41.0, 358),
        ("Lake Neusiedl", 16.75, 47.85, 315),
        ("Dianchi", 102.7, 24.85, 298),
        ("Erhai", 100.2, 25.8, 250),
        ("Sea of Galilee", 35.59, 32.82, 166),
    )
)

#: How far a lake's area may be from its entry's (either way) for the name to be given:
#: outlines and published areas differ (islands, river mouths, lakes that swing in size),
#: and GSHHG joins Superior, Michigan and Huron into one lake of 200,000 km^2 (3.4 times
#: Michigan's), which is then named after the one of the three the user pointed at.
AREA_FACTOR = 3.5


def _east_of(lon: float, west: float) -> float:
    """Degrees from ``west`` eastwards to ``lon``, in [0, 360)."""
    return (lon - west) % 360.0


def lake_name(
    bounds: tuple[float, float, float, float],
    area_m2: float,
    near: tuple[float, float] | None = None,
) -> str | None:
    """Return the name of the gazetteer's lake that a lake is, or None when none is.

    An entry names the lake when its point lies within the lake's lon/lat box and its area
    is within :data:`AREA_FACTOR` of the lake's; of several (two lakes that an outline
    joins, such as Michigan and Huron), the one nearest ``near``.

    Parameters
    ----------
    bounds : tuple of float
        The lake's (west, south, east, north) in degrees; west may be east of east for a
        lake across the antimeridian.
    area_m2 : float
        Its water area.
    near : pair of float, optional
        (lon, lat) of a point of the lake (where the user pointed); the box's middle by
        default.

    Returns
    -------
    str or None
        The lake's name, or None (not a lake of the gazetteer, or bad numbers).
    """
    west, south, east, north = (float(v) for v in bounds)
    area_km2 = float(area_m2) / 1e6
    if not (area_km2 > 0 and all(math.isfinite(v) for v in (west, south, east, north))):
        return None
    span = _east_of(east, west) if east != west else 0.0
    if near is None:
        near = (west + span / 2, (south + north) / 2)
    best, best_distance = None, math.inf
    for lake in LAKES:
        if not (south <= lake.lat <= north and _east_of(lake.lon, west) <= span):
            continue
        if abs(math.log(area_km2 / lake.area_km2)) > math.log(AREA_FACTOR):
            continue
        dlon = (lake.lon - near[0] + 180.0) % 360.0 - 180.0
        distance = math.hypot(dlon * math.cos(math.radians(lake.lat)), lake.lat - near[1])
        if distance < best_distance:
            best, best_distance = lake.name, distance
    return best


def time_zone(lon: float, lat: float) -> zoneinfo.ZoneInfo | None:
    """Return the IANA time zone at a place (timezonefinder's boundaries), or None.

    Parameters
    ----------
    lon, lat : float
        The place, degrees.

    Returns
    -------
    zoneinfo.ZoneInfo or None
        Its zone (``Asia/Shanghai``); None where none is known (a bad point, a zone this
        machine's zone data lacks), so that a run goes on in the clock it was given.
    """
    try:
        from timezonefinder import TimezoneFinder

        with TimezoneFinder() as finder:  # a few ms; its files closed again
            name = finder.timezone_at(lng=(float(lon) + 180.0) % 360.0 - 180.0, lat=lat)
        return None if name is None else zoneinfo.ZoneInfo(name)
    except (ImportError, ValueError, OSError, zoneinfo.ZoneInfoNotFoundError):
        return None

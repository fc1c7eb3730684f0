"""Coordinate reference systems: reading ``.prj`` files and converting to lon/lat."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
import pyproj

from ._checks import shown
from ._errors import GISError

__all__ = [
    "WGS84",
    "check_crs",
    "check_lonlat",
    "crs_from_prj",
    "from_lonlat",
    "parse_crs",
    "to_lonlat",
    "transformer",
]

#: lon/lat on WGS84 (EPSG:4326), the CRS of every outline.
WGS84 = pyproj.CRS.from_epsg(4326)


@lru_cache(maxsize=32)
def _cached(src: str, dst: str) -> pyproj.Transformer:
    return pyproj.Transformer.from_crs(
        pyproj.CRS.from_wkt(src), pyproj.CRS.from_wkt(dst), always_xy=True
    )


def transformer(src: pyproj.CRS, dst: pyproj.CRS) -> pyproj.Transformer:
    """Return a (cached) x/y-ordered transformer from ``src`` to ``dst``.

    Parameters
    ----------
    src, dst : pyproj.CRS
        The CRSs.

    Returns
    -------
    pyproj.Transformer
        ``always_xy=True`` (lon before lat, easting before northing).
    """
    return _cached(src.to_wkt(), dst.to_wkt())


def parse_crs(crs: object, where: str) -> pyproj.CRS:
    """Turn ``crs`` (an EPSG code, a string or a ``pyproj.CRS``) into a ``pyproj.CRS``.

    Parameters
    ----------
    crs : int, str or pyproj.CRS
        ``32651``, ``"EPSG:32651"``, a WKT or PROJ string, or a CRS object.
    where : str
        What the CRS belongs to (a file name), for the error message.

    Returns
    -------
    pyproj.CRS
        The parsed CRS.

    Raises
    ------
    GISError
        When pyproj does not know the CRS.
    """
    if isinstance(crs, pyproj.CRS):
        return check_crs(crs, where)
    if isinstance(crs, bool) or not isinstance(crs, (int, str, dict)):
        raise GISError(
            f"{where}: crs={shown(crs, 80)} (type {type(crs).__name__}) is not a CRS; "
            "give an EPSG code such as 32651 or 'EPSG:32651', a WKT or PROJ string, or a "
            "pyproj.CRS"
        )
    try:
        parsed = pyproj.CRS.from_user_input(crs)
    except (pyproj.exceptions.CRSError, pyproj.exceptions.ProjError) as exc:
        raise GISError(
            f"{where}: unknown coordinate reference system {shown(crs, 80)} ({exc}); "
            "give an EPSG code such as 'EPSG:32651' or a WKT string that pyproj understands"
        ) from None
    return check_crs(parsed, where)


def _first_line(exc: Exception) -> str:
    """Return the first line of pyproj's message (it can run to several)."""
    return str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__


def check_crs(crs: pyproj.CRS, where: str) -> pyproj.CRS:
    """Return ``crs`` when its x/y convert to lon/lat WGS84, else raise saying why not.

    A local engineering CRS (``LOCAL_CS[...]``, as CAD programs write), a vertical or a
    geocentric CRS, or one of another planet has no such conversion.

    Parameters
    ----------
    crs : pyproj.CRS
        The CRS.
    where : str
        What the CRS belongs to (a file name), for the error message.

    Returns
    -------
    pyproj.CRS
        ``crs`` itself.

    Raises
    ------
    GISError
        When ``crs`` is not a geographic or projected 2-D CRS, or pyproj has no
        transformation from it to lon/lat WGS84.
    """
    if crs == WGS84:
        return crs
    reason = ""
    if not (crs.is_geographic or crs.is_projected):
        reason = f"its type is {crs.type_name}, not a map projection or lon/lat"
    else:
        try:
            transformer(crs, WGS84)
        except (pyproj.exceptions.ProjError, pyproj.exceptions.CRSError) as exc:
            reason = _first_line(exc)
    if reason:
        raise GISError(
            f"{where}: the coordinate reference system {crs.name!r} cannot be converted to "
            f"lon/lat ({reason}); give the data's real map CRS (an EPSG code such as "
            "'EPSG:32651'), or georeference a drawing (LOCAL_CS, CAD) in a GIS first"
        )
    return crs


def crs_from_prj(prj: Path) -> pyproj.CRS:
    """Read the CRS of a ``.prj`` file (ESRI or OGC WKT).

    Parameters
    ----------
    prj : pathlib.Path
        The ``.prj`` file.

    Returns
    -------
    pyproj.CRS
        The CRS it names.

    Raises
    ------
    GISError
        When the file is not a WKT that pyproj knows.
    """
    try:
        text = prj.read_text(encoding="utf-8-sig", errors="replace").strip()
    except OSError as exc:
        raise GISError(f"{prj}: cannot read the .prj ({exc.strerror or exc})") from None
    errors = (pyproj.exceptions.CRSError, pyproj.exceptions.ProjError)
    for parse in (pyproj.CRS.from_wkt, pyproj.CRS.from_user_input):
        try:
            return check_crs(parse(text), str(prj))
        except errors:
            continue
    raise GISError(
        f"{prj}: unknown projection {shown(text, 80)}; replace the .prj with the WKT of the "
        "data's CRS (for example from https://epsg.io, 'ESRI WKT'), or delete it if the "
        "coordinates are lon/lat WGS84"
    )


def _transform(
    src: pyproj.CRS,
    dst: pyproj.CRS,
    x: np.ndarray,
    y: np.ndarray,
    where: str,
    *,
    strict: bool,
) -> tuple[np.ndarray, np.ndarray]:
    """``transformer(src, dst).transform(x, y)``, pyproj's errors as a GISError.

    ``strict``: every point must convert to finite numbers; otherwise points outside the
    CRS's area come back as inf.
    """
    try:
        u, v = transformer(src, dst).transform(x, y, errcheck=strict)
    except (pyproj.exceptions.ProjError, pyproj.exceptions.CRSError) as exc:
        u = v = None
        reason = _first_line(exc)
    else:
        u, v = np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64)
        finite = np.all(np.isfinite(u)) and np.all(np.isfinite(v))
        reason = "" if finite or not strict else "a point has no finite result"
    if reason:
        raise GISError(
            f"{where or 'coordinates'}: cannot convert coordinates from {src.name!r} to "
            f"{dst.name!r} ({reason}); some points lie outside the area that CRS covers: "
            "check that the CRS is the data's"
        )
    return u, v


def to_lonlat(xy: np.ndarray, crs: pyproj.CRS | None, where: str = "") -> np.ndarray:
    """Convert an (n, 2) array of coordinates in ``crs`` to lon/lat WGS84.

    Parameters
    ----------
    xy : numpy.ndarray
        Coordinates (n, 2) in ``crs``, x (easting or lon) first.
    crs : pyproj.CRS or None
        Their CRS; None means they already are lon/lat WGS84.
    where : str
        The file they came from, for the message.

    Returns
    -------
    numpy.ndarray
        (n, 2) float64 lon/lat.

    Raises
    ------
    GISError
        When pyproj cannot convert a point (outside the CRS's area of use).
    """
    xy = np.asarray(xy, dtype=np.float64)
    if crs is None or crs == WGS84:
        return xy
    lon, lat = _transform(crs, WGS84, xy[:, 0], xy[:, 1], where, strict=True)
    return np.column_stack([lon, lat])


def from_lonlat(
    lon: np.ndarray, lat: np.ndarray, crs: pyproj.CRS | None, where: str = ""
) -> tuple[np.ndarray, np.ndarray]:
    """Convert lon/lat WGS84 to coordinates in ``crs`` (the inverse of :func:`to_lonlat`).

    Parameters
    ----------
    lon, lat : numpy.ndarray
        Degrees.
    crs : pyproj.CRS or None
        The target CRS; None means lon/lat WGS84 (no change).
    where : str
        The file of ``crs``, for the message.

    Returns
    -------
    x, y : numpy.ndarray
        Coordinates in ``crs``, of the input's shape; inf where a point lies outside the
        area ``crs`` covers.

    Raises
    ------
    GISError
        When pyproj cannot convert at all.
    """
    if crs is None or crs == WGS84:
        return np.asarray(lon), np.asarray(lat)
    return _transform(WGS84, crs, np.asarray(lon), np.asarray(lat), where, strict=False)


def check_lonlat(lonlat: np.ndarray, where: str) -> None:
    """Raise when coordinates that should be lon/lat are not.

    Parameters
    ----------
    lonlat : numpy.ndarray
        (n, 2) coordinates, lon first.
    where : str
        The file or value they came from, for the message.

    Raises
    ------
    GISError
        On a non-finite value, or when |lon| > 180 or |lat| > 90 (projected metres, most
        likely).
    """
    lonlat = np.asarray(lonlat, dtype=np.float64)
    if not np.all(np.isfinite(lonlat)):
        raise GISError(f"{where}: coordinates contain NaN or infinity; fix the geometry")
    bad = (np.abs(lonlat[:, 0]) > 180.0) | (np.abs(lonlat[:, 1]) > 90.0)
    if np.any(bad):
        x, y = lonlat[np.argmax(bad)]
        raise GISError(
            f"{where}: coordinate ({x:.6g}, {y:.6g}) is not lon/lat (needs |lon| <= 180 and "
            "|lat| <= 90); the data look projected (metres): put the CRS next to it (a .prj "
            "for a shapefile, or pass crs=...), or reproject it to lon/lat WGS84 (EPSG:4326)"
        )

"""Coordinate reference systems: reading ``.prj`` files and converting to lon/lat."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np
import pyproj

from ._errors import GISError

__all__ = [
    "WGS84",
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
        return crs
    try:
        return pyproj.CRS.from_user_input(crs)
    except pyproj.exceptions.CRSError as exc:
        raise GISError(
            f"{where}: unknown coordinate reference system {crs!r} ({exc}); give an EPSG code "
            "such as 'EPSG:32651' or a WKT string that pyproj understands"
        ) from None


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
    text = prj.read_text(encoding="utf-8", errors="replace").strip()
    try:
        return pyproj.CRS.from_wkt(text)
    except pyproj.exceptions.CRSError:
        try:
            return pyproj.CRS.from_user_input(text)
        except pyproj.exceptions.CRSError:
            pass
    shown = text if len(text) <= 80 else text[:77] + "..."
    raise GISError(
        f"{prj}: unknown projection {shown!r}; replace the .prj with the WKT of the "
        "data's CRS (for example from https://epsg.io, 'ESRI WKT'), or delete it if the "
        "coordinates are lon/lat WGS84"
    )


def to_lonlat(xy: np.ndarray, crs: pyproj.CRS | None) -> np.ndarray:
    """Convert an (n, 2) array of coordinates in ``crs`` to lon/lat WGS84.

    Parameters
    ----------
    xy : numpy.ndarray
        Coordinates (n, 2) in ``crs``, x (easting or lon) first.
    crs : pyproj.CRS or None
        Their CRS; None means they already are lon/lat WGS84.

    Returns
    -------
    numpy.ndarray
        (n, 2) float64 lon/lat.
    """
    xy = np.asarray(xy, dtype=np.float64)
    if crs is None or crs == WGS84:
        return xy
    lon, lat = transformer(crs, WGS84).transform(xy[:, 0], xy[:, 1])
    return np.column_stack([lon, lat])


def from_lonlat(
    lon: np.ndarray, lat: np.ndarray, crs: pyproj.CRS | None
) -> tuple[np.ndarray, np.ndarray]:
    """Convert lon/lat WGS84 to coordinates in ``crs`` (the inverse of :func:`to_lonlat`).

    Parameters
    ----------
    lon, lat : numpy.ndarray
        Degrees.
    crs : pyproj.CRS or None
        The target CRS; None means lon/lat WGS84 (no change).

    Returns
    -------
    x, y : numpy.ndarray
        Coordinates in ``crs``, of the input's shape.
    """
    if crs is None or crs == WGS84:
        return np.asarray(lon), np.asarray(lat)
    x, y = transformer(WGS84, crs).transform(lon, lat)
    return np.asarray(x), np.asarray(y)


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

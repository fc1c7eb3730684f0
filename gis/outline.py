"""Lake outlines in lon/lat: the ``Outline`` type and ``read_outline``."""

from __future__ import annotations

from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ._crs import check_lonlat
from ._errors import GISError

__all__ = ["Outline", "Polygon", "check_outline", "read_outline", "ring_area", "points_in_ring"]


class Polygon(NamedTuple):
    """One polygon of an outline: an exterior shore and its island holes.

    Attributes
    ----------
    exterior : numpy.ndarray
        (n, 2) float64 lon/lat, counter-clockwise, not closed (the last vertex is not a
        repeat of the first).
    holes : tuple of numpy.ndarray
        Islands, each (m, 2) lon/lat, clockwise, not closed.
    """

    exterior: np.ndarray
    holes: tuple[np.ndarray, ...]


def ring_area(ring: np.ndarray) -> float:
    """Signed planar area of a ring by the shoelace formula (positive counter-clockwise).

    Parameters
    ----------
    ring : numpy.ndarray
        (n, 2) vertices, closed or not.

    Returns
    -------
    float
        The signed area in the square of the ring's units.
    """
    x = ring[:, 0] - ring[:, 0].mean()
    y = ring[:, 1] - ring[:, 1].mean()
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def points_in_ring(x: np.ndarray, y: np.ndarray, ring: np.ndarray) -> np.ndarray:
    """Even-odd point-in-polygon test of points against one ring.

    Parameters
    ----------
    x, y : numpy.ndarray
        Point coordinates (same shape).
    ring : numpy.ndarray
        (n, 2) vertices, closed or not.

    Returns
    -------
    numpy.ndarray
        Bool array of the points' shape, True inside.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    px, py = x.ravel(), y.ravel()
    inside = np.zeros(px.shape, dtype=bool)
    x0, y0 = ring[:, 0], ring[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    for k in range(0, len(x0), 4096):
        a, b = x0[k : k + 4096, None], y0[k : k + 4096, None]
        c, d = x1[k : k + 4096, None], y1[k : k + 4096, None]
        crosses = (b <= py) != (d <= py)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = a + (py - b) * (c - a) / (d - b)
        inside ^= np.logical_xor.reduce(crosses & (px < xc), axis=0)
    return inside.reshape(x.shape)


def _clean_ring(ring: np.ndarray, where: str) -> np.ndarray:
    ring = np.asarray(ring, dtype=np.float64)
    if ring.ndim != 2 or ring.shape[1] < 2:
        raise GISError(f"{where}: a ring must be a list of [lon, lat] positions")
    ring = np.array(ring[:, :2], dtype=np.float64)
    if len(ring) > 1 and np.array_equal(ring[0], ring[-1]):
        ring = ring[:-1]
    # drop consecutive duplicates
    if len(ring) > 1:
        keep = np.any(ring != np.roll(ring, 1, axis=0), axis=1)
        ring = ring[keep]
    return np.ascontiguousarray(ring)


@dataclass(frozen=True, eq=False)
class Outline:
    """A lake outline in lon/lat WGS84: exterior shores with island holes.

    Build one with :func:`read_outline`, :func:`gis.lake_at` or directly from rings.

    Parameters
    ----------
    polygons : sequence of Polygon or of (exterior, holes) pairs
        Each exterior an (n, 2) lon/lat array, each hole likewise. Rings may be closed or
        not and in either orientation: they are stored open, exteriors counter-clockwise,
        holes clockwise, as read-only float64 copies. Rings with fewer than 3 distinct
        vertices or no area are dropped.
    source : str
        Where the outline came from (a file path, or a description).
    name : str
        A readable name, empty when unknown.

    Raises
    ------
    GISError
        When a coordinate is not lon/lat, or when no polygon with an area is left.
    """

    polygons: tuple[Polygon, ...]
    source: str = ""
    name: str = ""

    def __post_init__(self) -> None:
        where = self.source or "outline"
        polygons = []
        for item in self.polygons:
            exterior, holes = item
            exterior = _clean_ring(exterior, where)
            if len(exterior) < 3 or ring_area(exterior) == 0.0:
                continue
            check_lonlat(exterior, where)
            if ring_area(exterior) < 0:
                exterior = exterior[::-1].copy()
            kept = []
            for hole in holes:
                hole = _clean_ring(hole, where)
                if len(hole) < 3 or ring_area(hole) == 0.0:
                    continue
                check_lonlat(hole, where)
                kept.append(hole[::-1].copy() if ring_area(hole) > 0 else hole)
            for ring in (exterior, *kept):
                ring.setflags(write=False)  # shared (lake_at caches): keep them intact
            polygons.append(Polygon(exterior, tuple(kept)))
        if not polygons:
            raise GISError(
                f"{where}: the geometry has no area (no ring with 3 or more distinct "
                "vertices enclosing an area); give a Polygon or MultiPolygon of the lake"
            )
        object.__setattr__(self, "polygons", tuple(polygons))
        object.__setattr__(self, "source", str(self.source))

    @classmethod
    def from_rings(
        cls,
        exterior: np.ndarray,
        holes: tuple[np.ndarray, ...] | list[np.ndarray] = (),
        *,
        source: str = "",
        name: str = "",
    ) -> Outline:
        """Build a one-polygon outline from an exterior ring and its island rings.

        Parameters
        ----------
        exterior : array_like
            (n, 2) lon/lat of the shore.
        holes : sequence of array_like
            (m, 2) lon/lat of each island.
        source, name : str
            As for :class:`Outline`.

        Returns
        -------
        Outline
            The outline.
        """
        return cls(((exterior, tuple(holes)),), source=source, name=name)

    @property
    def exteriors(self) -> list[np.ndarray]:
        """The exterior rings (shores), each (n, 2) lon/lat, counter-clockwise."""
        return [p.exterior for p in self.polygons]

    @property
    def holes(self) -> list[np.ndarray]:
        """All hole rings (islands), each (n, 2) lon/lat, clockwise."""
        return [h for p in self.polygons for h in p.holes]

    @property
    def rings(self) -> list[np.ndarray]:
        """Every ring, exteriors and holes, in polygon order."""
        return [r for p in self.polygons for r in (p.exterior, *p.holes)]

    @property
    def n_vertices(self) -> int:
        """The number of vertices in all rings."""
        return sum(len(r) for r in self.rings)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(lon_min, lat_min, lon_max, lat_max)`` of the exteriors, in degrees."""
        pts = np.concatenate(self.exteriors)
        lon_min, lat_min = pts.min(axis=0)
        lon_max, lat_max = pts.max(axis=0)
        return float(lon_min), float(lat_min), float(lon_max), float(lat_max)

    def __repr__(self) -> str:
        name = f"{self.name!r}, " if self.name else ""
        return (
            f"Outline({name}{len(self.polygons)} polygon(s), {len(self.holes)} island(s), "
            f"{self.n_vertices} vertices, source={self.source!r})"
        )


def check_outline(outline: object, where: str) -> Outline:
    """Return ``outline`` when it is an :class:`Outline`, else raise saying how to get one.

    Parameters
    ----------
    outline : object
        What the caller was given.
    where : str
        The caller, for the message.

    Returns
    -------
    Outline
        ``outline`` itself.

    Raises
    ------
    GISError
        When ``outline`` is not an :class:`Outline` (a path, most likely).
    """
    if isinstance(outline, Outline):
        return outline
    if isinstance(outline, (str, PathLike)):
        raise GISError(
            f"{where}: got the path {str(outline)!r}, not an outline; read it first with "
            "gis.read_outline(path)"
        )
    raise GISError(
        f"{where}: {type(outline).__name__} is not a gis.Outline; make one with "
        "gis.read_outline(path), gis.lake_at(lon, lat) or gis.Outline.from_rings(...)"
    )


def read_outline(path: str | PathLike[str], *, crs: object = None) -> Outline:
    """Read a lake outline from GeoJSON or an ESRI Shapefile.

    GeoJSON may hold a Polygon, a MultiPolygon, a Feature or a FeatureCollection (all
    polygonal features are taken together); rings may be in either orientation, and holes
    are islands. Coordinates are lon/lat WGS84, unless the file has a legacy ``"crs"``
    member or ``crs`` is given. A shapefile (``.shp``) is read with pyshp; its coordinates
    are converted to lon/lat with pyproj from the CRS its ``.prj`` names (no ``.prj``:
    lon/lat).

    Parameters
    ----------
    path : str or os.PathLike
        A ``.geojson`` / ``.json`` file or a ``.shp`` file.
    crs : int, str or pyproj.CRS, optional
        The CRS of the coordinates, overriding the file's own.

    Returns
    -------
    Outline
        The outline in lon/lat, with ``source`` set to ``path``.

    Raises
    ------
    GISError
        When the file is missing, is not valid JSON / a readable shapefile, has no polygon
        with an area, has coordinates that are not lon/lat, or names an unknown CRS.
    """
    path = Path(path)
    if not path.is_file():
        raise GISError(
            f"{path}: outline file not found; give the path of a .geojson or .shp file "
            "(or use gis.lake_at(lon, lat) for a built-in lake)"
        )
    suffix = path.suffix.lower()
    if suffix == ".shp":
        from ._shapefile import read_shapefile

        polygons, name = read_shapefile(path, crs)
    elif suffix in (".geojson", ".json"):
        from ._geojson import read_geojson

        polygons, name = read_geojson(path, crs)
    else:
        raise GISError(
            f"{path}: unknown outline format {suffix!r}; give a GeoJSON (.geojson, .json) "
            "or an ESRI Shapefile (.shp)"
        )
    return Outline(tuple(polygons), source=str(path), name=name)

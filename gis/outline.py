"""Lake outlines in lon/lat: the ``Outline`` type and ``read_outline``."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from os import PathLike
from typing import NamedTuple

import numpy as np
import shapely

from ._checks import check_path
from ._crs import check_lonlat
from ._errors import GISError

__all__ = [
    "MAX_LON_SPAN",
    "Outline",
    "Polygon",
    "check_outline",
    "lon_window",
    "points_in_ring",
    "read_outline",
    "ring_area",
    "unwrap_lon",
]

#: The widest span of longitude (degrees) an outline may have: one lake on one grid about
#: its centre. Wider, and the far side would lie closer to the antipode than to the lake.
MAX_LON_SPAN = 180.0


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


def lon_window(rings: list[np.ndarray]) -> tuple[float, float]:
    """Find the shortest arc of longitude that holds every ring.

    A ring's edges are straight in lon/lat (RFC 7946), so a ring covers the longitudes
    from its least to its greatest; rings on both sides of the antimeridian (a polygon
    split at 180 degrees, as RFC 7946 section 3.1.9 asks) make one arc across it.

    Parameters
    ----------
    rings : list of numpy.ndarray
        (n, 2) lon/lat, longitudes -180..180.

    Returns
    -------
    west : float
        The arc's west end, in [-180, 180]; an arc across the antimeridian has
        ``west + width > 180``.
    width : float
        Its width in degrees (0..360).
    """
    spans = sorted((float(r[:, 0].min()), float(r[:, 0].max())) for r in rings)
    merged = [list(spans[0])]
    for lo, hi in spans[1:]:
        if lo <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    # the widest gap between the merged spans (the one across 180 degrees first) is left out
    wrap = merged[0][0] + 360.0 - merged[-1][1]
    gaps = [merged[k + 1][0] - merged[k][1] for k in range(len(merged) - 1)]
    if not gaps or wrap >= max(gaps):
        return merged[0][0], merged[-1][1] - merged[0][0]
    k = int(np.argmax(gaps))
    return merged[k + 1][0], 360.0 - gaps[k]


def unwrap_lon(ring: np.ndarray, west: float) -> np.ndarray:
    """Return ``ring`` with its longitudes in the arc that starts at ``west``.

    Parameters
    ----------
    ring : numpy.ndarray
        (n, 2) lon/lat, longitudes -180..180.
    west : float
        The west end of the outline's arc (from :func:`lon_window`).

    Returns
    -------
    numpy.ndarray
        A copy: shifted by 360 degrees east when the ring lies west of ``west`` (on the
        far side of the antimeridian), else unchanged.
    """
    out = np.array(ring, dtype=np.float64)
    if out[:, 0].min() < west:
        out[:, 0] += 360.0
    return out


def _clean_ring(ring: object, where: str) -> np.ndarray:
    try:
        ring = np.asarray(ring, dtype=np.float64)
    except (TypeError, ValueError):
        ring = np.zeros(0)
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
        vertices or no area hold no water and are dropped (a polygon with them), with a
        note.
    source : str
        Where the outline came from (a file path, or a description).
    name : str
        A readable name, empty when unknown.

    Attributes
    ----------
    notes : tuple of str
        One line for each repair made (see below); empty when none was needed.

    Raises
    ------
    GISError
        When a coordinate is not lon/lat, no polygon with an area is left, the outline
        spans more than :data:`MAX_LON_SPAN` degrees of longitude, or the geometry is not
        valid in a way that a repair would change the water: a ring that crosses itself,
        an island (hole) that crosses, covers or lies outside its shore or another
        island, or polygons whose water overlaps.

    Notes
    -----
    The geometry is checked with shapely (``is_valid``, OGC simple features) on the
    lon/lat plane, longitudes unwrapped across the antimeridian (a lake across 180 degrees
    is one outline, rings in -180..180 as read). An invalid polygon is repaired only
    when the repair leaves the water where the rings say it is: shapely's
    ``make_valid(method="structure")`` (the union of the shores minus the islands) must
    have the area of the shore minus the islands. That repairs zero-width spikes, rings
    touching themselves, and islands touching the shore along an edge; a ring crossing
    itself or an island out of place changes the area, is ambiguous, and is refused
    with the place where it happens.
    """

    polygons: tuple[Polygon, ...]
    source: str = ""
    name: str = ""
    notes: tuple[str, ...] = field(default=(), compare=False)
    _west: float = field(default=-180.0, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        where = self.source or "outline"
        polygons, dropped = _clean_polygons(self.polygons, where)
        if not polygons:
            raise GISError(
                f"{where}: the geometry has no area (no ring with 3 or more distinct "
                "vertices enclosing an area); give a Polygon or MultiPolygon of the lake"
            )
        west, width = lon_window([p.exterior for p in polygons])
        if width > MAX_LON_SPAN:
            raise GISError(
                f"{where}: the outline spans {width:.1f} degrees of longitude (from "
                f"{_lon(west):.4f} east to {_lon(west + width):.4f}), more than the "
                f"{MAX_LON_SPAN:g} one lake can span; check the longitudes (degrees east, "
                "longitude first, the sign of those west of Greenwich); a lake across "
                "the antimeridian is given as polygons split at 180 (RFC 7946, 3.1.9)"
            )
        polygons, notes = _valid_polygons(polygons, west, where)
        if dropped:
            notes.insert(
                0,
                f"{where}: left out {dropped} ring(s) with fewer than 3 distinct vertices or "
                "no area (they hold no water)",
            )
        for ring in (r for p in polygons for r in (p.exterior, *p.holes)):
            ring.setflags(write=False)  # shared (lake_at caches): keep them intact
        object.__setattr__(self, "polygons", tuple(polygons))
        object.__setattr__(self, "source", str(self.source))
        object.__setattr__(self, "notes", (*tuple(self.notes), *notes))
        object.__setattr__(self, "_west", west)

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
        """``(lon_min, lat_min, lon_max, lat_max)`` of the exteriors, in degrees.

        Across the antimeridian ``lon_max`` is above 180 (``lon_min < lon_max`` always).
        """
        pts = np.concatenate([unwrap_lon(r, self._west) for r in self.exteriors])
        lon_min, lat_min = pts.min(axis=0)
        lon_max, lat_max = pts.max(axis=0)
        return float(lon_min), float(lat_min), float(lon_max), float(lat_max)

    def __repr__(self) -> str:
        name = f"{self.name!r}, " if self.name else ""
        return (
            f"Outline({name}{len(self.polygons)} polygon(s), {len(self.holes)} island(s), "
            f"{self.n_vertices} vertices, source={self.source!r})"
        )


def _lon(lon: float) -> float:
    """Return a longitude in -180..180."""
    return float(lon - 360.0) if lon > 180.0 else float(lon)


def _clean_polygons(items: object, where: str) -> tuple[list[Polygon], int]:
    """Clean and orient the rings of (exterior, holes) pairs; count the rings left out."""
    try:
        items = list(items)  # type: ignore[call-overload]
    except TypeError:
        items = None
    if items is None or isinstance(items, (str, bytes)):
        raise GISError(f"{where}: polygons must be a sequence of (exterior, holes) pairs")
    polygons, dropped = [], 0
    for item in items:
        try:
            exterior, holes = item
            holes = list(holes)
        except (TypeError, ValueError):
            raise GISError(
                f"{where}: each polygon must be an (exterior, holes) pair of rings, not "
                f"{type(item).__name__}"
            ) from None
        exterior = _clean_ring(exterior, where)
        if len(exterior) < 3 or ring_area(exterior) == 0.0:
            dropped += 1 + len(holes)
            continue
        check_lonlat(exterior, where)
        if ring_area(exterior) < 0:
            exterior = exterior[::-1].copy()
        kept = []
        for hole in holes:
            hole = _clean_ring(hole, where)
            if len(hole) < 3 or ring_area(hole) == 0.0:
                dropped += 1
                continue
            check_lonlat(hole, where)
            kept.append(hole[::-1].copy() if ring_area(hole) > 0 else hole)
        polygons.append(Polygon(exterior, tuple(kept)))
    return polygons, dropped


#: shapely's reasons, in words a user can act on.
_REASONS = {
    "Self-intersection": "a ring (the shore or an island) crosses itself or another ring",
    "Ring Self-intersection": "a ring crosses itself",
    "Hole lies outside shell": "an island (hole) lies outside the lake's shore",
    "Holes are nested": "an island (hole) lies inside another island",
    "Interior is disconnected": "the islands cut the lake's water apart",
}


def _place(reason: str) -> tuple[str, str]:
    """Split shapely's ``is_valid_reason`` into words and ``near lon X, lat Y``."""
    m = re.match(r"^(.*?)\s*\[\s*(\S+)\s+(\S+)\s*\]\s*$", reason)
    if not m:
        return reason, ""
    words = _REASONS.get(m.group(1), m.group(1))
    try:
        return words, f" near lon {_lon(float(m.group(2))):.6f}, lat {float(m.group(3)):.6f}"
    except ValueError:
        return words, ""


def _valid_polygons(
    polygons: list[Polygon], west: float, where: str
) -> tuple[list[Polygon], list[str]]:
    """Check the polygons with shapely; repair what a repair leaves unchanged, else raise."""
    fix = "fix the outline in a GIS (QGIS: Vector > Geometry Tools > Check Validity)"
    out: list[Polygon] = []
    shapes: list[shapely.Polygon] = []
    owner: list[int] = []
    notes: list[str] = []
    for k, polygon in enumerate(polygons, start=1):
        label = f"polygon {k}" if len(polygons) > 1 else "the polygon"
        shell = unwrap_lon(polygon.exterior, west)
        holes = [unwrap_lon(h, west) for h in polygon.holes]
        shell_area = abs(ring_area(shell))
        for h, hole in enumerate(holes, start=1):
            if abs(ring_area(hole)) >= shell_area:
                raise GISError(
                    f"{where}: island (hole) {h} of {label} is as large as its shore or "
                    "larger, so the lake would be inside out; the rings may be swapped or "
                    f"the hole is the lake itself: {fix}"
                )
        shape = shapely.Polygon(shell, holes)
        if shape.is_valid:
            out.append(polygon)
            shapes.append(shape)
            owner.append(k)
            continue
        words, near = _place(shapely.is_valid_reason(shape))
        water = shell_area - sum(abs(ring_area(h)) for h in holes)
        fixed = shapely.make_valid(shape, method="structure", keep_collapsed=False)
        parts = [g for g in shapely.get_parts(fixed) if isinstance(g, shapely.Polygon)]
        if not parts or abs(sum(g.area for g in parts) - water) > 1e-9 * shell_area:
            raise GISError(f"{where}: {label} is not valid: {words}{near}; {fix}")
        notes.append(
            f"{where}: repaired {label} ({words}{near}): the repair keeps its water as the "
            "rings draw it"
        )
        for g in parts:
            ring = np.asarray(g.exterior.coords)[:-1, :2]
            rings = [np.asarray(i.coords)[:-1, :2] for i in g.interiors]
            out.append(_wrapped(Polygon(ring, tuple(rings))))
            shapes.append(g)
            owner.append(k)
    if len(shapes) > 1:
        _check_overlaps(shapes, owner, where)
    return out, notes


def _wrapped(polygon: Polygon) -> Polygon:
    """Return a polygon from shapely (unwrapped lon) as the Outline stores one."""
    rings = []
    for k, ring in enumerate((polygon.exterior, *polygon.holes)):
        ring = np.array(ring, dtype=np.float64)
        ring[:, 0] = np.where(ring[:, 0] > 180.0, ring[:, 0] - 360.0, ring[:, 0])
        if (ring_area(ring) > 0) != (k == 0):
            ring = ring[::-1].copy()
        rings.append(np.ascontiguousarray(ring))
    return Polygon(rings[0], tuple(rings[1:]))


def _check_overlaps(shapes: list[shapely.Polygon], owner: list[int], where: str) -> None:
    """Raise when the water of two polygons overlaps (touching along an edge is fine)."""
    tree = shapely.STRtree(shapes)
    left, right = tree.query(shapes, predicate="intersects")
    for a, b in zip(left.tolist(), right.tolist(), strict=True):
        if a >= b or owner[a] == owner[b]:
            continue
        common = shapely.intersection(shapes[a], shapes[b])
        if common.area > 1e-9 * min(shapes[a].area, shapes[b].area):
            x, y = common.representative_point().coords[0]
            raise GISError(
                f"{where}: polygons {owner[a]} and {owner[b]} overlap near lon "
                f"{_lon(x):.6f}, lat {y:.6f}, so their common water would count as land; "
                "merge them (QGIS: Vector > Geoprocessing Tools > Dissolve), or give an "
                "island as a hole of its lake's polygon"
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
    lon/lat). A ``.zip`` holding one shapefile (as agencies publish them) is read the same.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.geojson`` / ``.json`` file, a ``.shp`` file or a ``.zip`` holding one.
    crs : int, str or pyproj.CRS, optional
        The CRS of the coordinates, overriding the file's own.

    Returns
    -------
    Outline
        The outline in lon/lat, with ``source`` set to ``path``.

    Raises
    ------
    GISError
        When ``path`` is not a path, the file is missing, is not valid JSON / a readable
        shapefile, has no polygon with an area, has coordinates that are not lon/lat,
        names an unknown CRS, or its geometry is not valid (see :class:`Outline`).
    """
    path = check_path(path, "an outline (.geojson or .shp)", "read_outline: path")
    if not path.is_file():
        raise GISError(
            f"{path}: outline file not found; give the path of a .geojson or .shp file "
            "(or use gis.lake_at(lon, lat) for a built-in lake)"
        )
    suffix = path.suffix.lower()
    if suffix == ".shp":
        from ._shapefile import read_shapefile

        polygons, name = read_shapefile(path, crs)
    elif suffix == ".zip":
        from ._shapefile import read_zipped_shapefile

        polygons, name = read_zipped_shapefile(path, crs)
    elif suffix in (".geojson", ".json"):
        from ._geojson import read_geojson

        polygons, name = read_geojson(path, crs)
    else:
        raise GISError(
            f"{path}: unknown outline format {suffix!r}; give a GeoJSON (.geojson, .json) "
            "or an ESRI Shapefile (.shp, or a .zip holding one)"
        )
    return Outline(tuple(polygons), source=str(path), name=name)

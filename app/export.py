"""Result files: area over time (CSV), the covered region (GeoJSON), phi (VTK + .pvd).

The functions work on plain arrays. Writers go through a temporary name and a rename, so a
failed write never leaves a half-written file.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from datetime import datetime
from pathlib import Path
from xml.sax.saxutils import quoteattr

import contourpy
import numpy as np
import pyvista as pv

from app._atomic import atomic_path, write_text

__all__ = [
    "AREA_HEADER",
    "area_csv",
    "covered_polygons",
    "front_feature",
    "pvd_text",
    "ring_area",
    "write_area_csv",
    "write_geojson",
    "write_image",
    "write_pvd",
]

#: Columns of area.csv.
AREA_HEADER = ("time_s", "area_m2", "area_km2", "percent_of_lake")

Ring = np.ndarray  # (n, 2), closed: first point == last point
Polygon = list[Ring]  # exterior first, then holes


def area_csv(times: Sequence[float], areas: Sequence[float], lake_area_m2: float) -> str:
    """Return the text of area.csv.

    Parameters
    ----------
    times : sequence of float
        Output times in seconds.
    areas : sequence of float
        Covered area (phi <= 0) in m^2 at each time.
    lake_area_m2 : float
        Water area of the lake, for the percentage.

    Returns
    -------
    str
        A header line ``time_s,area_m2,area_km2,percent_of_lake`` and one row per time.
    """
    lines = [",".join(AREA_HEADER)]
    for t, a in zip(times, areas, strict=True):
        pct = 100.0 * a / lake_area_m2 if lake_area_m2 > 0 else float("nan")
        lines.append(f"{t:.6g},{a:.6f},{a / 1e6:.6f},{pct:.6f}")
    return "\n".join(lines) + "\n"


def write_area_csv(path: str | Path, times, areas, lake_area_m2: float) -> None:
    """Write area.csv through a temporary name.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    times, areas, lake_area_m2
        As for :func:`area_csv`.
    """
    write_text(path, area_csv(times, areas, lake_area_m2))


def ring_area(ring: np.ndarray) -> float:
    """Return the signed (shoelace) area of a closed ring.

    Parameters
    ----------
    ring : numpy.ndarray
        (n, 2) points, the first repeated as the last.

    Returns
    -------
    float
        Positive when the ring runs anticlockwise, negative when clockwise.
    """
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))


def _clean(ring: np.ndarray) -> np.ndarray:
    keep = np.ones(len(ring), bool)
    keep[1:] = np.any(np.diff(ring, axis=0) != 0, axis=1)
    ring = ring[keep]
    if len(ring) and np.any(ring[0] != ring[-1]):
        ring = np.vstack([ring, ring[:1]])
    return ring


def covered_polygons(phi: np.ndarray, solid: np.ndarray | None, spacing, origin) -> list[Polygon]:
    """Return the region phi <= 0 as polygons with holes, in the grid's metres.

    The boundary is the phi = 0 contour (linear interpolation between grid points, marching
    squares with the nesting of outer rings and holes resolved by contourpy); land points
    count as uncovered (phi at least half a cell there) and the grid's edge closes rings
    that reach it.

    Parameters
    ----------
    phi : numpy.ndarray
        Level set (ny, nx), negative inside the patches.
    solid : numpy.ndarray or None
        Land mask (ny, nx); land is never covered.
    spacing : float or tuple of float
        Cell size (dx, dy) in metres.
    origin : tuple of float
        (x, y) of point [0, 0] in metres.

    Returns
    -------
    list of list of numpy.ndarray
        One entry per polygon: its exterior ring (anticlockwise), then its holes
        (clockwise), each a closed (n, 2) array of x, y.
    """
    phi = np.asarray(phi, dtype=float)
    dx, dy = np.broadcast_to(np.asarray(spacing, dtype=float), (2,))
    ny, nx = phi.shape
    x = origin[0] + dx * np.arange(nx)
    y = origin[1] + dy * np.arange(ny)
    z = phi
    if solid is not None:
        # Land takes at least half a cell and the mirror of its most covered water
        # neighbour, so that the contour never crosses the wall face half-way between
        # them. The solver's own phi already is so (the shore points of a patch that
        # covers the water up to the shore hold minus half a cell), whatever phi is given.
        water = np.where(solid, np.inf, phi)
        pad = np.pad(water, 1, constant_values=np.inf)
        nearest = np.minimum.reduce([pad[:-2, 1:-1], pad[2:, 1:-1], pad[1:-1, :-2],
                                     pad[1:-1, 2:]])
        floor = np.maximum(0.5 * min(dx, dy), -np.where(np.isfinite(nearest), nearest, 0.0))
        z = np.where(solid, np.maximum(phi, floor), phi)
    if not np.any(z <= 0):
        return []
    lower = float(np.min(z)) - 1.0
    gen = contourpy.contour_generator(x, y, z, fill_type="OuterOffset")
    points, offsets = gen.filled(lower, 0.0)
    polygons: list[Polygon] = []
    for pts, offs in zip(points, offsets, strict=True):
        rings = [_clean(pts[a:b]) for a, b in zip(offs[:-1], offs[1:], strict=True)]
        rings = [r for r in rings if len(r) >= 4]
        if not rings or ring_area(rings[0]) == 0:
            continue
        exterior = rings[0] if ring_area(rings[0]) > 0 else rings[0][::-1]
        holes = [r if ring_area(r) < 0 else r[::-1] for r in rings[1:] if ring_area(r) != 0]
        polygons.append([exterior, *holes])
    return polygons


def _lonlat_ring(ring: np.ndarray, inverse: Callable, exterior: bool, digits: int) -> list:
    lon, lat = inverse(ring[:, 0], ring[:, 1])
    ll = np.column_stack([np.asarray(lon, float), np.asarray(lat, float)])
    ll[-1] = ll[0]
    # right-hand rule (RFC 7946): exteriors anticlockwise, holes clockwise, in lon/lat
    if (ring_area(ll) > 0) != exterior:
        ll = ll[::-1]
    return np.round(ll, digits).tolist()


def front_feature(
    polygons: list[Polygon],
    inverse: Callable,
    time_s: float,
    *,
    when: datetime | None = None,
    properties: dict | None = None,
    digits: int = 7,
) -> dict:
    """Return a GeoJSON Feature of the covered region at one time.

    Parameters
    ----------
    polygons : list
        As from :func:`covered_polygons`, in metres.
    inverse : callable
        ``inverse(x, y) -> (lon, lat)`` on arrays (``gis.Projection.inverse``).
    time_s : float
        Time of the output in seconds.
    when : datetime, optional
        Simulated clock at that time, stored as the ISO 8601 property ``time``.
    properties : dict, optional
        More properties (area, ...).
    digits : int, optional
        Decimal places of the coordinates (7 is about 1 cm).

    Returns
    -------
    dict
        A Feature whose geometry is a Polygon (one part) or MultiPolygon (none or several),
        lon/lat, exteriors anticlockwise and holes clockwise.
    """
    parts = [
        [_lonlat_ring(r, inverse, k == 0, digits) for k, r in enumerate(polygon)]
        for polygon in polygons
    ]
    if len(parts) == 1:
        geometry = {"type": "Polygon", "coordinates": parts[0]}
    else:
        geometry = {"type": "MultiPolygon", "coordinates": parts}
    props = {"time_s": float(time_s)}
    if when is not None:
        props["time"] = when.isoformat()
    props.update(properties or {})
    return {"type": "Feature", "properties": props, "geometry": geometry}


def write_geojson(path: str | Path, features: list[dict], **members) -> None:
    """Write a GeoJSON FeatureCollection through a temporary name.

    Parameters
    ----------
    path : str or pathlib.Path
        The file (``.geojson``).
    features : list of dict
        Features, as from :func:`front_feature`.
    **members
        More top-level members (for example ``name``).
    """
    collection = {"type": "FeatureCollection", **members, "features": features}
    write_text(path, json.dumps(collection, separators=(",", ":")) + "\n")


def write_image(path: str | Path, grid: pv.ImageData) -> None:
    """Write a pyvista.ImageData as VTK XML through a temporary name.

    Parameters
    ----------
    path : str or pathlib.Path
        The file (``.vti``).
    grid : pyvista.ImageData
        What to write, with its point and field data.
    """
    with atomic_path(path) as tmp:
        grid.save(tmp)


def pvd_text(entries: Sequence[tuple[float, str]]) -> str:
    """Return the text of a ParaView collection (.pvd).

    Parameters
    ----------
    entries : sequence of (float, str)
        ``(time_s, file)`` pairs, the file relative to the .pvd.

    Returns
    -------
    str
        The XML, one ``DataSet`` per entry with its ``timestep``.
    """
    lines = [
        '<?xml version="1.0"?>',
        '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
        "  <Collection>",
    ]
    for t, name in entries:
        lines.append(f'    <DataSet timestep="{t:.9g}" group="" part="0" file={quoteattr(name)}/>')
    lines += ["  </Collection>", "</VTKFile>"]
    return "\n".join(lines) + "\n"


def write_pvd(path: str | Path, entries: Sequence[tuple[float, str]]) -> None:
    """Write a .pvd series through a temporary name.

    Parameters
    ----------
    path : str or pathlib.Path
        The file (``.pvd``).
    entries : sequence of (float, str)
        As for :func:`pvd_text`.
    """
    write_text(path, pvd_text(entries))

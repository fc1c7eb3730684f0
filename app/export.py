"""Result files: area over time (CSV), the covered region (GeoJSON), phi (VTK + .pvd).

The functions work on plain arrays. Writers go through a temporary name and a rename, so a
failed write never leaves a half-written file.
"""

from __future__ import annotations

import errno
import json
import logging
import os
from collections.abc import Callable, Sequence
from datetime import datetime, timedelta
from pathlib import Path
from xml.sax.saxutils import quoteattr

import contourpy
import numpy as np
import pyvista as pv
import shapely
from vtkmodules.vtkCommonMisc import vtkErrorCode
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter

from app._atomic import atomic_path, write_text

__all__ = [
    "AREA_HEADER",
    "MIN_RING_CELLS",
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
AREA_HEADER = ("time_s", "time", "area_m2", "area_km2", "percent_of_lake")

#: Rings of the covered region smaller than this fraction of a grid cell are left out:
#: specks below what the grid resolves (a point a hair under zero), which rounding the
#: coordinates to a centimetre would flatten or turn over.
MIN_RING_CELLS = 0.01

Ring = np.ndarray  # (n, 2), closed: first point == last point
Polygon = list[Ring]  # exterior first, then holes


def area_csv(
    times: Sequence[float], areas: Sequence[float], lake_area_m2: float, start: datetime
) -> str:
    """Return the text of area.csv.

    Parameters
    ----------
    times : sequence of float
        Output times in seconds.
    areas : sequence of float
        Covered area (phi <= 0) in m^2 at each time.
    lake_area_m2 : float
        Water area of the lake, for the percentage.
    start : datetime
        The clock at time 0.

    Returns
    -------
    str
        A header line ``time_s,time,area_m2,area_km2,percent_of_lake`` and one row per
        time; ``time`` is ISO 8601, with the start's UTC offset (none when the start has
        no zone).
    """
    lines = [",".join(AREA_HEADER)]
    for t, a in zip(times, areas, strict=True):
        pct = 100.0 * a / lake_area_m2 if lake_area_m2 > 0 else float("nan")
        when = (start + timedelta(seconds=float(t))).isoformat(timespec="seconds")
        lines.append(f"{t:.6g},{when},{a:.6f},{a / 1e6:.6f},{pct:.6f}")
    return "\n".join(lines) + "\n"


def write_area_csv(path: str | Path, times, areas, lake_area_m2: float, start: datetime) -> None:
    """Write area.csv through a temporary name.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    times, areas, lake_area_m2, start
        As for :func:`area_csv`.
    """
    write_text(path, area_csv(times, areas, lake_area_m2, start))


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
        (clockwise), each a closed (n, 2) array of x, y. Rings smaller than
        :data:`MIN_RING_CELLS` of a cell are left out (an exterior with its holes).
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
        nearest = np.minimum.reduce([pad[:-2, 1:-1], pad[2:, 1:-1], pad[1:-1, :-2], pad[1:-1, 2:]])
        floor = np.maximum(0.5 * min(dx, dy), -np.where(np.isfinite(nearest), nearest, 0.0))
        z = np.where(solid, np.maximum(phi, floor), phi)
    if not np.any(z <= 0):
        return []
    least = MIN_RING_CELLS * dx * dy
    lower = float(np.min(z)) - 1.0
    gen = contourpy.contour_generator(x, y, z, fill_type="OuterOffset")
    points, offsets = gen.filled(lower, 0.0)
    polygons: list[Polygon] = []
    for pts, offs in zip(points, offsets, strict=True):
        exterior, *holes = (_clean(pts[a:b]) for a, b in zip(offs[:-1], offs[1:], strict=True))
        if len(exterior) < 4 or abs(ring_area(exterior)) < least:
            continue  # a speck, and its holes with it
        exterior = exterior if ring_area(exterior) > 0 else exterior[::-1]
        holes = [r if ring_area(r) < 0 else r[::-1] for r in holes if abs(ring_area(r)) >= least]
        polygons.append([exterior, *holes])
    return polygons


def _lonlat_ring(ring: np.ndarray, exterior: bool, digits: int) -> list | None:
    """Round a closed lon/lat ring to ``digits``; None when rounding leaves it no area."""
    ll = _clean(np.round(ring, digits))
    if len(ll) < 4 or ring_area(ll) == 0:
        return None
    # right-hand rule (RFC 7946): exteriors anticlockwise, holes clockwise, as written
    return (ll if (ring_area(ll) > 0) == exterior else ll[::-1]).tolist()


def _lonlat_parts(polygon: Polygon, inverse: Callable, digits: int) -> list[list]:
    """Return the GeoJSON polygon(s) of one polygon in metres: split at 180 degrees."""
    rings = []
    for ring in polygon:
        lon, lat = inverse(ring[:, 0], ring[:, 1])
        ll = np.column_stack([np.asarray(lon, float), np.asarray(lat, float)])
        ll[-1] = ll[0]
        rings.append(ll)
    # longitudes continuous across 180 degrees (a front is far narrower than 180)
    ref = rings[0][0, 0]
    for ll in rings:
        ll[:, 0] += np.where(ll[:, 0] - ref > 180.0, -360.0, 0.0)
        ll[:, 0] += np.where(ll[:, 0] - ref < -180.0, 360.0, 0.0)
    pieces = [rings]
    if any(np.abs(ll[:, 0]).max() > 180.0 for ll in rings):
        pieces = _split_at_antimeridian(rings)
    parts = []
    for piece in pieces:
        exterior = _lonlat_ring(piece[0], True, digits)
        if exterior is not None:
            holes = (_lonlat_ring(r, False, digits) for r in piece[1:])
            parts.append([exterior, *(h for h in holes if h is not None)])
    return parts


def _split_at_antimeridian(rings: list[np.ndarray]) -> list[list[np.ndarray]]:
    """Cut a lon/lat polygon whose longitudes run past +-180 into pieces in -180..180.

    RFC 7946 section 3.1.9: a geometry across the antimeridian is split there, so that GIS
    tools do not draw it around the world.
    """
    shape = shapely.Polygon(rings[0], rings[1:])
    if not shape.is_valid:
        shape = shapely.make_valid(shape)
    pieces = []
    for shift in (-360.0, 0.0, 360.0):
        window = shapely.box(-180.0 + shift, -90.0, 180.0 + shift, 90.0)
        for part in shapely.get_parts(shapely.intersection(shape, window)):
            if not isinstance(part, shapely.Polygon) or part.area == 0:
                continue
            piece = [np.asarray(part.exterior.coords)[:, :2]]
            piece += [np.asarray(r.coords)[:, :2] for r in part.interiors]
            for ring in piece:
                ring[:, 0] -= shift
            pieces.append(piece)
    return pieces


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
        lon/lat, exteriors anticlockwise and holes clockwise after rounding (a ring that
        rounding leaves without area is left out); a polygon across the antimeridian is
        split there into parts with longitudes in -180..180 (RFC 7946, 3.1.9).
    """
    parts = [part for polygon in polygons for part in _lonlat_parts(polygon, inverse, digits)]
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
    """Write a pyvista.ImageData as VTK XML (binary, zlib) through a temporary name.

    VTK's writer reports a failure (a full disk, a folder that went away) only through its
    return value and its error text; both are checked here, and the text goes to the
    ``bloomfront`` logger (level INFO) rather than the terminal.

    Parameters
    ----------
    path : str or pathlib.Path
        The file (``.vti``).
    grid : pyvista.ImageData
        What to write, with its point and field data.

    Raises
    ------
    OSError
        Naming ``path``, when VTK could not write it; nothing is left at ``path``.
    """
    writer = vtkXMLImageDataWriter()
    writer.SetInputData(grid)
    writer.SetDataModeToBinary()
    writer.SetCompressorTypeToZLib()
    with atomic_path(path) as tmp:
        writer.SetFileName(str(tmp))
        with pv.vtk_verbosity("off"), pv.VtkErrorCatcher(send_to_logging=False) as caught:
            ok = writer.Write()
        for event in caught.events:
            logging.getLogger("bloomfront").info("VTK: %s", event)
        code = writer.GetErrorCode()
        if ok != 1 or code != 0 or not tmp.is_file() or tmp.stat().st_size == 0:
            raise _vtk_write_error(code, path)


def _vtk_write_error(code: int, path: str | Path) -> OSError:
    """Return the OSError for VTK's error code ``code`` (the system's errno below VTK's own)."""
    if 0 < code < vtkErrorCode.FirstVTKErrorCode:
        return OSError(code, os.strerror(code), str(path))
    number = {
        vtkErrorCode.OutOfDiskSpaceError: errno.ENOSPC,
        vtkErrorCode.FileNotFoundError: errno.ENOENT,
    }.get(code, errno.EIO)
    reason = os.strerror(number) if number != errno.EIO else "VTK could not write the file"
    return OSError(number, reason, str(path))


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

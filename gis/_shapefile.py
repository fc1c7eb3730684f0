"""ESRI Shapefile reader (pyshp), with the CRS of its ``.prj``; also inside a ``.zip``."""

from __future__ import annotations

import struct
import tempfile
import zipfile
from pathlib import Path, PurePosixPath

import numpy as np
import shapefile

from ._crs import crs_from_prj, parse_crs, to_lonlat
from ._errors import GISError
from .outline import Polygon, points_in_ring, ring_area

__all__ = ["read_shapefile", "read_zipped_shapefile"]

_POLYGON_TYPES = {shapefile.POLYGON, shapefile.POLYGONZ, shapefile.POLYGONM}


def _assemble(rings: list[np.ndarray]) -> list[Polygon]:
    """Group a shape's rings into polygons.

    Clockwise rings are exteriors (the shapefile rule); counter-clockwise rings are holes
    of the smallest exterior that contains them.
    """
    exteriors = [r for r in rings if ring_area(r) < 0]
    holes = [r for r in rings if ring_area(r) > 0]
    if not exteriors:  # orientation not as the spec says: take them all as exteriors
        return [Polygon(r, ()) for r in holes]
    areas = [abs(ring_area(r)) for r in exteriors]
    owned: list[list[np.ndarray]] = [[] for _ in exteriors]
    for hole in holes:
        owners = [
            k
            for k, ext in enumerate(exteriors)
            if points_in_ring(hole[:1, 0], hole[:1, 1], ext)[0]
        ]
        if owners:
            owned[min(owners, key=areas.__getitem__)].append(hole)
        else:
            exteriors.append(hole)
            areas.append(abs(ring_area(hole)))
            owned.append([])
    return [Polygon(e, tuple(h)) for e, h in zip(exteriors, owned, strict=True)]


def read_shapefile(path: Path, crs: object = None) -> tuple[list[Polygon], str]:
    """Read the polygons of a shapefile, converted to lon/lat.

    Parameters
    ----------
    path : pathlib.Path
        The ``.shp`` file (its ``.shx`` and ``.prj`` beside it).
    crs : int, str or pyproj.CRS, optional
        The CRS of the coordinates, overriding the ``.prj``.

    Returns
    -------
    polygons : list of Polygon
        Exteriors and holes in lon/lat.
    name : str
        The file's stem.

    Raises
    ------
    GISError
        When pyshp cannot read it, it holds no polygons, or its ``.prj`` is unknown.
    """
    if crs is not None:
        crs_obj = parse_crs(crs, str(path))
    else:
        prj = path.with_suffix(".prj")
        if not prj.is_file():
            prj = path.with_suffix(".PRJ")
        crs_obj = crs_from_prj(prj) if prj.is_file() else None
    try:
        with shapefile.Reader(str(path)) as reader:
            shapes = reader.shapes()
    except (shapefile.ShapefileException, OSError, ValueError, IndexError, struct.error) as exc:
        raise GISError(
            f"{path}: cannot read the shapefile ({exc}); check that its .shp and .shx are "
            "complete, or export the outline as GeoJSON"
        ) from None
    polygons: list[Polygon] = []
    for shape in shapes:
        if shape.shapeType not in _POLYGON_TYPES or not shape.points:
            continue
        points = np.asarray(shape.points, dtype=np.float64)[:, :2]
        starts = list(shape.parts) + [len(points)]
        rings = [points[a:b] for a, b in zip(starts[:-1], starts[1:], strict=True)]
        rings = [r for r in rings if len(r) >= 3 and ring_area(r) != 0.0]
        polygons.extend(_assemble(rings))
    polygons = [
        Polygon(
            to_lonlat(p.exterior, crs_obj, str(path)),
            tuple(to_lonlat(h, crs_obj, str(path)) for h in p.holes),
        )
        for p in polygons
    ]
    return polygons, path.stem


def read_zipped_shapefile(path: Path, crs: object = None) -> tuple[list[Polygon], str]:
    """Read the polygons of the one shapefile inside a ``.zip`` (with its .shx, .dbf, .prj).

    Parameters
    ----------
    path : pathlib.Path
        The ``.zip`` file.
    crs : int, str or pyproj.CRS, optional
        As for :func:`read_shapefile`.

    Returns
    -------
    polygons : list of Polygon
        Exteriors and holes in lon/lat.
    name : str
        The shapefile's stem.

    Raises
    ------
    GISError
        When the zip cannot be read, holds no shapefile or several, or the shapefile is bad.
    """
    try:
        with zipfile.ZipFile(path) as archive, tempfile.TemporaryDirectory() as folder:
            members = [m for m in archive.namelist() if not m.endswith("/")]
            shps = [m for m in members if m.lower().endswith(".shp")]
            if len(shps) != 1:
                held = "no shapefile (.shp)" if not shps else f"{len(shps)} shapefiles"
                raise GISError(
                    f"{path}: holds {held} ({', '.join(shps or members[:5]) or 'nothing'}); "
                    "give a .zip with one shapefile, or the .shp itself"
                )
            stem = str(PurePosixPath(shps[0]).with_suffix("")).lower()
            shp = Path(folder) / "shape.shp"
            for member in members:
                inner = PurePosixPath(member)
                if str(inner.with_suffix("")).lower() == stem:
                    (Path(folder) / f"shape{inner.suffix.lower()}").write_bytes(
                        archive.read(member)
                    )
            try:
                polygons, _ = read_shapefile(shp, crs)
            except GISError as exc:  # name the zip, not the temporary folder
                raise GISError(str(exc).replace(str(shp), f"{path}:{shps[0]}")) from None
    except (zipfile.BadZipFile, OSError) as exc:
        raise GISError(
            f"{path}: cannot read the zip file ({exc}); check that it is complete"
        ) from None
    return polygons, PurePosixPath(shps[0]).stem

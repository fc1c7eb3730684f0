"""GeoJSON reader: Polygon, MultiPolygon, Feature, FeatureCollection."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ._crs import parse_crs, to_lonlat
from ._errors import GISError
from .outline import Polygon

__all__ = ["read_geojson"]


def _list(value: object) -> list:
    return value if isinstance(value, list) else []


def _is_ring(a: np.ndarray) -> bool:
    return a.ndim == 2 and a.shape[1] >= 2


def _polygons_of(doc: object, out: list) -> None:
    """Collect the ring lists of every (Multi)Polygon in a GeoJSON object, in file order."""
    todo = [doc]  # a stack, not recursion: collections may nest as deep as JSON allows
    while todo:
        geom = todo.pop()
        if not isinstance(geom, dict):
            continue
        kind = geom.get("type")
        if kind == "FeatureCollection":
            todo.extend(reversed(_list(geom.get("features"))))
        elif kind == "Feature":
            todo.append(geom.get("geometry"))
        elif kind == "GeometryCollection":
            todo.extend(reversed(_list(geom.get("geometries"))))
        elif kind == "Polygon":
            out.append(geom.get("coordinates"))
        elif kind == "MultiPolygon":
            parts = geom.get("coordinates")
            out.extend(parts if isinstance(parts, list) else [parts])


def _name_of(doc: dict) -> str:
    features = _list(doc.get("features")) if doc.get("type") == "FeatureCollection" else [doc]
    for feature in features:
        props = feature.get("properties") if isinstance(feature, dict) else None
        if isinstance(props, dict):
            for key in ("name:en", "name", "NAME"):
                if isinstance(props.get(key), str) and props[key]:
                    return props[key]
    return ""


def read_geojson(path: Path, crs: object = None) -> tuple[list[Polygon], str]:
    """Read the polygons of a GeoJSON file, in lon/lat.

    Parameters
    ----------
    path : pathlib.Path
        The file.
    crs : int, str or pyproj.CRS, optional
        The CRS of its coordinates; default the legacy ``"crs"`` member, else lon/lat.

    Returns
    -------
    polygons : list of Polygon
        Each polygon's exterior and holes as (n, 2) lon/lat arrays (not yet oriented).
    name : str
        The first feature's ``name:en`` or ``name`` property, or "".

    Raises
    ------
    GISError
        On malformed JSON or coordinates, or an unknown CRS.
    """
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise GISError(f"{path}: cannot read the file ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise GISError(
            f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start}); save the GeoJSON "
            "as UTF-8 (RFC 7946)"
        ) from None
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise GISError(
            f"{path}: not valid JSON ({exc}); give a GeoJSON file (RFC 7946) of the lake"
        ) from None
    except RecursionError:
        raise GISError(
            f"{path}: the JSON nests too deep to read (arrays or objects thousands of "
            "levels deep); give a GeoJSON file (RFC 7946) of the lake"
        ) from None
    if not isinstance(doc, dict) or "type" not in doc:
        raise GISError(
            f"{path}: not a GeoJSON object (no 'type' member); give a Polygon, MultiPolygon, "
            "Feature or FeatureCollection"
        )
    legacy = doc.get("crs")
    if crs is None and isinstance(legacy, dict) and isinstance(legacy.get("properties"), dict):
        crs = legacy["properties"].get("name") or None
    crs_obj = parse_crs(crs, str(path)) if crs is not None else None
    raw: list = []
    _polygons_of(doc, raw)
    polygons = []
    for rings in raw:
        try:
            arrays = [np.asarray(r, dtype=np.float64) for r in rings]
        except (TypeError, ValueError):
            raise GISError(
                f"{path}: malformed polygon coordinates; each ring must be a list of "
                "[lon, lat] positions"
            ) from None
        # a ring that is not a list of positions has no area: leave it (and, for an
        # exterior, its polygon) out; Outline leaves out (and notes) rings of under 3
        # vertices
        if not arrays or not _is_ring(arrays[0]):
            continue
        rings_ll = [to_lonlat(a[:, :2], crs_obj, str(path)) for a in arrays if _is_ring(a)]
        polygons.append(Polygon(rings_ll[0], tuple(rings_ll[1:])))
    return polygons, _name_of(doc)

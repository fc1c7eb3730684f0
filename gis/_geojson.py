"""GeoJSON reader: Polygon, MultiPolygon, Feature, FeatureCollection."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ._crs import parse_crs, to_lonlat
from ._errors import GISError
from .outline import Polygon

__all__ = ["read_geojson"]


def _polygons_of(geom: object, where: str, out: list[list]) -> None:
    if not isinstance(geom, dict):
        return
    kind = geom.get("type")
    if kind == "FeatureCollection":
        for feature in geom.get("features") or []:
            _polygons_of(feature, where, out)
    elif kind == "Feature":
        _polygons_of(geom.get("geometry"), where, out)
    elif kind == "GeometryCollection":
        for part in geom.get("geometries") or []:
            _polygons_of(part, where, out)
    elif kind == "Polygon":
        out.append(geom.get("coordinates") or [])
    elif kind == "MultiPolygon":
        out.extend(geom.get("coordinates") or [])


def _name_of(doc: dict) -> str:
    features = doc.get("features") if doc.get("type") == "FeatureCollection" else [doc]
    for feature in features or []:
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
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise GISError(
            f"{path}: not valid JSON ({exc}); give a GeoJSON file (RFC 7946) of the lake"
        ) from None
    if not isinstance(doc, dict) or "type" not in doc:
        raise GISError(
            f"{path}: not a GeoJSON object (no 'type' member); give a Polygon, MultiPolygon, "
            "Feature or FeatureCollection"
        )
    if crs is None and isinstance(doc.get("crs"), dict):
        name = (doc["crs"].get("properties") or {}).get("name")
        if name:
            crs = name
    crs_obj = parse_crs(crs, str(path)) if crs is not None else None
    raw: list[list] = []
    _polygons_of(doc, str(path), raw)
    polygons = []
    for rings in raw:
        try:
            arrays = [np.asarray(r, dtype=np.float64) for r in rings]
        except (TypeError, ValueError):
            raise GISError(
                f"{path}: malformed polygon coordinates; each ring must be a list of "
                "[lon, lat] positions"
            ) from None
        arrays = [a for a in arrays if a.ndim == 2 and a.shape[1] >= 2 and len(a) >= 3]
        if not arrays:
            continue
        arrays = [to_lonlat(a[:, :2], crs_obj) for a in arrays]
        polygons.append(Polygon(arrays[0], tuple(arrays[1:])))
    return polygons, _name_of(doc)

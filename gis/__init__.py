"""gis: lake outlines -> projected polygons -> the boundary grid; the image path; terrain.

Data flows one way (gis -> solver -> app): this package imports neither solver nor app.
Everything is in lon/lat WGS84 on the way in and in local metres (an azimuthal equidistant
projection about the lake) on the way out; grids follow DESIGN.md (arrays (ny, nx), row 0
south, ``solid`` True on land).
"""

from __future__ import annotations

from ._dem import DEM, read_dem
from ._errors import GISError
from ._gshhg import lake_at
from .bloom import bloom_index, read_bloom_map
from .image import (
    GeoImage,
    read_image,
    sample_image,
    segment_water,
    voxelize_geoimage,
    voxelize_image,
)
from .outline import Outline, Polygon, read_outline
from .projection import Projection, geodesic_area
from .rasterize import rasterize
from .terrain import terrain

__all__ = [
    "DEM",
    "GISError",
    "GeoImage",
    "Outline",
    "Polygon",
    "Projection",
    "bloom_index",
    "geodesic_area",
    "lake_at",
    "rasterize",
    "read_bloom_map",
    "read_dem",
    "read_image",
    "read_outline",
    "sample_image",
    "segment_water",
    "terrain",
    "voxelize_geoimage",
    "voxelize_image",
]

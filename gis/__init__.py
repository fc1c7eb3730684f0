"""gis: lake outlines -> projected polygons -> the boundary grid; the image path; terrain.

Data flows one way (gis -> solver -> app): this package imports neither solver nor app.
Everything is in lon/lat WGS84 on the way in and in local metres (an azimuthal equidistant
projection about the lake) on the way out; grids follow DESIGN.md (arrays (ny, nx), row 0
south, ``solid`` True on land).

Outlines and the boundary grid::

    outline = gis.lake_at(120.2, 31.2)            # or gis.read_outline("lake.geojson")
    projection = gis.Projection.for_outline(outline)
    solid, spacing, origin = gis.rasterize(outline, projection, cells=1000)

The image path (paper section IV): ``gis.voxelize_image(image, cells)``, or for a
georeferenced image ``gis.voxelize_geoimage(gis.read_image(path, crs=...), projection,
solid.shape, spacing, origin)``. Observed blooms: ``gis.read_bloom_map(...)`` -> bool mask.
Terrain: ``gis.terrain(solid, spacing, origin, projection, dem=...)`` -> pyvista surface.
Rasters (GeoTIFF and what else GDAL reads, any CRS, rotated, masked) come through rasterio:
``gis.read_raster(path)``; DEMs, images and bloom maps use it.
Bad input raises :class:`gis.GISError` (a ``ValueError``) naming the file or value and the fix.
"""

from __future__ import annotations

from ._dem import DEM, read_dem
from ._errors import GISError
from ._gshhg import lake_at
from ._raster import RASTER_SUFFIXES, Raster, read_raster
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
    "RASTER_SUFFIXES",
    "Raster",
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
    "read_raster",
    "sample_image",
    "segment_water",
    "terrain",
    "voxelize_geoimage",
    "voxelize_image",
]

"""The simulation case that the command line assembles and the renderers consume."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import datetime

import numpy as np
import pyvista as pv
import shapely

import gis
import solver
from app.scenario import PointSpec, RenderSpec

__all__ = ["Case"]


@dataclass
class Case:
    """A ready-to-run simulation with everything needed to draw and export it.

    Attributes
    ----------
    name : str
        Short title shown in the viewer and in exports.
    simulation : solver.Simulation
        The level-set model, at time 0 until it is advanced.
    projection : gis.Projection
        Maps the grid's x/y metres to lon/lat.
    lake_area_m2 : float
        Water area of the boundary grid, for "% of the lake".
    output_times : numpy.ndarray
        Increasing times in seconds at which results are recorded; the first is 0 and the
        last is the duration.
    start : datetime
        Simulated clock at time 0 (shown in the viewer), in the lake's time zone where
        one is known (:func:`app.setup.local_start`).
    dated : bool
        Whether ``start`` is the scenario's (or its wind station's); False when the
        scenario gave none and ``start`` is :data:`app.scenario.DEFAULT_START`: frames then
        show the elapsed time only.
    terrain : pyvista.DataSet or None
        Land surface around the lake, in the grid's metres (z up, water level at z = 0).
    render : app.scenario.RenderSpec
        Drawing options.
    seed_map_cleaning : dict or None
        What cleaning the observed bloom map did, when the start came from one:
        ``min_patch_m``, ``work_spacing_m``, ``map_km2``, ``cleaned_km2``, ``removed_km2``
        and ``added_km2``.
    notes : tuple of str
        One-line notes on how the case was built, which the command line prints.
    points : tuple of app.scenario.PointSpec
        Watch points, reported in points.csv and marked in frames and the viewer.
    shore_segment : float
        Length of the shore segments of shore.csv, in metres.
    isochrone_every : float or None
        Seconds between isochrones (None: chosen from the duration).
    credits : tuple of str
        Credits of the data drawn (the lake outline's licence, the DEM), shown in frames.
    wind : callable or None
        ``wind(t) -> (speed m/s, direction from in degrees)`` for the wind arrow; None when
        the drift is no wind.
    shore : shapely.MultiPolygon or None
        The lake outline's water in the grid's metres (its rings projected, islands as
        holes), which frames draw as the shore; None when the lake came from an image.
    drift : tuple or callable
        The drift the simulation was built with (``(ux, uy)`` in m/s, or ``drift(t)``);
        the bloom's texture moves with it.
    basemap : tuple or None
        For a lake from a picture: the picture on the grid, ``(rgb, extent)``, RGB uint8
        (h, w, 3) with row 0 south and (x0, x1, y0, y1) its outer edges in the grid's metres
        (:func:`app.setup.picture_on_grid`), draped under the bloom; None otherwise.
    growth : float or numpy.ndarray
        The growth the simulation was built with (m/s; an array (ny, nx) for a raster),
        which ``render.growth_underlay`` draws.
    observed_density : numpy.ndarray or None
        The observed bloom density (ny, nx) in [0, 1] of a start from an index map, NaN
        where the map saw no bloom (:func:`app.render.density.observed_density`); the
        bloom's opacity follows it. None otherwise.
    """

    name: str
    simulation: solver.Simulation
    projection: gis.Projection
    lake_area_m2: float
    output_times: np.ndarray
    start: datetime
    terrain: pv.DataSet | None = None
    render: RenderSpec = field(default_factory=RenderSpec)
    seed_map_cleaning: dict[str, float] | None = None
    notes: tuple[str, ...] = ()
    points: tuple[PointSpec, ...] = ()
    shore_segment: float = 1000.0
    isochrone_every: float | None = None
    credits: tuple[str, ...] = ()
    wind: Callable[[float], tuple[float, float]] | None = None
    shore: shapely.MultiPolygon | None = None
    drift: object = (0.0, 0.0)
    dated: bool = True
    basemap: tuple[np.ndarray, tuple[float, float, float, float]] | None = None
    growth: float | np.ndarray = 0.0
    observed_density: np.ndarray | None = None

    @property
    def domain(self) -> solver.Domain:
        """The simulation's domain (grid and boundary)."""
        return self.simulation.domain

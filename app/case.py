"""The simulation case that the command line assembles and the renderers consume."""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime
from typing import Literal

import numpy as np
import pyvista as pv

import gis
import solver

__all__ = ["Case", "RenderOptions"]


@dataclass(frozen=True)
class RenderOptions:
    """How a case is drawn.

    Parameters
    ----------
    size : tuple of int
        Frame size in pixels, (width, height).
    bloom_rgb : tuple of float
        Colour of the bloom, each in [0, 1].
    bloom_opacity : float
        Opacity of the bloom overlay where phi <= 0, in (0, 1].
    front_rgb : tuple of float
        Colour of the phi = 0 isoline.
    camera : {"oblique", "top"}
        Initial camera preset.
    vertical_exaggeration : float
        Factor applied to terrain heights.
    """

    size: tuple[int, int] = (1280, 960)
    bloom_rgb: tuple[float, float, float] = (0.36, 0.62, 0.16)
    bloom_opacity: float = 0.85
    front_rgb: tuple[float, float, float] = (0.95, 0.85, 0.1)
    camera: Literal["oblique", "top"] = "oblique"
    vertical_exaggeration: float = 10.0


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
        Simulated clock at time 0 (shown in the viewer).
    terrain : pyvista.DataSet or None
        Land surface around the lake, in the grid's metres (z up, water level at z = 0).
    render : RenderOptions
        Drawing options.
    """

    name: str
    simulation: solver.Simulation
    projection: gis.Projection
    lake_area_m2: float
    output_times: np.ndarray
    start: datetime
    terrain: pv.DataSet | None = None
    render: RenderOptions = field(default_factory=RenderOptions)

    @property
    def domain(self) -> solver.Domain:
        """The simulation's domain (grid and boundary)."""
        return self.simulation.domain

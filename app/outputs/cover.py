"""When the bloom covers given points: first arrival and time covered, step by step.

The run samples phi at each point after every solver step (bilinear), so that the first
arrival is interpolated inside the step (phi linear in time between its values before and
after it) and the time covered adds up over steps, not over output times: the answers do
not depend on how often results are written.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

import solver

__all__ = ["CoverTracker"]


class CoverTracker:
    """Follow the cover of fixed points through a simulation.

    Parameters
    ----------
    simulation : solver.Simulation
        The simulation, at the time the tracking starts.
    x, y : array_like
        The points in the grid's metres.

    Attributes
    ----------
    first : ndarray
        Seconds at which each point was first covered (``inf`` where not yet).
    covered_s : ndarray
        Seconds during which each point has been covered so far.
    """

    def __init__(self, simulation: solver.Simulation, x, y) -> None:
        dx, dy = simulation.domain.spacing
        ox, oy = simulation.domain.grid.origin[:2]
        self._coords = np.array([(np.asarray(y, float) - oy) / dy,
                                 (np.asarray(x, float) - ox) / dx])
        self._phi = self.sample(simulation.phi)
        self._time = simulation.time
        self.first = np.where(self._phi <= 0.0, simulation.time, np.inf)
        self.covered_s = np.zeros_like(self._phi)

    def sample(self, phi: np.ndarray) -> np.ndarray:
        """Return ``phi`` interpolated bilinearly at the points."""
        return ndimage.map_coordinates(phi, self._coords, order=1, mode="nearest")

    @property
    def covered(self) -> np.ndarray:
        """Whether each point is covered now (phi <= 0)."""
        return self._phi <= 0.0

    def update(self, simulation: solver.Simulation) -> None:
        """Take in the step that brought ``simulation`` to its current time."""
        p0, p1 = self._phi, self.sample(simulation.phi)
        t0, dt = self._time, simulation.time - self._time
        # the part of the step during which phi, linear in time, was <= 0
        with np.errstate(divide="ignore", invalid="ignore"):
            crossing = np.where(p0 != p1, p0 / (p0 - p1), 0.0)
        part = np.select([(p0 <= 0) & (p1 <= 0), p1 <= 0, p0 <= 0],
                         [1.0, 1.0 - crossing, crossing], 0.0)
        self.covered_s += dt * np.clip(part, 0.0, 1.0)
        new = np.isinf(self.first) & (p1 <= 0)
        self.first[new] = t0 + dt * np.clip(np.where(p0 > 0, crossing, 0.0), 0.0, 1.0)[new]
        self._phi, self._time = p1, simulation.time

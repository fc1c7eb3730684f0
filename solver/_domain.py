"""The computational domain: a boundary grid on a pyvista.ImageData."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pyvista as pv
from scipy import ndimage

from ._checks import check_pair, check_spacing
from ._errors import SolverError

__all__ = ["Domain"]


class Domain:
    """A lake's boundary grid: solid (land, islands) and water points on an image grid.

    Parameters
    ----------
    solid : ndarray of bool, shape (ny, nx)
        True on land and islands (the paper's V = 1), False on water; indexed [j, i], with
        point (i, j) at ``x = origin[0] + i * dx``, ``y = origin[1] + j * dy``.
    spacing : float or (float, float)
        Grid spacing ``dx`` (and ``dy``) in metres, > 0.
    origin : (float, float), optional
        Position of point (0, 0) in metres.

    Attributes
    ----------
    grid : pyvista.ImageData
        Dimensions (nx, ny, 1), with point data ``"solid"`` (uint8) and ``"phi"`` (the level
        set that a :class:`Simulation` on this domain keeps current, in place).
    shape : tuple of int
        (ny, nx).
    solid : ndarray of bool
        The boundary grid (read-only).
    spacing : tuple of float
        (dx, dy) in metres.
    origin : tuple of float
        (x, y) of point (0, 0) in metres.

    Raises
    ------
    SolverError
        When ``solid`` is not a 2D bool array, or ``spacing`` / ``origin`` are invalid.
    """

    def __init__(
        self,
        solid: np.ndarray,
        spacing: float | Sequence[float],
        origin: Sequence[float] = (0.0, 0.0),
    ) -> None:
        arr = np.asarray(solid)
        if arr.ndim != 2 or arr.dtype != np.bool_:
            raise SolverError(
                f"solid must be a 2D bool array (ny, nx), got ndim={arr.ndim} dtype={arr.dtype}"
            )
        if min(arr.shape) < 2:
            raise SolverError(f"solid must be at least 2 x 2 points, got shape {arr.shape}")
        self.solid = np.array(arr, dtype=bool)
        self.solid.flags.writeable = False
        self.spacing = check_spacing(spacing)
        self.origin = check_pair(origin, "origin")
        ny, nx = self.solid.shape
        self.shape = (ny, nx)
        grid = pv.ImageData(
            dimensions=(nx, ny, 1),
            spacing=(self.spacing[0], self.spacing[1], 1.0),
            origin=(self.origin[0], self.origin[1], 0.0),
        )
        grid.point_data["solid"] = self.solid.ravel().astype(np.uint8)
        grid.point_data["phi"] = np.ones(nx * ny, dtype=np.float64)
        self.grid = grid
        self._layer: np.ndarray | None = None
        self._water_distance: np.ndarray | None = None

    @property
    def layer(self) -> np.ndarray:
        """Solid classification (uint8, (ny, nx)): 0 water, 1 boundary solid, 2+ interior.

        Equations 7-8 of the paper: a solid point with a water 4-neighbour is a boundary
        point (1); the others are interior, numbered by their 4-neighbour distance to water
        (capped at 255).
        """
        if self._layer is None:
            if self.solid.all():
                layer = np.full(self.shape, 255, dtype=np.uint8)
            else:
                dist = ndimage.distance_transform_cdt(self.solid, metric="taxicab")
                layer = np.minimum(dist, 255).astype(np.uint8)
            layer.flags.writeable = False
            self._layer = layer
        return self._layer

    @property
    def water_distance(self) -> np.ndarray:
        """Signed distance to the shore (float64, (ny, nx), metres): negative on water.

        The shore lies half-way between a water point and its solid neighbour (the wall face
        of the paper's boundary cells). A patch is the part of the water where phi <= 0, so
        the solver keeps ``phi >= water_distance``: land is never covered, and a patch
        pressed against the shore ends on the wall face. ``-inf`` everywhere when there is
        no land.
        """
        if self._water_distance is None:
            from ._distance import signed_distance

            if self.solid.any():
                dist = signed_distance(~self.solid, self.spacing)
            else:
                dist = np.full(self.shape, -np.inf)
            dist.flags.writeable = False
            self._water_distance = dist
        return self._water_distance

    def water_area(self) -> float:
        """Return the water area in m^2, measured as :meth:`Simulation.covered_area` is.

        It is the covered area of a patch over all the water (phi = ``water_distance``,
        the most the solver lets phi <= 0 cover), so a covered area is never more than it.
        """
        from ._reinit import covered_area

        dx, dy = self.spacing
        return float(covered_area(np.ascontiguousarray(self.water_distance), dx, dy))

    def index_of(self, x: float, y: float) -> tuple[float, float]:
        """Return the fractional grid indices of a point.

        Parameters
        ----------
        x, y : float
            The point in metres.

        Returns
        -------
        i, j : float
            Its indices along x and y (integers at grid points).
        """
        return (x - self.origin[0]) / self.spacing[0], (y - self.origin[1]) / self.spacing[1]

    def nearest_point(self, x: float, y: float) -> tuple[int, int] | None:
        """Return the grid point ``(j, i)`` nearest to a point, or None off the grid.

        This is the point whose land or water a seed at (x, y) takes.

        Parameters
        ----------
        x, y : float
            The point in metres.

        Returns
        -------
        tuple of int or None
            ``(j, i)``, or None when the point lies outside the grid.
        """
        fi, fj = self.index_of(x, y)
        ny, nx = self.shape
        if not (0.0 <= fi <= nx - 1 and 0.0 <= fj <= ny - 1):
            return None
        return int(round(fj)), int(round(fi))

    def coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the x (nx,) and y (ny,) coordinates of the grid points in metres."""
        ny, nx = self.shape
        x = self.origin[0] + self.spacing[0] * np.arange(nx)
        y = self.origin[1] + self.spacing[1] * np.arange(ny)
        return x, y

    def __repr__(self) -> str:
        ny, nx = self.shape
        return (
            f"Domain({nx} x {ny} points, spacing={self.spacing}, origin={self.origin}, "
            f"water {self.water_area():.6g} m^2)"
        )

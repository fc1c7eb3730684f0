"""Outline -> boundary grid: the paper's majority rule on a supersampled raster."""

from __future__ import annotations

import math
import os

import numpy as np

from ._errors import GISError
from ._scanline import Crossings
from .outline import Outline, check_outline
from .projection import Projection, check_projection

__all__ = [
    "check_grid_size",
    "connect_diagonals",
    "grid_limit",
    "grid_origin",
    "grid_shape",
    "grid_spacing",
    "plan_grid",
    "rasterize",
]

#: Bytes a grid cell costs downstream (the solver keeps about eight float64 fields).
BYTES_PER_CELL = 64
#: Supersampled pixels handled at once (bounds the rasterizer's own memory).
_STRIP_PIXELS = 1 << 22


def grid_limit() -> int:
    """Return the most cells a grid may have here: physical memory / ``BYTES_PER_CELL``.

    Returns
    -------
    int
        The limit (``2**31 - 1`` at most). ``BLOOMFRONT_MAX_CELLS`` in the environment
        overrides it.

    Raises
    ------
    GISError
        When ``BLOOMFRONT_MAX_CELLS`` is not a number.
    """
    env = os.environ.get("BLOOMFRONT_MAX_CELLS")
    if env:
        try:
            return int(float(env))
        except (ValueError, OverflowError):
            raise GISError(
                f"BLOOMFRONT_MAX_CELLS={env!r} in the environment must be a number of cells "
                "(such as 1e8); fix it or unset it"
            ) from None
    try:
        memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        memory = 8 << 30
    return min(2**31 - 1, memory // BYTES_PER_CELL)


def grid_shape(shape: object, spacing: object, where: str) -> tuple[int, int]:
    """Check a grid given by its shape and cell size: ``(ny, nx)``.

    Parameters
    ----------
    shape : (int, int)
        ``(ny, nx)``.
    spacing : float or (float, float)
        Cell size in metres (see :func:`grid_spacing`).
    where : str
        The caller, for the message.

    Returns
    -------
    tuple of int
        ``(ny, nx)``.

    Raises
    ------
    GISError
        When the shape is not two whole numbers >= 1, the spacing is bad, or the grid
        would not fit in memory.
    """
    try:
        ny, nx = (int(n) for n in shape)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        ny = nx = 0
    if ny < 1 or nx < 1:
        raise GISError(f"{where}: grid shape={shape!r} must be (ny, nx), both 1 or more")
    check_grid_size(nx, ny, min(grid_spacing(spacing, where)), where)
    return ny, nx


def grid_spacing(spacing: object, where: str) -> tuple[float, float]:
    """Return a grid's cell size as ``(dx, dy)``, checked.

    Parameters
    ----------
    spacing : float or (float, float)
        Metres: one number for square cells, or ``(dx, dy)``.
    where : str
        The caller, for the message.

    Returns
    -------
    tuple of float
        ``(dx, dy)``, both finite and positive.

    Raises
    ------
    GISError
        When ``spacing`` is not one or two positive numbers.
    """
    try:
        dx, dy = np.broadcast_to(np.asarray(spacing, dtype=np.float64), (2,))
    except (TypeError, ValueError):
        dx = dy = math.nan
    if not (math.isfinite(dx) and math.isfinite(dy) and dx > 0 and dy > 0):
        raise GISError(
            f"{where}: spacing={spacing!r} must be a positive number of metres, or (dx, dy)"
        )
    return float(dx), float(dy)


def grid_origin(origin: object, where: str) -> tuple[float, float]:
    """Return a grid's origin as ``(x0, y0)``, checked.

    Parameters
    ----------
    origin : (float, float)
        Metres: the centre of cell ``[0, 0]``.
    where : str
        The caller, for the message.

    Returns
    -------
    tuple of float
        ``(x0, y0)``, both finite.

    Raises
    ------
    GISError
        When ``origin`` is not two finite numbers.
    """
    try:
        x0, y0 = (float(v) for v in origin)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        x0 = y0 = math.nan
    if not (math.isfinite(x0) and math.isfinite(y0)):
        raise GISError(f"{where}: origin={origin!r} must be two finite numbers (x0, y0) in metres")
    return x0, y0


def check_grid_size(nx: int, ny: int, spacing: float | None, where: str) -> None:
    """Raise when an (ny, nx) grid would not fit in memory.

    Parameters
    ----------
    nx, ny : int
        Grid size.
    spacing : float or None
        Cell size in metres (for the message), None when the grid has no size on the map.
    where : str
        The caller, for the message.

    Raises
    ------
    GISError
        When ``nx * ny`` exceeds :func:`grid_limit`.
    """
    limit = grid_limit()
    if nx * ny > limit:
        need = nx * ny * BYTES_PER_CELL / 2**30
        longest = max(nx, ny)
        ok = max(16, int(longest * math.sqrt(limit / (nx * ny))))
        size = f" (spacing {spacing:g} m)" if spacing is not None else ""
        coarser = (
            f"a coarser spacing (at least {spacing * longest / ok:.4g} m) or "
            if spacing is not None
            else ""
        )
        raise GISError(
            f"{where}: a grid of {nx} x {ny} = {nx * ny:,} cells{size} would need about "
            f"{need:.3g} GiB, more than this machine allows ({limit:,} cells); use "
            f"{coarser}fewer cells (cells={ok} or less)"
        )


def plan_grid(
    extent: tuple[float, float, float, float],
    *,
    cells: int | None = None,
    spacing: float | None = None,
    margin: int = 2,
    where: str = "rasterize",
) -> tuple[tuple[int, int], float, tuple[float, float]]:
    """Size a square-celled grid around a projected extent.

    Parameters
    ----------
    extent : tuple of float
        ``(xmin, ymin, xmax, ymax)`` metres.
    cells : int, optional
        The number of cells along the longer side, margins included.
    spacing : float, optional
        The cell size in metres (give ``cells`` or ``spacing``, not both).
    margin : int
        Cells of land added on every side of the extent.
    where : str
        The caller, for messages.

    Returns
    -------
    shape : tuple of int
        ``(ny, nx)``.
    spacing : float
        Metres.
    origin : tuple of float
        ``(x0, y0)``: the centre of cell ``[0, 0]`` (south-west).

    Raises
    ------
    GISError
        On bad arguments or a grid too big for memory.
    """
    if (cells is None) == (spacing is None):
        raise GISError(f"{where}: give exactly one of cells=N or spacing=S (metres)")
    if not isinstance(margin, (int, np.integer)) or margin < 0:
        raise GISError(f"{where}: margin={margin!r} must be a whole number of cells >= 0")
    xmin, ymin, xmax, ymax = extent
    width, height = xmax - xmin, ymax - ymin
    if cells is not None:
        if not isinstance(cells, (int, np.integer)) or cells <= 2 * margin:
            raise GISError(
                f"{where}: cells={cells!r} must be an integer above 2 * margin = {2 * margin}"
            )
        spacing = max(width, height) / (int(cells) - 2 * margin)
    else:
        dx, dy = grid_spacing(spacing, where)
        if dx != dy:
            raise GISError(f"{where}: spacing={spacing!r} must be one number (square cells)")
        spacing = dx
    if not math.isfinite(max(width, height) / spacing):
        raise GISError(
            f"{where}: spacing={spacing!r} m is far too fine for a grid of this lake; give "
            f"a spacing in metres such as spacing={max(width, height) / 1000:.4g}"
        )
    nx = max(1, math.ceil(width / spacing - 1e-9)) + 2 * margin
    ny = max(1, math.ceil(height / spacing - 1e-9)) + 2 * margin
    if cells is not None:  # the longer side has exactly `cells`
        if width >= height:
            nx = int(cells)
        else:
            ny = int(cells)
    check_grid_size(nx, ny, spacing, where)
    cx, cy = 0.5 * (xmin + xmax), 0.5 * (ymin + ymax)
    x0 = float(cx - 0.5 * (nx - 1) * spacing)
    y0 = float(cy - 0.5 * (ny - 1) * spacing)
    return (int(ny), int(nx)), float(spacing), (x0, y0)


def project_rings(outline: Outline, projection: Projection) -> list[np.ndarray]:
    """Project all rings of an outline to metres.

    Parameters
    ----------
    outline : Outline
        The lake.
    projection : Projection
        The map projection.

    Returns
    -------
    list of numpy.ndarray
        Rings (n, 2) in metres, in ``outline.rings`` order.
    """
    rings = outline.rings
    pts = np.concatenate(rings)
    x, y = projection.forward(pts[:, 0], pts[:, 1])
    xy = np.column_stack([x, y])
    cuts = np.cumsum([len(r) for r in rings])[:-1]
    return np.split(xy, cuts)


def water_fraction(
    rings_xy: list[np.ndarray],
    shape: tuple[int, int],
    spacing: float | tuple[float, float],
    origin: tuple[float, float],
    supersample: int = 5,
) -> np.ndarray:
    """Compute the fraction of each cell inside the (projected) rings, by supersampling.

    Each cell is sampled at ``supersample**2`` evenly spaced points and the inside count
    is averaged (the paper's patch average F, here of water).

    Parameters
    ----------
    rings_xy : list of numpy.ndarray
        Rings in metres (even-odd: holes are rings too).
    shape : tuple of int
        ``(ny, nx)``.
    spacing : float or (float, float)
        Cell size in metres.
    origin : tuple of float
        Centre of cell ``[0, 0]``.
    supersample : int
        Samples per cell along each axis.

    Returns
    -------
    numpy.ndarray
        float64 (ny, nx) in [0, 1]; row 0 is south.
    """
    ny, nx = shape
    s = int(supersample)
    dx, dy = grid_spacing(spacing, "water_fraction")
    # sub-pixel centres at integers: u = (x - (x0 - dx/2)) / (dx/s) - 0.5
    left, bottom = origin[0] - 0.5 * dx, origin[1] - 0.5 * dy
    rings_px = [
        np.column_stack([(r[:, 0] - left) * s / dx - 0.5, (r[:, 1] - bottom) * s / dy - 0.5])
        for r in rings_xy
    ]
    crossings = Crossings(rings_px, ny * s)
    out = np.empty(shape, dtype=np.float64)
    rows_per_strip = max(1, _STRIP_PIXELS // (nx * s * s))
    for j0 in range(0, ny, rows_per_strip):
        j1 = min(ny, j0 + rows_per_strip)
        fine = crossings.fill(j0 * s, j1 * s, nx * s)
        counts = fine.reshape(j1 - j0, s, nx, s).sum(axis=(1, 3), dtype=np.int32)
        out[j0:j1] = counts / (s * s)
    return out


def rasterize(
    outline: Outline,
    projection: Projection | None = None,
    *,
    cells: int | None = None,
    spacing: float | None = None,
    margin: int = 2,
    supersample: int = 5,
) -> tuple[np.ndarray, float, tuple[float, float]]:
    """Rasterize a lake outline to the boundary grid (``solid`` True on land and islands).

    The grid has square cells; point ``(i, j)`` of the grid is the centre of cell
    ``[j, i]`` at ``x = origin[0] + i * spacing``, ``y = origin[1] + j * spacing`` (row 0
    south, y north). A cell is water when at least half of it is water: each cell is
    sampled at ``supersample**2`` points (exact even-odd point-in-polygon tests on a
    scanline, islands being holes), the water fraction averaged, and the cell is solid
    where the land fraction F is above 0.5 (the paper's equations 2-3; a tie, possible
    only with an even ``supersample``, goes to water as DESIGN.md states). Water cells
    connect through their edges (4-connected): where the rule leaves two water cells
    touching only at a corner and the outline's water runs through that corner (a
    diagonal channel about a cell wide), :func:`connect_diagonals` turns the wetter of
    their two common neighbours into water.

    Parameters
    ----------
    outline : Outline
        The lake in lon/lat.
    projection : Projection, optional
        Default :meth:`Projection.for_outline`.
    cells : int, optional
        Cells along the longer side of the grid (margins included).
    spacing : float, optional
        Cell size in metres; give ``cells`` or ``spacing``.
    margin : int
        Cells of land added around the lake's bounding box on every side (default 2).
    supersample : int
        Samples per cell along each axis (default 5, i.e. 25 per cell). An odd number
        leaves no ties at one half, so the rule has no bias toward water or land: at 1000
        cells the OSM Taihu water area is within 0.01 % of its geodesic area (with 4, ties
        going to water, +0.08 %).

    Returns
    -------
    solid : numpy.ndarray
        bool (ny, nx), True on land.
    spacing : float
        Cell size in metres.
    origin : tuple of float
        ``(x0, y0)`` metres in ``projection``: the centre of cell ``[0, 0]``.

    Raises
    ------
    GISError
        On bad arguments (an ``outline`` that is not an :class:`Outline`, a
        ``projection`` that is not a :class:`Projection`, say), or a grid that would not
        fit in memory.
    """
    outline = check_outline(outline, "rasterize")
    if projection is None:
        projection = Projection.for_outline(outline)
    projection = check_projection(projection, "rasterize")
    if not isinstance(supersample, (int, np.integer)) or not 1 <= supersample <= 64:
        raise GISError(f"rasterize: supersample={supersample!r} must be an integer 1..64")
    rings_xy = project_rings(outline, projection)
    points = np.concatenate(rings_xy)
    extent = (*points.min(axis=0).tolist(), *points.max(axis=0).tolist())
    shape, spacing, origin = plan_grid(
        extent, cells=cells, spacing=spacing, margin=margin, where="rasterize"
    )
    fraction = water_fraction(rings_xy, shape, spacing, origin, supersample)
    solid = connect_diagonals(fraction < 0.5, fraction, rings_xy, spacing, origin, supersample)
    return solid, spacing, origin


def _inside(rings_xy: list[np.ndarray], x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Even-odd point-in-polygon test of points (x, y) against all rings (holes too)."""
    inside = np.zeros(x.shape, dtype=bool)
    for ring in rings_xy:
        ax, ay = ring[:, 0], ring[:, 1]
        bx, by = np.roll(ax, -1), np.roll(ay, -1)
        for k in range(0, len(x), 4096):  # bounds the (points, edges) work arrays
            px, py = x[k : k + 4096, None], y[k : k + 4096, None]
            straddle = (ay > py) != (by > py)
            with np.errstate(divide="ignore", invalid="ignore"):
                cross = ax + (py - ay) * (bx - ax) / (by - ay)
            inside[k : k + 4096] ^= (np.count_nonzero(straddle & (px < cross), axis=1) % 2) == 1
    return inside


def connect_diagonals(
    solid: np.ndarray,
    fraction: np.ndarray,
    rings_xy: list[np.ndarray],
    spacing: float | tuple[float, float],
    origin: tuple[float, float],
    supersample: int = 5,
) -> np.ndarray:
    """Join water cells that touch only at a corner where the outline's water joins them.

    A diagonal channel about one cell wide can come out of the majority rule as water cells
    that meet only at corners (8-connected), which a solver with 4 neighbours cannot pass.
    Where two water cells touch only diagonally (both common neighbours land) and the
    outline's water really runs through their shared corner (at least half of the
    ``supersample**2`` samples of the cell-sized square centred on that corner are water),
    the common neighbour with the higher water fraction becomes water. Two basins that
    merely touch at a corner across a land strip stay apart. Repeated until no such pair
    is left (a few passes at most).

    Parameters
    ----------
    solid : numpy.ndarray
        bool (ny, nx), True on land: the majority rule's result.
    fraction : numpy.ndarray
        float (ny, nx), each cell's water fraction (from :func:`water_fraction`).
    rings_xy : list of numpy.ndarray
        The outline's rings in metres (even-odd).
    spacing : float or (float, float)
        Cell size in metres.
    origin : tuple of float
        Centre of cell ``[0, 0]``.
    supersample : int
        Samples per cell along each axis for the corner test (default 5).

    Returns
    -------
    numpy.ndarray
        bool (ny, nx): ``solid`` with those cells turned to water; its water is
        4-connected wherever the outline's is.
    """
    dx, dy = grid_spacing(spacing, "connect_diagonals")
    solid = np.array(solid, dtype=bool)
    s = max(1, int(supersample))
    off = (np.arange(s) + 0.5) / s - 0.5
    ox, oy = np.meshgrid(off * dx, off * dy)
    checked: dict[tuple[int, int], bool] = {}
    for _ in range(8):
        w = ~solid
        a, b, c, d = w[:-1, :-1], w[:-1, 1:], w[1:, :-1], w[1:, 1:]  # SW, SE, NW, NE
        jj, ii = np.nonzero((a & d & ~b & ~c) | (b & c & ~a & ~d))
        todo = [(j, i) for j, i in zip(jj.tolist(), ii.tolist(), strict=True)]
        new = [k for k in todo if k not in checked]
        if new:
            cj, ci = np.array(new).T
            # the square of one cell centred on the corner shared by cells (j..j+1, i..i+1)
            x = origin[0] + (ci + 0.5)[:, None, None] * dx + ox[None]
            y = origin[1] + (cj + 0.5)[:, None, None] * dy + oy[None]
            wet = _inside(rings_xy, x.ravel(), y.ravel()).reshape(len(new), -1).mean(axis=1)
            checked.update(zip(new, (wet >= 0.5).tolist(), strict=True))
        changed = False
        for j, i in todo:
            if not checked[(j, i)]:
                continue
            if w[j, i]:  # SW and NE water: SE (j, i + 1) or NW (j + 1, i)
                pick = (j, i + 1) if fraction[j, i + 1] >= fraction[j + 1, i] else (j + 1, i)
            else:  # SE and NW water: SW (j, i) or NE (j + 1, i + 1)
                pick = (j, i) if fraction[j, i] >= fraction[j + 1, i + 1] else (j + 1, i + 1)
            if np.count_nonzero(~solid[j : j + 2, i : i + 2]) == 2:  # not joined yet
                solid[pick] = False
                changed = True
        if not changed:
            break
    return solid

"""The level-set simulation: growth along the normal, drift, solid walls, narrow band."""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal, NamedTuple

import numpy as np
import pyvista as pv
from scipy import ndimage

from . import _band, _kernels
from ._bspline import prefilter
from ._checks import (
    check_callable,
    check_drift_callable,
    check_field,
    check_level_set,
    check_number,
    check_steps,
    float_dtype,
)
from ._congestion import Congestion
from ._domain import Domain
from ._errors import SolverError
from ._record import AreaRecord
from ._reinit import covered_area, reinit_tiles

__all__ = ["Simulation", "Scheme", "Walls"]

Scheme = Literal["cubic", "bilinear"]
SCHEMES = ("cubic", "bilinear")
Walls = Literal["congestion", "paper"]
WALLS = ("congestion", "paper")

#: Least half-width of the narrow band in cells: the cubic stencil (2), the Godunov
#: stencil (1) and a step's reach.
BAND_CELLS = 7
#: Most cells that growth moves the front in one step (the explicit Godunov scheme is
#: stable up to 1 / sqrt(2)).
GROWTH_CELLS = 0.5
#: Bisections that lengthen a step shortened for a drift callable's changing speed.
BISECTIONS = 4
#: Redistance the outer band when the mean of ||grad(phi)| - 1| there exceeds this.
REINIT_TOL = 0.5
#: Cells around the front whose values a redistance never moves.
KEEP_CELLS = 3.0
#: Solid layers into which phi is extended before each step (the stencils' reach).
SOLID_LAYERS = 4
#: Tile rings around the band on which the B-spline coefficients are computed (the
#: recursive prefilter's start decays as 0.27 per cell: 3e-5 across one tile).
HALO = 1
#: Most cells a mat's free front is moved out in a step to give back the area the step
#: lost (the area record's bound).
RESTORE_CELLS = 0.25
#: Courant number while a patch touches land (walls="congestion"): the mat's projected
#: drift is taken from its shape at the start of the step, and its area after a day of
#: growth against the shore moves by 3.6 % between Courant numbers 0.9 and 0.25, 0.9 %
#: between 0.25 and 0.12 (examples/taihu_wind_station.toml, docs/model.md).
MAT_CFL = 0.25
#: ``drift_velocity``'s correction when no mat is projected: none.
_NO_CORRECTION = (0, 0, np.zeros((0, 0)), np.zeros((0, 0)))

Drift = tuple[float, float] | tuple[np.ndarray, np.ndarray] | Callable[[float], tuple]


class _DriftField(NamedTuple):
    """A checked drift: (ux, uy) as (1, 1) arrays when uniform, and whether it is nonzero."""

    ux: np.ndarray
    uy: np.ndarray
    uniform: bool
    moving: bool


class Simulation:
    """A patch level set on a :class:`Domain`, moved by equation 4 of the paper.

    ``phi_t + u . grad(phi) + growth |grad(phi)| = 0``: the front drifts with ``u`` and
    grows along its normal. Each step splits the two (Strang: half the growth, the drift,
    the other half; one growth pass where they commute): growth by the Godunov upwind
    scheme (the Eikonal front's own discretisation, with no flux through wall faces), the
    drift semi-Lagrangian (equation 5) with the midpoint rule, interpolated by a cubic
    B-spline on prefiltered coefficients (or the paper's bilinear). Solid walls follow
    equations 6-8 (zero velocity inside the solid, the wall-normal component mirrored on
    its boundary points, the tangential one kept); on top of them, with
    ``walls="congestion"``, a patch in contact with land is a mat that cannot be pushed
    into it (the drift is projected so that nothing flows through the wall faces, see
    docs/model.md). After each step phi is intersected with the water (``phi >=``
    :attr:`Domain.water_distance`), so land is never covered. phi is kept a signed
    distance in the outer band only, never within three cells of the front; only a
    narrow band of 8 x 8 tiles around the front is touched, so that a step costs what
    the front costs, not the grid; beyond the band phi is clamped to +/- :attr:`width`.

    Parameters
    ----------
    domain : Domain
        The grid; its ``grid["phi"]`` becomes this simulation's state (the same memory as
        :attr:`phi`, updated in place at every step).
    phi0 : ndarray, shape (ny, nx)
        Initial level set, negative inside the patches (for example from
        :func:`seeds_to_phi`); float32 is kept as float32, anything else becomes float64.
        It is reinitialised to a signed distance and intersected with the water.
    growth : float or ndarray (ny, nx), optional
        Normal speed of the front in m/s; negative for die-off.
    drift : pair, pair of arrays (ny, nx), or callable, optional
        Advection velocity ``(ux, uy)`` in m/s, or ``drift(t) -> (ux, uy)`` (either form)
        for forcing that changes in time; it is sampled at the middle of each step.
    cfl : float, optional
        Courant number: a step drifts the front at most ``cfl`` cells (the fastest drift
        in the band), and grows it at most half a cell. In (0, 10]. While a patch
        touches land (``walls="congestion"``) it is at most :data:`MAT_CFL` (0.25).
    reinit_every : int, optional
        Steps between checks of the distance property in the outer band (0: never).
    scheme : {"cubic", "bilinear"}, optional
        Interpolation of the backtrace: cubic B-spline (default) or the paper's bilinear,
        kept for comparison.
    max_dt : float, optional
        Longest step in seconds (for example the time resolution of a drift callable that
        may be still at times); by default unlimited.
    walls : {"congestion", "paper"}, optional
        ``"congestion"`` (default): patches touching land are mats that the drift cannot
        push into it; ``"paper"``: the paper's wall rule alone, under which a patch
        drifted onto the shore is lost there (kept for comparison).

    Attributes
    ----------
    domain : Domain
        The grid.
    phi : ndarray (ny, nx)
        The level set, a view of ``domain.grid["phi"]`` updated in place (the newest
        simulation on a domain owns that array).
    time : float
        Seconds since the start.
    arrival : ndarray (ny, nx)
        Seconds at which each water point was first covered (``inf`` where never).
    steps, reinits : int
        Steps taken and redistances done.
    width : float
        Half-width of the narrow band in metres.

    Raises
    ------
    SolverError
        On bad input: the message names the argument and the value.
    """

    def __init__(
        self,
        domain: Domain,
        phi0: np.ndarray,
        growth: float | np.ndarray = 0.0,
        drift: Drift = (0.0, 0.0),
        cfl: float = 0.9,
        reinit_every: int = 4,
        scheme: Scheme = "cubic",
        max_dt: float | None = None,
        walls: Walls = "congestion",
    ) -> None:
        if not isinstance(domain, Domain):
            raise SolverError(f"domain must be a solver.Domain, got {type(domain).__name__}")
        self.domain = domain
        shape = domain.shape
        arr = np.asarray(phi0)
        if arr.shape != shape:
            raise SolverError(
                f"phi0 must have the domain's shape {shape} (ny, nx), got shape {arr.shape}"
            )
        check_level_set(arr, domain.solid)
        if arr.dtype.kind not in "biuf" or np.isnan(arr).any():
            raise SolverError("phi0 must be a real array without NaN")
        self.dtype = float_dtype(arr)
        self.cfl = check_number(cfl, "cfl", 0.0, 10.0)
        if isinstance(reinit_every, bool) or not isinstance(reinit_every, int | np.integer):
            raise SolverError(f"reinit_every must be an int >= 0, got {reinit_every!r}")
        if reinit_every < 0:
            raise SolverError(f"reinit_every must be an int >= 0, got {reinit_every!r}")
        self.reinit_every = int(reinit_every)
        if scheme not in SCHEMES:
            raise SolverError(f"scheme must be one of {SCHEMES}, got {scheme!r}")
        self.scheme = scheme
        if walls not in WALLS:
            raise SolverError(f"walls must be one of {WALLS}, got {walls!r}")
        self.walls = walls
        if max_dt is None:
            max_dt = np.inf
        else:
            max_dt = check_number(max_dt, "max_dt", 0.0, what="number of seconds")
        self.max_dt = float(max_dt)
        self._growth, self._g_uniform = check_field(growth, "growth", shape, self.dtype)
        self._grows = bool(np.any(self._growth != 0.0))
        self._drift_fn: Callable[[float], tuple] | None = None
        self._drift_memo: dict[float, _DriftField] = {}
        if callable(drift):
            check_drift_callable(drift)
            self._drift_fn = drift
            self._drift = None
        else:
            self._drift = self._check_drift(drift, "drift")

        dx, dy = domain.spacing
        self._h = min(dx, dy)
        cells = max(BAND_CELLS, int(np.ceil(self.cfl)) + 3)
        self.width = cells * self._h
        # Tiles within reach of the front by the next step: one ring around the active
        # ones covers cells + cfl cells beyond them.
        self._rings = int(np.ceil((cells + self.cfl) / _kernels.TILE))
        self.reinits = 0

        # State: phi lives in the grid's point data (x fastest), viewed as (ny, nx).
        grid = domain.grid
        grid.point_data["phi"] = np.empty(shape[0] * shape[1], dtype=self.dtype)
        self._vtk_phi = grid.GetPointData().GetArray("phi")
        self.phi = np.asarray(grid.point_data["phi"]).reshape(shape)
        self._work = np.zeros(shape, dtype=self.dtype)
        self._coef = np.zeros(shape, dtype=self.dtype)
        self._ux = np.zeros(shape, dtype=self.dtype)
        self._uy = np.zeros(shape, dtype=self.dtype)
        self._before = np.zeros(shape, dtype=self.dtype)
        self._layer = domain.layer
        # The solid points of the first layers, layer by layer, for the extension.
        order = [np.argwhere(self._layer == k) for k in range(1, SOLID_LAYERS + 1)]
        self._shore_points = np.ascontiguousarray(np.concatenate(order), dtype=np.int64)
        self._shore_starts = np.cumsum([0] + [len(o) for o in order]).astype(np.int64)
        self._water = np.ascontiguousarray(
            np.clip(domain.water_distance, -self.width, self.width), dtype=self.dtype
        )
        self._congestion = None
        self._record = None
        if walls == "congestion" and domain.solid.any():
            self._congestion = Congestion()
            self._record = AreaRecord(domain.solid, self._water, domain.spacing,
                                      int(np.ceil(self.cfl)) + 2, RESTORE_CELLS * self._h,
                                      self.width, grows=self._grows)
        # Tiles holding solid points, and those within a step's reach of one.
        nty, ntx = _band.tile_shape(shape)
        pad = np.zeros((nty * _kernels.TILE, ntx * _kernels.TILE), dtype=bool)
        pad[: shape[0], : shape[1]] = domain.solid
        blocks = pad.reshape(nty, _kernels.TILE, ntx, _kernels.TILE).any(axis=(1, 3))
        self._solid_tiles = blocks.astype(np.uint8)
        self._near_solid = ndimage.binary_dilation(
            blocks, structure=np.ones((3, 3), dtype=bool), iterations=self._rings
        ).astype(np.uint8) if blocks.any() else self._solid_tiles.copy()

        np.clip(arr, -self.width, self.width, out=self.phi)
        tiles = _band.all_tiles(shape)
        self._flags = np.ones(_band.tile_shape(shape), dtype=np.uint8)
        reinit_tiles(self.phi, self._work, tiles, self._flags, dx, dy, self.width, 0.0)
        _kernels.intersect_water(self.phi, self._water, tiles, self.width)
        _kernels.active_tiles(self.phi, tiles, self.width, self._flags)
        self._tiles = tiles  # a superset of the active tiles, for the next band
        self._mark = np.zeros_like(self._flags)
        self._arrival = np.where(self.phi <= 0.0, 0.0, np.inf)
        self.time = 0.0
        self.steps = 0
        self._vtk_phi.Modified()

    def _check_drift(self, value: object, name: str) -> _DriftField:
        """Validate a drift value; return it with whether it moves anything (computed once)."""
        shape = self.domain.shape
        if isinstance(value, np.ndarray) and value.ndim == 3 and value.shape[0] == 2:
            parts = (value[0], value[1])
        else:
            try:
                parts = tuple(value)  # type: ignore[arg-type]
            except TypeError:
                raise SolverError(
                    f"{name} must be a pair (ux, uy) of floats or of arrays {shape}, got "
                    f"{value!r}"
                ) from None
        if len(parts) != 2:
            raise SolverError(
                f"{name} must be a pair (ux, uy) of floats or of arrays {shape}, got "
                f"{len(parts)} items"
            )
        ux, ux_uniform = check_field(parts[0], f"{name} ux", shape, self.dtype)
        uy, uy_uniform = check_field(parts[1], f"{name} uy", shape, self.dtype)
        if ux_uniform != uy_uniform:
            ux = np.broadcast_to(ux, shape).copy() if ux_uniform else ux
            uy = np.broadcast_to(uy, shape).copy() if uy_uniform else uy
        moving = bool(ux.any() or uy.any())
        return _DriftField(ux, uy, ux_uniform and uy_uniform, moving)

    def _drift_at(self, t: float) -> _DriftField:
        if self._drift_fn is None:
            assert self._drift is not None
            return self._drift
        # The step size search and the step ask for the same few times: evaluate (and
        # validate) each once.
        hit = self._drift_memo.get(t)
        if hit is None:
            hit = self._check_drift(self._drift_fn(t), f"drift({t:g})")
            if len(self._drift_memo) >= 2:  # two arrays each, at most
                self._drift_memo.pop(next(iter(self._drift_memo)))
            self._drift_memo[t] = hit
        return hit

    def _speed(self, t: float) -> float:
        """Largest drift speed in the band at time ``t``."""
        d = self._drift_at(t)
        return float(np.sqrt(_kernels.band_speed2(d.ux, d.uy, d.uniform, self._tiles)))

    def stable_dt(self, limit: float = np.inf) -> float:
        """Return the CFL-limited step from the current time, at most ``limit`` seconds.

        The drift's speed is its largest in the band around the front (the only place
        where it moves anything). A callable drift is sampled at the start, middle and end
        of the step, and the step shortened until the Courant number holds at all three
        (then lengthened again by a few bisections, as far as it still holds); while a
        patch touches land the Courant number is at most :data:`MAT_CFL`. Growth
        moves the front by at most half a cell per step. When nothing moves, the step is
        ``limit`` (or ``max_dt``, or one hour).

        Parameters
        ----------
        limit : float, optional
            Longest step wanted, in seconds.

        Returns
        -------
        float
            The step in seconds.
        """
        t = self.time
        dt = min(limit, self.max_dt)
        gmax = _kernels.band_max_abs(self._growth, self._g_uniform, self._tiles)
        if gmax > 0:
            dt = min(dt, GROWTH_CELLS * self._h / gmax)
        cfl = self._courant()
        if self._drift_fn is None:
            speed = self._speed(t)
            return min(dt, cfl * self._h / speed) if speed > 0 else min(dt, 3600.0)
        if not np.isfinite(dt):
            speed = self._speed(t)
            dt = cfl * self._h / speed if speed > 0 else 3600.0
        reach = cfl * self._h

        def fits(step: float) -> tuple[bool, float]:
            speed = max(self._speed(t), self._speed(t + 0.5 * step), self._speed(t + step))
            return step * speed <= reach * (1.0 + 1e-9), speed

        ok, speed = fits(dt)
        too_long = dt
        for _ in range(50):  # shorten to what the sampled speeds allow...
            if ok:
                break
            too_long = dt
            dt = reach / speed
            ok, speed = fits(dt)
        if ok:
            for _ in range(BISECTIONS):  # ...then lengthen towards the longest that fits
                mid = np.sqrt(dt * too_long)  # the bracket may span decades
                if mid <= dt * (1.0 + 1e-3):
                    break
                if fits(mid)[0]:
                    dt = mid
                else:
                    too_long = mid
        return dt

    def _courant(self) -> float:
        """Return the next step's Courant number: at most MAT_CFL while a mat is held."""
        if self._congestion is None or not self._tiles.shape[0]:
            return self.cfl
        if _kernels.touches_land(self.phi, self._layer, self._tiles, self._near_solid):
            return min(self.cfl, MAT_CFL)
        return self.cfl

    def step(self, dt: float | None = None) -> float:
        """Advance one step and return the dt taken.

        Parameters
        ----------
        dt : float, optional
            Step in seconds (> 0); by default :meth:`stable_dt`.

        Returns
        -------
        float
            The step taken, in seconds.
        """
        if dt is None:
            dt = self.stable_dt()
        else:
            dt = check_number(dt, "dt", 0.0, what="number of seconds")
        dt = float(dt)
        self._step(dt)
        return dt

    def _step(self, dt: float) -> None:
        dx, dy = self.domain.spacing
        drift = self._drift_at(self.time + 0.5 * dt)
        tiles = _kernels.grow_band(self._tiles, self._flags, self._rings, self._mark)
        if tiles.shape[0]:
            phi, work, layer = self.phi, self._work, self._layer
            _kernels.copy_tiles(phi, self._before, tiles)
            # Mats (patches touching land) that the drift moves: projected, and recorded.
            mats = (self._congestion is not None and drift.moving
                    and _kernels.touches_land(phi, layer, tiles, self._near_solid))
            # The record measures growth from the middle of one step to the middle of the
            # next: both half passes in one measurement.
            record = self._record if mats else None
            if record is None and self._record is not None:
                self._record.reset()
            elif record is not None and not record.measuring:
                record.before_growth(phi, _tiles_window(tiles, phi, self.domain.solid))
            # Strang splitting: half the growth, the drift, the other half (second order
            # in time where growth and drift do not commute: a drift or growth that varies
            # in space, a mat's projected drift). Uniform ones commute: growth is then one
            # pass, as it is without drift.
            moving = drift.moving
            strang = moving and (mats or not (drift.uniform and self._g_uniform))
            self._grow(tiles, 0.5 * dt if strang else dt)
            less = _NO_CORRECTION
            if mats:
                if record is not None:
                    record.after_growth(phi, None if drift.uniform else self._full(drift), dt)
                less = self._correction(drift, _tiles_window(tiles, phi, self.domain.solid))
            _kernels.drift_velocity(layer, tiles, self._solid_tiles, drift.ux, drift.uy,
                                    drift.uniform, less, self.walls == "congestion",
                                    self._ux, self._uy)
            # A projected drift is no longer uniform (its midpoints must be looked up).
            uniform = drift.uniform and less is _NO_CORRECTION
            if moving:
                cubic = self.scheme == "cubic"
                if cubic:
                    prefilter(phi, self._coef, tiles, self._mark, HALO)
                _kernels.advect(phi, self._coef, work, self._ux, self._uy, layer,
                                self._water, tiles, self._near_solid, dx, dy, dt, cubic,
                                uniform, self.width)
                _kernels.copy_tiles(work, phi, tiles)
                self._extend_into_solid(tiles)
            if record is not None:
                within = _tiles_window(tiles, phi, self.domain.solid)
                if record.after_drift(phi, within):
                    self._extend_into_solid(tiles)
                record.before_growth(phi, within)
            if strang:
                self._grow(tiles, 0.5 * dt)
            if self.reinit_every and (self.steps + 1) % self.reinit_every == 0:
                err = _kernels.gradient_error(phi, tiles, dx, dy, KEEP_CELLS * self._h,
                                              self.width)
                if err > REINIT_TOL:
                    self._reinit(tiles, KEEP_CELLS * self._h)
            _kernels.record_arrival(self._before, phi, self._arrival, tiles, self.time, dt)
            _kernels.active_tiles(phi, tiles, self.width, self._flags)
            self._vtk_phi.Modified()
        self._tiles = tiles
        self.time += dt
        self.steps += 1

    @property
    def arrival(self) -> np.ndarray:
        """Seconds at which each water point was first covered (read-only, (ny, nx)).

        0 where covered at the start, ``inf`` where never covered (land included). Inside
        a step, the time is where phi, linear in time between its values before and after
        the step, crosses 0.
        """
        view = self._arrival.view()
        view.flags.writeable = False
        return view

    @property
    def restored(self) -> float:
        """Area (m^2) that the mats' area record gave back (negative: took) so far."""
        return 0.0 if self._record is None else self._record.restored

    def _grow(self, tiles: np.ndarray, dt: float) -> None:
        """Move the front along its normal for ``dt`` seconds (no-op without growth)."""
        if not self._grows:
            return
        dx, dy = self.domain.spacing
        _kernels.grow(self.phi, self._work, self._layer, self._water, tiles, self._growth,
                      self._g_uniform, dx, dy, dt, self.width)
        _kernels.copy_tiles(self._work, self.phi, tiles)
        self._extend_into_solid(tiles)

    def _extend_into_solid(self, tiles: np.ndarray) -> None:
        """Extend the water's phi across the shore as a distance, then keep it to the water.

        The land then holds clear water: the distance to a patch's edge in the water, or
        to the wall face where a patch covers the water up to it, so that stencils
        reaching over the shore read what lies on their side.
        """
        band = self._mark
        band[tiles[:, 0], tiles[:, 1]] = 1
        _kernels.extrapolate_into_solid(self.phi, self._water, self._layer, self._shore_points,
                                        self._shore_starts, band, self.width)
        band[tiles[:, 0], tiles[:, 1]] = 0
        _kernels.intersect_water(self.phi, self._water, tiles, self.width)

    def _full(self, drift: _DriftField) -> tuple[np.ndarray, np.ndarray]:
        shape = self.domain.shape
        return np.broadcast_to(drift.ux, shape), np.broadcast_to(drift.uy, shape)

    def _correction(self, drift: _DriftField, within: tuple[slice, slice]
                    ) -> tuple[int, int, np.ndarray, np.ndarray]:
        """Return the mats' congestion correction as ``drift_velocity`` takes it."""
        assert self._congestion is not None
        ux, uy = self._full(drift)
        dx, dy = self.domain.spacing
        window, gx, gy, _ = self._congestion.correction(self.phi, self.domain.solid, ux, uy,
                                                        dx, dy, within=within)
        if window is None:
            return _NO_CORRECTION
        return window[0].start, window[1].start, gx, gy

    def _reinit(self, tiles: np.ndarray, keep: float) -> None:
        """Redistance phi on ``tiles``, keeping the values within ``keep`` of the front."""
        dx, dy = self.domain.spacing
        mask = self._mark
        mask[tiles[:, 0], tiles[:, 1]] = 1
        reinit_tiles(self.phi, self._work, tiles, mask, dx, dy, self.width, keep)
        mask[tiles[:, 0], tiles[:, 1]] = 0
        _kernels.intersect_water(self.phi, self._water, tiles, self.width)
        self.reinits += 1

    def reinitialize(self) -> None:
        """Reset phi near the front to the signed distance to its zero contour, now.

        Steps keep the outer band a distance by themselves (see ``reinit_every``) and
        never move the values near the front; this resets those too. The front's
        sub-cell position is kept.
        """
        tiles = _kernels.grow_band(self._tiles, self._flags, self._rings, self._mark)
        if tiles.shape[0]:
            self._reinit(tiles, 0.0)
            _kernels.active_tiles(self.phi, tiles, self.width, self._flags)
            self._tiles = tiles
            self._vtk_phi.Modified()

    def advance(
        self, duration: float, on_step: Callable[[Simulation], object] | None = None
    ) -> int:
        """Advance by ``duration`` seconds in CFL-limited steps, ending exactly there.

        The steps left are kept equal (the remaining time divided by the number of
        stable steps it needs), so that how a run is cut into calls does not leave
        slivers of steps that a single call would not take.

        Parameters
        ----------
        duration : float
            Seconds to simulate, >= 0.
        on_step : callable, optional
            Called as ``on_step(sim)`` after each step (progress bars, viewers, exporters).

        Returns
        -------
        int
            The number of steps taken.

        Raises
        ------
        SolverError
            For a bad ``duration`` or ``on_step`` (before any step), or when the CFL step
            would need more than ``solver._checks.MAX_STEPS`` (1,000,000) steps to finish.
        """
        duration = check_number(duration, "duration", 0.0, lo_open=False,
                                what="number of seconds")
        check_callable(on_step, "on_step")
        end = self.time + float(duration)
        n = 0
        while end - self.time > 1e-9 * max(1.0, abs(end)):
            left = end - self.time
            dt = self.stable_dt(left)
            check_steps(left, dt, self.time)
            dt = left / np.ceil(left / dt * (1.0 - 1e-9))
            self._step(dt)
            n += 1
            if end - self.time <= 1e-9 * max(1.0, abs(end)):
                self.time = end
            if on_step is not None:
                on_step(self)
        self.time = end
        return n

    def covered_area(self) -> float:
        """Return the area of phi <= 0 in m^2, with sub-cell accuracy.

        Each grid cell is clipped by the marching-squares interface of its four corner
        values (linear crossings on its edges), as :meth:`front` draws it.

        Returns
        -------
        float
            The covered area in m^2 (exact where phi is linear across a cell).
        """
        dx, dy = self.domain.spacing
        return float(covered_area(self.phi, dx, dy))

    def front(self) -> pv.PolyData:
        """Return the phi = 0 isoline.

        Returns
        -------
        pyvista.PolyData
            Lines in metres at z = 0 (no points when nothing is covered).
        """
        return self.domain.grid.contour([0.0], scalars="phi", method="contour")

    def velocity(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the last step's drift velocity, with the walls and the mats' projection.

        Returns
        -------
        ux, uy : ndarray (ny, nx)
            New arrays in m/s, valid near the front only (the narrow band); zero or
            stale elsewhere. Growth moves the front along its normal on top of it.
        """
        return self._ux.copy(), self._uy.copy()

    def __repr__(self) -> str:
        return (
            f"Simulation(t={self.time:g} s, steps={self.steps}, scheme={self.scheme!r}, "
            f"covered {self.covered_area():.6g} m^2)"
        )


def _tiles_window(tiles: np.ndarray, phi: np.ndarray, solid: np.ndarray
                  ) -> tuple[slice, slice]:
    """Return rows and columns that hold every patch (``_kernels.patches_window``)."""
    j0, j1, i0, i1 = _kernels.patches_window(tiles, phi, solid)
    return slice(j0, j1), slice(i0, i1)

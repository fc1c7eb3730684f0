"""One ensemble member: a run of the shared lake set-up with its perturbations.

:class:`MemberBase` holds what every member shares (the boundary grid, the start, growth,
drift and solver settings, the output times, the watch points): built once from the
scenario where the ensemble starts, and shipped once to each worker. :func:`run_member`
takes it and a member's :class:`~app.ensemble.perturb.Perturbation`, steps the solver to
each output time exactly as ``bloomfront run`` does, and returns a :class:`MemberResult` of
small arrays (the arrival map as float32, the covered masks packed as bits), so that
little crosses the network.

A member runs on :data:`MEMBER_THREADS` solver (numba) thread wherever it runs: a parallel
sum's order depends on the threads, so a member's bits would otherwise depend on the
machine; the members run side by side instead, one per worker.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from dataclasses import dataclass

import numba
import numpy as np

import solver
from app import forcing
from app.ensemble.perturb import Perturbation
from app.outputs.cover import CoverTracker

__all__ = [
    "MEMBER_THREADS",
    "MemberBase",
    "MemberResult",
    "Wind",
    "member_threads",
    "run_member",
    "warm_up",
]

#: Solver (numba) threads of one member, wherever it runs.
MEMBER_THREADS = 1


@contextlib.contextmanager
def member_threads() -> Iterator[None]:
    """Run the solver on :data:`MEMBER_THREADS` in this thread, then as before."""
    before = numba.get_num_threads()  # per thread in numba: a worker's task thread's own
    numba.set_num_threads(min(MEMBER_THREADS, numba.config.NUMBA_NUM_THREADS))
    try:
        yield
    finally:
        numba.set_num_threads(before)


@dataclass(frozen=True)
class Wind:
    """The wind that member perturbations change.

    Attributes
    ----------
    t : ndarray
        Seconds since the start of the samples (one sample for a constant wind).
    speed, from_deg : ndarray
        Wind speed (m/s) and the direction it blows from (degrees), one per sample.
    factor : float
        Drift speed as a fraction of the wind speed.
    deflection : float
        Degrees to the right of the wind's direction that the drift goes.
    """

    t: np.ndarray
    speed: np.ndarray
    from_deg: np.ndarray
    factor: float
    deflection: float = 0.0

    def drift(self, p: Perturbation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the perturbed drift's sample times and (ux, uy) at them, in m/s."""
        t = self.t if p.wind_t is None else p.wind_t
        speed = np.interp(t, self.t, self.speed) if p.wind_t is not None else self.speed
        from_deg = np.interp(t, self.t, self.from_deg) if p.wind_t is not None else self.from_deg
        speed = np.maximum(speed + p.speed_offset, 0.0)
        factor = self.factor if p.wind_factor is None else p.wind_factor
        ux, uy = forcing.towards_vector(
            factor * speed, from_deg + p.direction_offset + 180.0 + self.deflection
        )
        return np.atleast_1d(t), np.atleast_1d(ux), np.atleast_1d(uy)


class _SeriesDrift:
    """A drift series ``drift(t) -> (ux, uy)``, interpolated linearly, held at its ends."""

    def __init__(self, t: np.ndarray, ux: np.ndarray, uy: np.ndarray) -> None:
        self.t, self.ux, self.uy = t, ux, uy

    def __call__(self, t: float) -> tuple[float, float]:
        return float(np.interp(t, self.t, self.ux)), float(np.interp(t, self.t, self.uy))


@dataclass(frozen=True)
class MemberBase:
    """What every member of an ensemble shares.

    Attributes
    ----------
    solid : ndarray of bool (ny, nx)
        The boundary grid.
    spacing, origin : pair of float
        The grid's (dx, dy) and point [0, 0], in metres.
    phi0 : ndarray (ny, nx)
        The start's level set.
    growth : float or ndarray
        The unperturbed growth speed (m/s).
    drift : object
        The unperturbed drift argument of :class:`solver.Simulation`.
    settings : dict
        The solver's settings (cfl, reinit_every, scheme, walls, max_dt; max_dt None when
        unlimited).
    times : ndarray
        Output times in seconds.
    points_xy : ndarray (n, 2) or None
        Watch points in the grid's metres.
    wind : Wind or None
        The wind that perturbations change (None when the drift has none).
    """

    solid: np.ndarray
    spacing: tuple[float, float]
    origin: tuple[float, float]
    phi0: np.ndarray
    growth: float | np.ndarray
    drift: object
    settings: dict
    times: np.ndarray
    points_xy: np.ndarray | None = None
    wind: Wind | None = None

    def simulation(self, p: Perturbation) -> solver.Simulation:
        """Return the member's simulation at time 0."""
        domain = solver.Domain(self.solid, self.spacing, self.origin)  # one per member
        settings = dict(self.settings)
        drift = self.drift
        if p.wind_changed:
            t, ux, uy = self.wind.drift(p)
            if len(t) == 1:
                drift = (float(ux[0]), float(uy[0]))
            else:
                drift = _SeriesDrift(t, ux, uy)
                # half the time between samples, so that no sample is stepped over
                given = settings.get("max_dt") or np.inf
                settings["max_dt"] = min(given, 0.5 * float(np.min(np.diff(t))))
        growth = self.growth if p.growth_factor == 1.0 else self.growth * p.growth_factor
        phi0 = self.phi0 if p.start_offset == 0.0 else self.phi0 - p.start_offset
        return solver.Simulation(domain, phi0, growth=growth, drift=drift, **settings)


@dataclass(frozen=True)
class MemberResult:
    """What a member returns.

    Attributes
    ----------
    member : int
        The member's number.
    arrival : ndarray float32 (ny, nx)
        Seconds of first cover (``inf`` where never).
    covered : ndarray uint8 (nt, nbytes)
        Water covered (phi <= 0) at each output time, ``np.packbits`` of the raveled grid.
    areas : ndarray (nt,)
        Covered area in m^2 at each output time.
    first : ndarray (npoints,)
        Seconds at which each watch point was first covered (``inf`` where never).
    """

    member: int
    arrival: np.ndarray
    covered: np.ndarray
    areas: np.ndarray
    first: np.ndarray

    def covered_at(self, index: int, shape: tuple[int, int]) -> np.ndarray:
        """Return the covered mask (ny, nx) at output time ``index``."""
        count = shape[0] * shape[1]
        return np.unpackbits(self.covered[index], count=count).reshape(shape).astype(bool)


def run_member(base: MemberBase, perturbation: Perturbation) -> MemberResult:
    """Run one member to the last output time, on :data:`MEMBER_THREADS` solver thread.

    Parameters
    ----------
    base : MemberBase
        The shared set-up.
    perturbation : Perturbation
        The member's changes.

    Returns
    -------
    MemberResult
        Its arrival map, covered masks, areas and watch points' first arrivals.

    Raises
    ------
    solver.SolverError
        When the solver refuses the member's values.
    """
    with member_threads():
        return _run_member(base, perturbation)


def _run_member(base: MemberBase, perturbation: Perturbation) -> MemberResult:
    sim = base.simulation(perturbation)
    tracker = None
    if base.points_xy is not None:
        tracker = CoverTracker(sim, base.points_xy[:, 0], base.points_xy[:, 1])
    on_step = None if tracker is None else tracker.update
    water = ~base.solid
    areas, covered = [], []
    for t in base.times:
        if t > sim.time:  # the steps of bloomfront run: advanced output time by output time
            sim.advance(float(t - sim.time), on_step=on_step)
        areas.append(sim.covered_area())
        covered.append(np.packbits(((sim.phi <= 0) & water).ravel()))
    return MemberResult(
        member=perturbation.member,
        arrival=np.asarray(sim.arrival, dtype=np.float32),
        covered=np.stack(covered),
        areas=np.array(areas),
        first=np.zeros(0) if tracker is None else tracker.first.copy(),
    )


def warm_up(settings: dict) -> None:
    """Load the solver's compiled kernels in this process: a tiny run with these settings.

    Parameters
    ----------
    settings : dict
        The solver's settings (:attr:`MemberBase.settings`).
    """
    solid = np.zeros((12, 12), dtype=bool)
    domain = solver.Domain(solid, 10.0)
    phi0 = solver.seeds_to_phi(domain, [(55.0, 55.0, 20.0)])
    sim = solver.Simulation(domain, phi0, growth=0.01, drift=(0.01, 0.0), **settings)
    with member_threads():
        sim.advance(60.0)

"""Each member's perturbations, drawn from ``numpy.random.SeedSequence(seed)``.

Member ``k`` takes the ``k``-th child of ``SeedSequence(seed).spawn(members)``, and that
child is spawned again into one stream per perturbation, so that switching one perturbation
on does not change the draws of the others. Member 0 is always the unperturbed run. The
draws are made where the ensemble is started, never on a worker: the members' numbers do
not depend on how many workers run them, or where.

- ``wind_speed_sd``: an offset added to the wind speed (the speed kept >= 0);
- ``wind_direction_sd``: an offset (degrees) added to the wind's direction;
- with ``wind_correlation``, both offsets are red noise along the run instead (an AR(1)
  series with that correlation time, on the station's sample times or, for a constant wind,
  on a regular axis of a quarter of the correlation time);
- ``wind_factor = [lo, hi]``: a wind factor drawn uniformly from the range;
- ``growth_sd`` (percent): the growth speed times ``max(0, 1 + growth_sd / 100 * z)``;
- ``start_map_dilate_sd``: the start's patches grown by a distance ``d`` (shrunk when
  ``d < 0``), ``phi0 - d`` of the start's signed distance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.scenario import EnsembleSpec

__all__ = ["MAX_SERIES_SAMPLES", "Perturbation", "draw_perturbations", "red_noise", "wind_axis"]

#: Most samples of a red-noise wind series drawn for a constant wind.
MAX_SERIES_SAMPLES = 2000


@dataclass(frozen=True)
class Perturbation:
    """What one member changes from the unperturbed run.

    Attributes
    ----------
    member : int
        The member's number (0 is the unperturbed run).
    speed_offset, direction_offset : float or ndarray
        Added to the wind speed (m/s) and direction (degrees); arrays along ``wind_t``.
    wind_t : ndarray or None
        Seconds since the start of the offsets' samples (None: constant offsets).
    wind_factor : float or None
        The member's wind factor (None: the scenario's).
    growth_factor : float
        Factor on the growth speed.
    start_offset : float
        Metres by which the start's patches grow (negative: shrink).
    """

    member: int
    speed_offset: float | np.ndarray = 0.0
    direction_offset: float | np.ndarray = 0.0
    wind_t: np.ndarray | None = None
    wind_factor: float | None = None
    growth_factor: float = 1.0
    start_offset: float = 0.0

    @property
    def wind_changed(self) -> bool:
        """Whether the member's wind differs from the scenario's."""
        return (
            self.wind_factor is not None
            or bool(np.any(self.speed_offset))
            or bool(np.any(self.direction_offset))
        )


def wind_axis(duration: float, correlation: float) -> np.ndarray:
    """Return the sample times (s) of a red-noise series for a constant wind.

    Parameters
    ----------
    duration : float
        The run's length in seconds.
    correlation : float
        The correlation time in seconds; samples are a quarter of it apart (at most
        :data:`MAX_SERIES_SAMPLES` over the run).

    Returns
    -------
    ndarray
        Increasing times from 0 to at least ``duration``.
    """
    step = max(correlation / 4.0, duration / (MAX_SERIES_SAMPLES - 1))
    count = int(np.ceil(duration / step - 1e-9)) + 1
    return step * np.arange(count)


def red_noise(rng: np.random.Generator, t: np.ndarray, sd: float, correlation: float):
    """Return an AR(1) series of standard deviation ``sd`` and correlation time ``correlation``.

    Parameters
    ----------
    rng : numpy.random.Generator
        The stream to draw from.
    t : ndarray
        Increasing sample times in seconds (spacing may vary).
    sd : float
        Standard deviation of every sample.
    correlation : float
        Seconds over which the correlation falls to 1/e.

    Returns
    -------
    ndarray
        One value per time; stationary (the first sample is drawn at full ``sd``).
    """
    z = rng.standard_normal(len(t))
    out = np.empty(len(t))
    out[0] = sd * z[0]
    a = np.exp(-np.diff(t) / correlation)
    for k in range(1, len(t)):
        out[k] = a[k - 1] * out[k - 1] + sd * np.sqrt(1.0 - a[k - 1] ** 2) * z[k]
    return out


def draw_perturbations(
    spec: EnsembleSpec,
    *,
    members: int | None = None,
    series_t: np.ndarray | None = None,
) -> list[Perturbation]:
    """Return every member's perturbations.

    Parameters
    ----------
    spec : EnsembleSpec
        The ``[ensemble]`` section.
    members : int, optional
        How many members (default ``spec.members``).
    series_t : ndarray, optional
        Sample times (s) of red-noise wind offsets, with ``spec.wind_correlation``: the
        station's times, or :func:`wind_axis` for a constant wind.

    Returns
    -------
    list of Perturbation
        One per member, member 0 unperturbed.
    """
    count = spec.members if members is None else int(members)
    children = np.random.SeedSequence(spec.seed).spawn(count)
    out = [Perturbation(0)]
    red = spec.wind_correlation is not None and series_t is not None
    for k in range(1, count):
        speed, direction, factor, growth, start = (
            np.random.default_rng(s) for s in children[k].spawn(5)
        )
        kw: dict = {}
        if spec.wind_speed_sd > 0 or spec.wind_direction_sd > 0:
            if red:
                kw["wind_t"] = np.asarray(series_t, dtype=float)
                kw["speed_offset"] = red_noise(
                    speed, kw["wind_t"], spec.wind_speed_sd, spec.wind_correlation
                )
                kw["direction_offset"] = red_noise(
                    direction, kw["wind_t"], spec.wind_direction_sd, spec.wind_correlation
                )
            else:
                kw["speed_offset"] = spec.wind_speed_sd * float(speed.standard_normal())
                kw["direction_offset"] = spec.wind_direction_sd * float(
                    direction.standard_normal()
                )
        if spec.wind_factor is not None:
            kw["wind_factor"] = float(factor.uniform(*spec.wind_factor))
        if spec.growth_sd > 0:
            kw["growth_factor"] = max(0.0, 1.0 + spec.growth_sd / 100.0 * growth.standard_normal())
        if spec.start_map_dilate_sd > 0:
            kw["start_offset"] = spec.start_map_dilate_sd * float(start.standard_normal())
        out.append(Perturbation(k, **kw))
    return out

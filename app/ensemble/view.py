"""An ensemble's probability of cover in the viewer (``bloomfront view --ensemble DIR``).

:class:`EnsembleView` reads an ensemble folder's ``probability.nc`` and ``ensemble.json``,
checks that they belong to the case the viewer shows (the same grid and output times: the
user gives the scenario and the options the ensemble was run with) and hands the
probability at each output time to the scene, drawn as the ensemble's frames draw it.
"""

from __future__ import annotations

import json
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import xarray as xr

from app import units
from app.ensemble.outputs import ENSEMBLE_JSON, show_probability
from app.errors import AppError

if TYPE_CHECKING:
    from app.case import Case
    from app.scene import Scene

__all__ = ["EnsembleView"]

#: Metres (as a share of the spacing) by which the grids' points may differ in the files.
_GRID_TOLERANCE = 1e-6
#: Seconds by which output times may differ.
_TIME_TOLERANCE_S = 1e-3


class EnsembleView:
    """An ensemble folder's P(covered) per output time, for the viewer.

    Parameters
    ----------
    folder : str or pathlib.Path
        The output folder of ``bloomfront ensemble`` (``ensemble.json``, ``probability.nc``).

    Attributes
    ----------
    folder : pathlib.Path
        The folder.
    start : datetime
        The ensemble's time 0.
    times : numpy.ndarray
        Its output times in seconds.
    x, y : numpy.ndarray
        Its grid's point coordinates in the lake's projection (m).

    Raises
    ------
    AppError
        When ``folder`` is not an ensemble folder, or its files cannot be read.
    """

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        fix = "give the --out folder of a 'bloomfront ensemble' run"
        described, nc = self.folder / ENSEMBLE_JSON, self.folder / "probability.nc"
        if not described.is_file() or not nc.is_file():
            missing = ENSEMBLE_JSON if not described.is_file() else "probability.nc"
            raise AppError(f"{str(self.folder)!r} is not an ensemble folder (no {missing}); {fix}")
        try:
            doc = json.loads(described.read_text(encoding="utf-8"))
            if doc.get("format") != "bloomfront-ensemble":
                raise ValueError(f"format {doc.get('format')!r}")
            self.start = datetime.fromisoformat(doc["start"])
            # seconds since the start as written (CF's numbers, not decoded dates)
            with xr.open_dataset(nc, decode_times=False) as ds:
                self.times = np.asarray(ds["time"].values, dtype=float)
                self.x = np.asarray(ds["x"].values, dtype=float)
                self.y = np.asarray(ds["y"].values, dtype=float)
                self._probability = np.asarray(
                    ds["probability"].transpose("time", "y", "x").values, dtype=np.float32
                )
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as error:
            text = " ".join(str(error).split())
            raise AppError(
                f"{str(self.folder)!r} is not a readable ensemble folder ({text}); {fix}"
            ) from None

    def check(self, case: Case) -> EnsembleView:
        """Check that the ensemble was run on ``case``'s grid and output times.

        Parameters
        ----------
        case : Case
            The case the viewer shows.

        Returns
        -------
        EnsembleView
            Itself, checked.

        Raises
        ------
        AppError
            When the grids or the output times differ, naming both.
        """
        domain = case.domain
        ny, nx = domain.shape
        (dx, dy), (ox, oy) = domain.spacing, domain.origin
        x, y = ox + dx * np.arange(nx), oy + dy * np.arange(ny)
        same_grid = (
            self.x.shape == x.shape
            and self.y.shape == y.shape
            and np.allclose(self.x, x, rtol=0.0, atol=_GRID_TOLERANCE * dx)
            and np.allclose(self.y, y, rtol=0.0, atol=_GRID_TOLERANCE * dy)
        )
        if not same_grid:
            theirs = f"{len(self.x)} x {len(self.y)} points of {_spacing(self.x)} m"
            raise AppError(
                f"{str(self.folder)!r} was run on another grid ({theirs}) than this "
                f"scenario's ({nx} x {ny} points of {dx:.1f} m): give the scenario and "
                "--cells it was run with"
            )
        times = np.asarray(case.output_times, dtype=float)
        same_times = (
            self.start == case.start
            and self.times.shape == times.shape
            and np.allclose(self.times, times, rtol=0.0, atol=_TIME_TOLERANCE_S)
        )
        if not same_times:
            raise AppError(
                f"{str(self.folder)!r} has other output times ({_times(self.start, self.times)})"
                f" than this scenario ({_times(case.start, times)}): give the scenario and "
                "--duration and --frames it was run with"
            )
        return self

    def probability_at(self, index: int) -> np.ndarray:
        """Return P(covered) (ny, nx) at output time ``index``, NaN on land."""
        return self._probability[index]

    def show(self, scene: Scene, index: int) -> None:
        """Draw the probability at output time ``index`` into ``scene``."""
        show_probability(scene, self.probability_at(index))


def _spacing(coords: np.ndarray) -> str:
    return f"{abs(float(coords[1] - coords[0])):.1f}" if coords.size > 1 else "?"


def _times(start: datetime, times: np.ndarray) -> str:
    if times.size == 0:
        return "none"
    return (
        f"{times.size} from {start:%Y-%m-%d %H:%M} to +{units.format_duration(float(times[-1]))}"
    )

"""The drift as arrows over the water (``render.drift_arrows``), with a key.

A quiver layer as an oceanographer's current map draws one: an arrow at every node of a
regular subsample of the lake grid's water (about :data:`ARROWS_ACROSS` along the longer
side, none so near the shore that an arrow would reach the land), pointing where the drift
(currents plus the wind's share, as the solver gets it: :attr:`app.case.Case.drift`)
carries the water at the frame's time, centred on its node and as long as the speed times
one scale for the whole run. The scale makes the run's fastest drift at these nodes
:data:`LONGEST` of the arrows' spacing. The key, in the lower right corner, is the arrow of
a round speed (1, 2 or 5 times a power of ten, at most the fastest) pointing east, drawn as
long as that arrow is on the map at the camera's focal point, like the scale bar; it is
placed again before every render, so it follows the camera.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pyvista as pv
from scipy import ndimage

from app.render.furniture import (
    INK_RGB,
    PAPER_RGB,
    _polygons,
    _shape_actor,
    ground_to_display,
    nice_length,
)

if TYPE_CHECKING:
    from app.case import Case

__all__ = [
    "ARROWS_ACROSS",
    "ARROW_RGB",
    "LONGEST",
    "DriftArrows",
    "arrow_outlines",
    "speed_label",
]

#: Arrows along the grid's longer side.
ARROWS_ACROSS = 18
#: Length of the run's fastest arrow, in arrow spacings (the rest is the gap between them).
LONGEST = 0.8
#: Arrows' colour: dark, to read over the water, the bloom and the key's paper alike.
ARROW_RGB = (0.06, 0.06, 0.08)
#: Times, evenly over the run, at which a drift that changes in time is sampled for the
#: run's fastest drift.
_SPEED_SAMPLES = 25
# Shaft half-width as a share of the arrows' spacing; the head is 3.5 times as wide as the
# shaft and 6 shaft half-widths long (shorter arrows get a smaller head, in proportion).
_SHAFT = 0.03
_HEAD_WIDTH, _HEAD_LENGTH = 3.5, 6.0


def speed_label(speed: float) -> str:
    """Write a speed in m/s as a key does: ``"10 cm/s"``, ``"2 m/s"``, ``"5 mm/s"``."""
    if speed >= 1.0:
        return f"{speed:g} m/s"
    if speed >= 0.01:
        return f"{round(speed * 100, 6):g} cm/s"
    return f"{round(speed * 1000, 6):g} mm/s"


def arrow_outlines(
    centres: np.ndarray, vectors: np.ndarray, half_width: float
) -> tuple[np.ndarray, np.ndarray]:
    """Outline arrows centred on ``centres`` (m, 2) along ``vectors`` (m, 2), tail to tip.

    Parameters
    ----------
    centres : numpy.ndarray
        (m, 2) middle points of the arrows.
    vectors : numpy.ndarray
        (m, 2) each arrow from its tail to its tip (non-zero).
    half_width : float
        The shaft's half-width, in the same units.

    Returns
    -------
    shafts : numpy.ndarray
        (m, 4, 2) corners of each shaft (a quad).
    heads : numpy.ndarray
        (m, 3, 2) corners of each head (a triangle: its tip first).
    """
    centres = np.asarray(centres, dtype=float).reshape(-1, 2)
    vectors = np.asarray(vectors, dtype=float).reshape(-1, 2)
    length = np.hypot(vectors[:, 0], vectors[:, 1])[:, None]
    u = vectors / length
    n = np.column_stack([-u[:, 1], u[:, 0]])
    head = np.minimum(_HEAD_LENGTH * half_width, length)
    shaft = half_width * head / (_HEAD_LENGTH * half_width)
    wide = _HEAD_WIDTH * shaft
    tail, tip = centres - 0.5 * vectors, centres + 0.5 * vectors
    neck = tip - head * u
    shafts = np.stack([tail - shaft * n, neck - shaft * n, neck + shaft * n, tail + shaft * n], 1)
    heads = np.stack([tip, neck + wide * n, neck - wide * n], 1)
    return shafts, heads


def _drift_now(drift: object, t: float, shape: tuple[int, int]) -> tuple[np.ndarray, ...]:
    """Return the drift (ux, uy) at time ``t``, each broadcast to the grid's ``shape``."""
    ux, uy = drift(float(t)) if callable(drift) else drift
    return tuple(np.broadcast_to(np.asarray(c, dtype=float), shape) for c in (ux, uy))


class DriftArrows:
    """Arrows of the drift on a subsample of the water, and their key.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The scene's plotter.
    case : Case
        Its domain, ``drift`` and output times.
    z : float
        Height at which the arrows are drawn (over the bloom, under the front).
    bottom : float, optional
        Fraction of the window's height left free at the bottom (the viewer's status line).
    panel : float, optional
        Fraction of the window's width on the right kept free (the viewer's side panel).

    Attributes
    ----------
    centres : numpy.ndarray
        (m, 2) the arrows' nodes (east, north metres), water nodes of the subsample.
    spacing : float
        Metres between neighbouring arrows.
    scale : float
        Seconds: an arrow is ``scale * speed`` metres long (0 when nothing drifts).
    vectors : numpy.ndarray
        (m, 2) the drift (m/s) at each arrow's node, as last drawn.
    mesh : pyvista.PolyData
        The arrows as drawn (a quad and a triangle each; updated in place).
    key_speed : float
        The key's round speed in m/s (0 when nothing drifts).
    key_label : str
        The key's text ("drift 10 cm/s").
    key_px : float
        The key arrow's length in pixels as last drawn.
    key_ends : tuple of tuple of float or None
        The key arrow's tail and tip, in pixels from the lower left corner (None when
        nothing drifts).
    """

    def __init__(
        self,
        plotter: pv.Plotter,
        case: Case,
        z: float,
        *,
        bottom: float = 0.0,
        panel: float = 0.0,
    ) -> None:
        self.plotter, self.case = plotter, case
        self.renderer = plotter.renderer
        self._z, self._bottom, self._panel = float(z), float(bottom), float(panel)
        domain = case.domain
        solid = np.asarray(domain.solid, dtype=bool)
        ny, nx = solid.shape
        dx, dy = domain.spacing
        step = max(1, int(round(max(nx, ny) / ARROWS_ACROSS)))
        self.spacing = step * min(dx, dy)
        rows = np.arange(step // 2, ny, step)
        cols = np.arange(step // 2, nx, step)
        jj, ii = np.meshgrid(rows, cols, indexing="ij")
        # half the longest arrow from land, so that none reaches it
        clearance = ndimage.distance_transform_edt(~solid, sampling=(dy, dx))
        water = clearance[jj, ii] >= 0.5 * LONGEST * self.spacing
        self._nodes = (jj[water], ii[water])
        x, y = domain.coordinates()
        self.centres = np.column_stack([x[self._nodes[1]], y[self._nodes[0]]])
        fastest = self._fastest()
        self.scale = LONGEST * self.spacing / fastest if fastest > 0 else 0.0
        self.key_speed = nice_length(fastest) if fastest > 0 else 0.0
        self.key_label = f"drift {speed_label(self.key_speed)}" if fastest > 0 else "drift: none"
        self.key_px = 0.0
        self.key_ends = None
        self.vectors = np.zeros((len(self.centres), 2))
        self.mesh = pv.PolyData()
        plotter.add_mesh(
            self.mesh,
            color=ARROW_RGB,
            lighting=False,
            name="drift arrows",
            reset_camera=False,
            pickable=False,
        )
        self._key, _ = _shape_actor(plotter, "drift arrows key")
        self._label = plotter.add_text("", position=(0, 0), color=INK_RGB, name="drift key label")
        self._font = max(8, int(round(case.render.size[1] / 60)))
        self._label.prop.font_size = self._font
        self._label.prop.justification_horizontal = "right"
        self._label.prop.justification_vertical = "center"
        self.renderer.AddObserver("StartEvent", lambda *_: self._place_key())

    def _at_nodes(self, t: float) -> np.ndarray:
        ux, uy = _drift_now(self.case.drift, t, self.case.domain.shape)
        return np.column_stack([ux[self._nodes], uy[self._nodes]])

    def _fastest(self) -> float:
        """Return the fastest drift at the arrows' nodes over the run (m/s)."""
        if len(self.centres) == 0:
            return 0.0
        # the same times whatever the output schedule, so that the arrows' scale is too
        end = float(self.case.output_times[-1])
        times = np.linspace(0.0, end, _SPEED_SAMPLES) if callable(self.case.drift) else [0.0]
        return max(float(np.hypot(*self._at_nodes(t).T).max(initial=0.0)) for t in times)

    def update(self, time: float) -> None:
        """Draw the drift at ``time`` (seconds since the start), in place."""
        self.vectors = self._at_nodes(time) if len(self.centres) else self.vectors
        arrows = self.vectors * self.scale
        moving = np.hypot(arrows[:, 0], arrows[:, 1]) > 1e-3 * self.spacing
        if not moving.any():
            self.mesh.copy_from(pv.PolyData())
            return
        shafts, heads = arrow_outlines(self.centres[moving], arrows[moving], _SHAFT * self.spacing)
        m = len(shafts)
        corners = np.concatenate([shafts, heads], axis=1).reshape(-1, 2)  # 7 a arrow
        start = 7 * np.arange(m)[:, None]
        faces = np.hstack(
            [
                np.full((m, 1), 4),
                start + np.arange(4),
                np.full((m, 1), 3),
                start + 4 + np.arange(3),
            ]
        )
        points = np.column_stack([corners, np.full(len(corners), self._z)])
        self.mesh.copy_from(pv.PolyData(points, faces=faces.ravel()))

    def _place_key(self) -> None:
        width, height = self.renderer.GetSize()
        if width <= 0 or height <= 0:
            return
        unit = max(6.0, height / 48.0)
        east = np.array(ground_to_display(self.renderer, (1.0, 0.0)))
        px_per_m = float(np.hypot(*east))
        self.key_px = self.key_speed * self.scale * px_per_m
        right = (1.0 - self._panel) * width - 0.012 * width
        middle = self._bottom * height + 0.065 * height
        text_w = 0.5 * self._font * len(self.key_label)
        box_w = max(self.key_px, text_w) + 2 * unit
        box = np.array(
            [
                [right - box_w, middle - 0.9 * unit],
                [right, middle - 0.9 * unit],
                [right, middle + 2.3 * unit],
                [right - box_w, middle + 2.3 * unit],
            ]
        )
        parts = [(box, PAPER_RGB)]
        if self.key_px > 0 and px_per_m > 0:
            u = east / px_per_m
            centre = np.array([right - unit - 0.5 * max(self.key_px, text_w), middle])
            shafts, heads = arrow_outlines(
                centre[None], self.key_px * u[None], _SHAFT * self.spacing * px_per_m
            )
            parts += [(shafts[0], ARROW_RGB), (heads[0], ARROW_RGB)]
            half = 0.5 * self.key_px * u
            self.key_ends = (tuple(centre - half), tuple(centre + half))
        self._key.copy_from(_polygons(parts))
        self._label.input = self.key_label
        self._label.position = (right - unit, middle + 1.35 * unit)

"""The drift arrow layer (``render.drift_arrows``): numbers, then pixels."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_render import DX, NX, NY, make_case

import solver
from app.render.arrows import ARROW_RGB, ARROWS_ACROSS, LONGEST, arrow_outlines, speed_label
from app.scenario import RenderSpec
from app.scene import Scene

pytestmark = pytest.mark.plotting

EAST = (0.1, 0.0)  # m/s: 10 cm/s east
SIZE = (640, 480)


def arrow_case(drift=EAST, **render):
    case = make_case(radius=None)
    sim = solver.Simulation(case.domain, case.simulation.phi, drift=drift)
    options = dict(size=SIZE, camera="top", front=False, drift_arrows=True, **render)
    return dataclasses.replace(case, simulation=sim, drift=drift, render=RenderSpec(**options))


def tips_and_tails(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """Each drawn arrow's tail (the shaft's back edge's middle) and tip, (m, 2) each."""
    points = np.asarray(scene.arrows.mesh.points)[:, :2].reshape(-1, 7, 2)
    return 0.5 * (points[:, 0] + points[:, 3]), points[:, 4]


def display(scene: Scene, x: float, y: float, height: int) -> tuple[int, int]:
    renderer = scene.plotter.renderer
    renderer.SetWorldPoint(x, y, 0.0, 1.0)
    renderer.WorldToDisplay()
    px, py, _ = renderer.GetDisplayPoint()
    return height - 1 - int(round(py)), int(round(px))


def dark(shot: np.ndarray) -> np.ndarray:
    """Pixels of the arrows' colour (they are darker than water, bloom and paper)."""
    ink = np.asarray(ARROW_RGB) * 255
    return np.abs(shot.astype(float) - ink).max(axis=2) < 40


# -- numbers ----------------------------------------------------------------------------------


def test_arrows_sit_on_water_on_a_regular_subsample_and_point_east():
    with Scene(arrow_case()) as scene:
        arrows = scene.arrows
        step = round(max(NX, NY) / ARROWS_ACROSS)
        assert arrows.spacing == pytest.approx(step * DX)
        i = np.round(arrows.centres[:, 0] / DX).astype(int)
        land = np.argwhere(scene.case.domain.solid) * DX  # (y, x) of land nodes
        near = np.hypot(*(land[None, :, ::-1] - arrows.centres[:, None, :]).transpose(2, 0, 1))
        assert near.min() >= 0.5 * LONGEST * arrows.spacing - 1e-6  # no arrow reaches land
        assert set(np.diff(np.unique(i))) == {step}
        assert np.allclose(arrows.vectors, EAST)
        tail, tip = tips_and_tails(scene)
        assert len(tip) == len(arrows.centres) > 20
        # the fastest drift (all of it here) is LONGEST spacings long, centred on its node
        assert np.allclose(tip - tail, [LONGEST * arrows.spacing, 0.0])
        assert np.allclose(0.5 * (tip + tail), arrows.centres)
        assert arrows.key_speed == pytest.approx(0.1) and arrows.key_label == "drift 10 cm/s"


def test_the_key_is_as_long_as_an_arrow_of_its_speed():
    with Scene(arrow_case(drift=(0.0, -0.13))) as scene:
        scene.screenshot()
        arrows = scene.arrows
        assert arrows.key_speed == pytest.approx(0.1)  # the round speed under 13 cm/s
        px_per_m = SIZE[1] / (2.0 * scene.plotter.camera.parallel_scale)  # top view
        assert arrows.key_px == pytest.approx(0.1 * arrows.scale * px_per_m, rel=1e-6)
        # the map's arrows of 13 cm/s are 1.3 keys long
        tail, tip = tips_and_tails(scene)
        assert np.allclose((tip - tail)[:, 1] * px_per_m, -1.3 * arrows.key_px)


def test_arrows_follow_a_drift_that_turns_and_a_gridded_drift():
    def turning(t):
        return (0.1, 0.0) if t < 2000.0 else (0.0, 0.1)

    with Scene(arrow_case(drift=turning)) as scene:
        tail, tip = tips_and_tails(scene)
        assert np.all(tip[:, 0] > tail[:, 0]) and np.allclose(tip[:, 1], tail[:, 1])
        scene.update(time=3000.0)
        tail, tip = tips_and_tails(scene)
        assert np.all(tip[:, 1] > tail[:, 1]) and np.allclose(tip[:, 0], tail[:, 0])
        assert np.allclose(scene.arrows.vectors, (0.0, 0.1))
    x = np.arange(NX) * DX
    ux = np.broadcast_to(0.2 * x / x.max(), (NY, NX)).copy()  # faster to the east
    with Scene(arrow_case(drift=(ux, np.zeros((NY, NX))))) as scene:
        arrows = scene.arrows
        i = np.round(arrows.centres[:, 0] / DX).astype(int)
        assert np.allclose(arrows.vectors[:, 0], ux[0, i])
        tail, tip = tips_and_tails(scene)
        moving = arrows.vectors[:, 0] * arrows.scale > 1e-3 * arrows.spacing
        assert np.allclose(tip[:, 0] - tail[:, 0], (arrows.vectors[moving, 0] * arrows.scale))


def test_the_arrows_scale_does_not_follow_the_output_schedule():
    def gust(t):  # fastest at 1300 s, between the outputs of a 5-frame run
        return (0.02 + 0.1 * np.exp(-(((t - 1300.0) / 400.0) ** 2)), 0.0)

    scales = []
    for frames in (5, 101):
        case = arrow_case(drift=gust)
        case = dataclasses.replace(case, output_times=np.linspace(0.0, 4000.0, frames))
        with Scene(case) as scene:
            scales.append((scene.arrows.scale, scene.arrows.key_speed))
    assert scales[0] == pytest.approx(scales[1], rel=1e-12)


def test_no_arrows_by_default_and_none_without_drift():
    with Scene(dataclasses.replace(make_case(), render=RenderSpec(size=(160, 120)))) as scene:
        assert scene.arrows is None and "drift arrows" not in scene.plotter.actors
    with Scene(arrow_case(drift=(0.0, 0.0))) as scene:
        assert scene.arrows.mesh.n_points == 0 and scene.arrows.key_label == "drift: none"


def test_speed_labels_and_outlines():
    assert speed_label(0.1) == "10 cm/s" and speed_label(2.0) == "2 m/s"
    assert speed_label(0.005) == "5 mm/s" and speed_label(0.02) == "2 cm/s"
    shafts, heads = arrow_outlines(np.array([[0.0, 0.0]]), np.array([[10.0, 0.0]]), 0.5)
    assert heads[0, 0] == pytest.approx((5.0, 0.0))  # the tip
    assert shafts[0, :, 0].min() == pytest.approx(-5.0)
    assert np.ptp(heads[0, :, 1]) > np.ptp(shafts[0, :, 1])  # the head is wider


# -- pixels ---------------------------------------------------------------------------------


def test_arrow_pixels_extend_east_with_the_head_east():
    with Scene(arrow_case(furniture=False)) as scene:
        shot = scene.screenshot()
        arrows = scene.arrows
        ink = dark(shot)
        centre = arrows.centres[np.argmin(np.hypot(*(arrows.centres - (5000.0, 3700.0)).T))]
        row, col = display(scene, *centre, SIZE[1])
        half = int(0.5 * arrows.spacing * SIZE[1] / (2 * scene.plotter.camera.parallel_scale))
        window = ink[row - half : row + half, col - half : col + half]
        rows, cols = np.nonzero(window)
        assert cols.size > 20
        assert np.ptp(cols) > 3 * np.ptp(rows)  # long east-west, thin north-south
        east, west = cols > half, cols < half
        assert np.ptp(rows[east]) > np.ptp(rows[west])  # the wide head is at the east end
    plain = dict(size=SIZE, camera="top", front=False, furniture=False)
    with Scene(dataclasses.replace(arrow_case(), render=RenderSpec(**plain))) as none:
        ink = dark(none.screenshot())
        assert not ink[row - half : row + half, col - half : col + half].any()


def test_the_key_pixels_match_its_length():
    with Scene(arrow_case(furniture=False)) as scene:
        shot = scene.screenshot().astype(float)
        arrows = scene.arrows
        (x0, y0), (x1, y1) = arrows.key_ends
        assert y0 == pytest.approx(y1) and x1 - x0 == pytest.approx(arrows.key_px)
        assert arrows.key_px > 20
        row = SIZE[1] - 1 - int(round(y0))
        line = shot[row - 1 : row + 2].min(axis=0).max(axis=1)  # darkest of 3 rows, per column
        paper = 255 * 0.9
        inked = np.nonzero(line < paper)[0]
        inked = inked[(inked > x0 - 10) & (inked < x1 + 10)]
        # the key arrow's pixels run from its tail to its tip, on paper either side
        assert inked.min() == pytest.approx(x0, abs=2.5)
        assert inked.max() == pytest.approx(x1, abs=2.5)
        assert np.all(line[int(x0) + 2 : int(x1) - 2] < paper)
        assert np.all(line[int(x1) + 4 : int(x1) + 8] >= paper)

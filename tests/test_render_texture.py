"""The bloom's texture moves with a drifting patch instead of sliding under it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_render import CENTRE, DX, make_case

import solver
from app._texture import TILE, algae_rgb
from app.scene import Scene, carried

pytestmark = pytest.mark.plotting

DRIFT = (0.5, 0.25)  # m/s: 1000 m east and 500 m north in 2000 s


def drifting_case(drift=DRIFT):
    case = make_case()
    domain = case.domain
    sim = solver.Simulation(domain, solver.seeds_to_phi(domain, [(*CENTRE, 800.0)]), drift=drift)
    return dataclasses.replace(case, simulation=sim, drift=drift)


def texel(scene: Scene, x: float, y: float) -> np.ndarray:
    k = scene.bloom.upsample
    return scene.bloom.rgba[int(round(y / DX * k)), int(round(x / DX * k)), :3].astype(int)


def test_the_tile_repeats_seamlessly_and_shifts():
    rgb = (0.36, 0.62, 0.16)
    wide = algae_rgb((8, TILE + 8), rgb)
    assert np.array_equal(wide[:, TILE:], wide[:, :8])
    shifted = algae_rgb((8, 40), rgb, shift=(3, 5))
    assert np.array_equal(shifted[3:, 5:], algae_rgb((8, 40), rgb)[:-3, :-5])


def test_a_drifting_patch_carries_its_texture():
    with Scene(drifting_case()) as scene:
        before = texel(scene, *CENTRE)
        near = [texel(scene, CENTRE[0] + a, CENTRE[1] + b) for a, b in ((-300, 0), (0, 300))]
        scene.case.simulation.advance(2000.0)
        scene.update()
        x0, x1, y0, y1 = scene.front.bounds[:4]
        centre = ((x0 + x1) / 2, (y0 + y1) / 2)
        assert centre == pytest.approx((CENTRE[0] + 1000.0, CENTRE[1] + 500.0), abs=DX)
        # under the patch's new centre, the texture that was under its old one
        assert np.array_equal(texel(scene, CENTRE[0] + 1000.0, CENTRE[1] + 500.0), before)
        moved = [
            texel(scene, CENTRE[0] + 1000.0 + a, CENTRE[1] + 500.0 + b)
            for a, b in ((-300, 0), (0, 300))
        ]
        assert all(np.array_equal(m, n) for m, n in zip(moved, near, strict=True))
        assert not np.array_equal(texel(scene, *CENTRE), before)  # it did not stay put


def test_carried_integrates_a_drift_that_changes():
    case = drifting_case()
    assert carried(case, np.array([0.0, 2000.0])) == pytest.approx(
        np.array([[0.0, 0.0], [1000.0, 500.0]])
    )

    def gust(t: float):
        return (0.5 if t < 2000.0 else 0.0), 0.0

    changing = dataclasses.replace(case, drift=gust)
    east = carried(changing, np.array([4000.0]))[0, 0]
    assert east == pytest.approx(1000.0, rel=0.15)  # 0.5 m/s for 2000 s, then still

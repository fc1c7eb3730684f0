"""The bloom's look: a feathered edge, opacity following an observed index, a growth underlay."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_cli import assert_one_line_error
from test_cyan import BLOCK, WEAK, cyan_dn, inside, product_tif, scenario
from test_render import DX, NX, NY, make_case

import solver
from app._texture import DENSITY_FLOOR, FEATHER_CELLS, GROWN_DENSITY, BloomImage
from app.cli import main
from app.errors import ScenarioError
from app.scenario import RenderSpec
from app.scene import GROWTH_TITLE, WATER_RGB, Scene
from app.setup import build_case

pytestmark = pytest.mark.plotting

OPACITY = 0.8
RGB = (0.36, 0.62, 0.16)


def straight_front(shape=(20, 40), x0=2000.0):
    """phi = x - x0 on a 100 m grid: bloom west of x0, a signed distance in metres."""
    x = np.arange(shape[1]) * DX
    return np.broadcast_to(x - x0, shape).copy()


def image(feather=None, density=None, shape=(20, 40)):
    return BloomImage(
        np.zeros(shape, bool), (DX, DX), RGB, OPACITY, feather=feather, density=density
    )


def alpha_along_x(bloom: BloomImage, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """phi at the texels of one row, and their alpha in [0, 1]."""
    rgba = bloom.update(phi)
    row = rgba.shape[0] // 2
    return bloom.phi_at_texels(phi)[row], rgba[row, :, 3] / 255.0


# -- numbers: the texture array ---------------------------------------------------------


def test_alpha_ramps_from_zero_at_the_front_to_full_at_the_feather_width():
    bloom = image(feather=300.0)
    phi, alpha = alpha_along_x(bloom, straight_front())
    assert np.all(alpha[phi > 0] == 0)
    front = alpha[np.isclose(phi, 0.0)]
    assert front.size and np.all(front <= 1 / 255)  # ~0 on the front itself
    assert np.allclose(alpha[phi <= -300.0], OPACITY, atol=1 / 255)
    ramp = (phi < 0) & (phi > -300.0)
    assert np.allclose(alpha[ramp], OPACITY * -phi[ramp] / 300.0, atol=1.01 / 255)
    assert alpha[np.isclose(phi, -150.0)] == pytest.approx(OPACITY / 2, abs=1 / 255)


def test_feather_zero_is_a_hard_edge_and_the_default_is_two_cells():
    phi, alpha = alpha_along_x(image(feather=0.0), straight_front())
    assert np.allclose(alpha[phi <= 0], OPACITY, atol=1 / 255)
    assert np.all(alpha[phi > 0] == 0)
    default = image()
    assert default.feather == pytest.approx(FEATHER_CELLS * DX)
    phi, alpha = alpha_along_x(default, straight_front())
    assert np.allclose(alpha[phi <= -FEATHER_CELLS * DX], OPACITY, atol=1 / 255)
    assert alpha[np.isclose(phi, -DX)] == pytest.approx(OPACITY / 2, abs=1 / 255)


def test_alpha_follows_the_observed_density_and_a_default_beyond_it():
    shape = (20, 40)
    density = np.full(shape, np.nan)  # no observation: the east quarter
    density[:, :15] = 0.2
    density[:, 15:30] = 1.0
    bloom = image(feather=0.0, density=density)
    phi = straight_front(shape, x0=5000.0)  # the whole grid covered
    _, alpha = alpha_along_x(bloom, phi)
    k = bloom.upsample
    look = lambda d: OPACITY * (DENSITY_FLOOR + (1 - DENSITY_FLOOR) * d)  # noqa: E731
    assert alpha[5 * k] == pytest.approx(look(0.2), abs=1 / 255)
    assert alpha[20 * k] == pytest.approx(look(1.0), abs=1 / 255)
    assert alpha[36 * k] == pytest.approx(look(GROWN_DENSITY), abs=1 / 255)
    assert alpha[5 * k] < alpha[20 * k]


def test_the_density_moves_with_the_drift():
    shape = (20, 40)
    density = np.full(shape, np.nan)
    density[:, 5:10] = 1.0
    bloom = image(feather=0.0, density=density)
    phi = straight_front(shape, x0=5000.0)
    before = bloom.update(phi)[..., 3].copy()
    after = bloom.update(phi, drift=(1000.0, 0.0))[..., 3]  # 10 cells east
    k = bloom.upsample
    assert np.array_equal(after[:, 10 * k : 35 * k], before[:, 0 : 25 * k])
    assert np.all(after[:, 15 * k : 19 * k + 1] == np.ceil(OPACITY * 255 - 1e-9))
    assert not np.array_equal(after, before)


def test_bad_feather_and_density_are_refused():
    with pytest.raises(ValueError, match="feather"):
        image(feather=-1.0)
    with pytest.raises(ValueError, match="density has shape"):
        image(density=np.zeros((3, 3)))


# -- the observed density from a start map ----------------------------------------------


def test_a_cyan_start_keeps_its_index_as_density(tmp_path):
    product_tif(tmp_path / "cyan.tif", cyan_dn)
    spec = 'file = "cyan.tif"\nproduct = "cyan"\nmin_patch = "0 m"\n'
    case = build_case(scenario(tmp_path, spec))
    density = case.observed_density
    assert density is not None and density.shape == case.domain.shape
    x, y = case.domain.coordinates()
    lon, lat = case.projection.inverse(*np.meshgrid(x, y))
    # log CI between the lowest detection (DN 1) and the top (DN 249) is linear in DN
    strong = inside(lon, lat, (BLOCK[0] + 0.005, BLOCK[1] - 0.005, BLOCK[2] + 0.005, 31.045))
    weak = inside(lon, lat, (WEAK[0] + 0.005, WEAK[1] - 0.005, WEAK[2] + 0.005, 31.045))
    assert strong.sum() > 20 and weak.sum() > 20
    assert np.allclose(density[strong], (150 - 1) / 248, atol=1e-6)
    assert np.allclose(density[weak], (50 - 1) / 248, atol=1e-6)
    clear = inside(lon, lat, (120.005, 120.015, 31.005, 31.015))
    clouded = lat > 31.075
    assert clear.any() and clouded.any()
    assert np.isnan(density[clear]).all() and np.isnan(density[clouded]).all()


def test_an_index_geotiff_is_scaled_between_threshold_and_valid_top(tmp_path):
    def ndvi(lon, lat):
        return np.where(lon < 120.05, 0.5, 0.9) * inside(lon, lat, (120.02, 120.08, 31.02, 31.08))

    product_tif(tmp_path / "ndvi.tif", ndvi, dtype="float32")
    spec = 'file = "ndvi.tif"\nthreshold = 0.4\nvalid_range = [-1, 0.9]\nmin_patch = "0 m"\n'
    case = build_case(scenario(tmp_path, spec))
    x, y = case.domain.coordinates()
    lon, lat = case.projection.inverse(*np.meshgrid(x, y))
    density = case.observed_density
    west = inside(lon, lat, (120.025, 120.045, 31.025, 31.075))
    east = inside(lon, lat, (120.055, 120.075, 31.025, 31.075))
    assert west.sum() > 20 and east.sum() > 20
    assert np.allclose(density[west], (0.5 - 0.4) / 0.5)
    assert np.allclose(density[east], 1.0)
    assert np.isnan(density[inside(lon, lat, (120.0, 120.015, 31.0, 31.1))]).all()


def test_seeds_and_outlines_have_no_density(tmp_path):
    case = build_case(scenario(tmp_path, 'file = "lake.geojson"\nmin_patch = "0 m"\n'))
    assert case.observed_density is None


# -- pixels -------------------------------------------------------------------------------


def pixel_at(scene: Scene, x: float, y: float, shot: np.ndarray) -> np.ndarray:
    """The picture's colour (0..1) at ground point (x, y)."""
    renderer = scene.plotter.renderer
    renderer.SetWorldPoint(x, y, 0.0, 1.0)
    renderer.WorldToDisplay()
    px, py, _ = renderer.GetDisplayPoint()
    row, col = shot.shape[0] - 1 - int(round(py)), int(round(px))
    return shot[row - 1 : row + 2, col - 1 : col + 2].reshape(-1, 3).mean(axis=0) / 255.0


def plain(case, **render):
    options = dict(size=(320, 240), camera="top", furniture=False, front=False, **render)
    return dataclasses.replace(case, render=RenderSpec(**options))


def test_a_thin_observed_bloom_is_drawn_closer_to_the_water(tmp_path):
    """West half density 0.2, east half 1.0, under one patch covering both."""
    case = make_case(radius=None)
    phi0 = np.full((NY, NX), -30 * DX)
    density = np.where(np.arange(NX)[None, :] < NX // 2, 0.2, 1.0) * np.ones((NY, 1))
    sim = solver.Simulation(case.domain, phi0)
    case = plain(dataclasses.replace(case, simulation=sim, observed_density=density))
    with Scene(plain(make_case(radius=None))) as clear:
        water = pixel_at(clear, 30 * DX, 37 * DX, clear.screenshot())
    with Scene(case) as scene:
        shot = scene.screenshot()
        thin = pixel_at(scene, 30 * DX, 37 * DX, shot)
        thick = pixel_at(scene, 70 * DX, 37 * DX, shot)
    assert np.linalg.norm(thin - water) < np.linalg.norm(thick - water) - 0.1
    assert thick[1] > thick[2] and thick[1] > thin[1] - 0.05  # green where thick


def test_the_growth_underlay_follows_a_raster_of_two_values():
    case = make_case(radius=None)
    growth = np.where(np.arange(NX)[None, :] < NX // 2, 10.0, 30.0) / 3600.0 * np.ones((NY, 1))
    sim = solver.Simulation(case.domain, case.simulation.phi, growth=growth)
    case = plain(dataclasses.replace(case, simulation=sim, growth=growth), growth_underlay=True)
    with Scene(plain(make_case(radius=None))) as clear:
        water = pixel_at(clear, 30 * DX, 37 * DX, clear.screenshot())
    with Scene(case) as scene:
        layer = scene._layers[GROWTH_TITLE]
        assert layer.origin[2] < scene._lift  # under the bloom
        shown = np.asarray(layer.point_data[GROWTH_TITLE]).reshape(NY, NX)
        water_nodes = ~case.domain.solid
        assert np.allclose(shown[water_nodes], (growth * 3600.0)[water_nodes])
        actor = scene.plotter.actors[f"layer {GROWTH_TITLE}"]
        assert actor.mapper.scalar_range == pytest.approx((10.0, 30.0))
        assert GROWTH_TITLE in scene.plotter.scalar_bars
        table = actor.mapper.lookup_table
        shot = scene.screenshot()
        for x, value in ((30 * DX, 10.0), (70 * DX, 30.0)):
            rgb = np.array(table.map_value(value, opacity=False))
            expected = 0.85 * rgb + 0.15 * water
            got = pixel_at(scene, x, 37 * DX, shot)
            assert np.abs(got - expected).max() < 0.06, (value, got, expected)
    assert np.linalg.norm(water - np.array(WATER_RGB)) < 0.3


# -- scenario keys ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("body", "pattern"),
    [
        ('feather = "-5 m"', "render.feather = -5 m is out of range"),
        ('drift_arrows = "yes"', "render.drift_arrows = 'yes' is not true or false"),
        ("growth_underlay = 1", "render.growth_underlay = 1 is not true or false"),
    ],
)
def test_bad_render_keys_give_one_line(tmp_path, monkeypatch, capsys, body, pattern):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(
        f'duration = "1 h"\n[lake]\nlake_at = [120.2, 31.2]\n[render]\n{body}\n'
    )
    rc = main(["run", "s.toml", "--quiet"])
    assert rc == 1
    assert_one_line_error(capsys, rc, "s.toml", pattern)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_render_keys_are_read(tmp_path):
    from app.scenario import load_scenario

    (tmp_path / "s.toml").write_text(
        'duration = "1 h"\n[lake]\nlake_at = [120.2, 31.2]\n'
        '[render]\nfeather = "150 m"\ndrift_arrows = true\n'
    )
    options = load_scenario(tmp_path / "s.toml").render
    assert options.feather == pytest.approx(150.0) and options.drift_arrows
    assert RenderSpec().feather is None and not RenderSpec().drift_arrows
    assert not RenderSpec().growth_underlay


def test_a_growth_underlay_without_a_raster_is_refused(tmp_path):
    from app.scenario import load_scenario

    (tmp_path / "s.toml").write_text(
        'duration = "1 h"\n[lake]\nlake_at = [120.2, 31.2]\n[render]\ngrowth_underlay = true\n'
    )
    with pytest.raises(ScenarioError, match="growth_underlay = true draws the growth raster"):
        load_scenario(tmp_path / "s.toml")

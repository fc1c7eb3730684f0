"""Map furniture off-screen with OSMesa: numbers first (camera scale, arrows), then pixels."""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib

import numpy as np
import pytest
import xarray as xr
from test_render import make_case, to_pixels

from app.render.furniture import (
    GSHHG_CREDIT,
    OSM_CREDIT,
    compass_point,
    data_credits,
    elapsed,
    nice_length,
    wind_function,
)
from app.scenario import RenderSpec, parse_scenario
from app.scene import Scene
from app.setup import build_case

pytestmark = pytest.mark.plotting


def ink(image: np.ndarray) -> np.ndarray:
    """Pixels of the furniture's ink (near black, or anti-aliased against its grey)."""
    return image.max(axis=-1) < 90


def screen_direction(scene: Scene, east: float, north: float) -> np.ndarray:
    """Unit screen vector (x right, y up) of a ground direction at the focal point."""
    focal = np.array(scene.plotter.camera.focal_point)
    rows, cols = to_pixels(scene, np.array([focal, focal + 1000.0 * np.array([east, north, 0])]))
    d = np.array([cols[1] - cols[0], rows[0] - rows[1]], dtype=float)
    return d / np.hypot(*d)


def angle_between(a, b) -> float:
    return abs(math.degrees(math.atan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1])))


def test_elapsed_nice_length_and_compass():
    assert elapsed(30 * 3600) == "+1 d 06 h"
    assert elapsed(1980) == "+0 h 33 min"
    assert elapsed(23.6 * 3600) == "+1 d 00 h"
    assert [nice_length(m) for m in (0.7, 1.0, 3.9, 4999.0, 12000.0)] == [0.5, 1, 2, 2000, 10000]
    assert [compass_point(d) for d in (0, 225, 359, 92)] == ["N", "SW", "N", "E"]


def test_scale_bar_matches_the_top_camera(tmp_path):
    with Scene(make_case(size=(640, 480))) as scene:
        image = scene.screenshot()
        f = scene.furniture
        height = scene.plotter.window_size[1]
        per_pixel = 2.0 * scene.plotter.camera.parallel_scale / height
        assert f.scale_m / f.scale_px == pytest.approx(per_pixel, rel=0.05)
        assert 0.1 < f.scale_px / 640 <= 0.2  # a nice length of about a fifth of the width
        # the drawn bar: its longest run of ink-or-paper pixels in a row near the bottom
        # (grey: ink, paper and their anti-aliased blend, apart from the bluish sky)
        bar = np.ptp(image.astype(int), axis=-1) < 20
        runs = []
        for row in bar[int(0.85 * height) :]:
            edges = np.flatnonzero(np.diff(np.r_[0, row.astype(int), 0]))
            runs.append(int(np.max(edges[1::2] - edges[::2], initial=0)))
        assert max(runs) == pytest.approx(f.scale_px + 2, abs=3)  # a pixel of frame each side


def test_scale_bar_at_the_focal_point_in_an_oblique_view():
    with Scene(make_case(camera="oblique", size=(640, 480))) as scene:
        scene.screenshot()
        focal = np.array(scene.plotter.camera.focal_point)
        rows, cols = to_pixels(scene, np.array([focal, focal + [1000.0, 0.0, 0.0]]))
        px_per_m = math.hypot(rows[1] - rows[0], cols[1] - cols[0]) / 1000.0
        f = scene.furniture
        assert f.scale_px / f.scale_m == pytest.approx(px_per_m, rel=0.05)


def test_north_arrow_follows_the_camera():
    with Scene(make_case(size=(480, 360))) as scene:
        before = scene.screenshot()
        f = scene.furniture
        assert angle_between(f.north, (0.0, 1.0)) < 1.0  # top view: north up
        tip_up = f.north_tip
        scene.plotter.camera.roll += 60.0
        after = scene.screenshot()  # the furniture is placed again at the render
        assert angle_between(f.north, screen_direction(scene, 0.0, 1.0)) < 2.0
        assert angle_between(f.north, (0.0, 1.0)) == pytest.approx(60.0, abs=2.0)
        height = after.shape[0]
        for image, tip in ((before, tip_up), (after, f.north_tip)):
            # just inside the tip, on the arrow's axis: ink
            centre = np.array(f.north_centre)
            x, y = centre + 0.7 * (np.array(tip) - centre)
            patch = ink(image)[
                int(height - 1 - y) - 2 : int(height - 1 - y) + 3, int(x) - 2 : int(x) + 3
            ]
            assert patch.any()
        assert not np.array_equal(before, after)


def test_legend_names_what_is_drawn():
    from test_viewer_arrival import watched_case

    with Scene(watched_case()) as scene:
        box = scene.plotter.actors["furniture legend"]
        names = [box.GetEntryString(k) for k in range(box.GetNumberOfEntries())]
        assert names == ["bloom", "front", "water", "land", "watch point"]
    case = make_case()
    case = dataclasses.replace(case, render=RenderSpec(size=(320, 240), front=False))
    with Scene(case) as scene:
        box = scene.plotter.actors["furniture legend"]
        assert "front" not in [box.GetEntryString(k) for k in range(box.GetNumberOfEntries())]
        assert not scene.plotter.actors["front"].visibility
        assert scene.front.n_points > 0  # still computed, not drawn


def test_furniture_false_leaves_it_out():
    plain = dataclasses.replace(make_case(), render=RenderSpec(size=(320, 240), furniture=False))
    with Scene(plain) as scene, Scene(make_case()) as furnished:
        assert scene.furniture is None
        assert not [name for name in scene.plotter.actors if name.startswith("furniture")]
        assert ink(furnished.screenshot()).sum() > ink(scene.screenshot()).sum() + 100


LAKE = {  # a 7.7 x 5.6 km rectangle, tagged as OpenStreetMap data
    "type": "FeatureCollection",
    "features": [
        {
            "type": "Feature",
            "properties": {"name": "Test Lake", "source": "OpenStreetMap Overpass API"},
            "geometry": {
                "type": "Polygon",
                "coordinates": [
                    [[6.45, 46.40], [6.55, 46.40], [6.55, 46.45], [6.45, 46.45], [6.45, 46.40]]
                ],
            },
        }
    ],
}


def osm_scenario(tmp_path, lake=LAKE):
    (tmp_path / "lake.geojson").write_text(json.dumps(lake))
    # the wind from the north, then from the east an hour later
    (tmp_path / "w.csv").write_text(
        "time,speed,direction\n2024-07-01T06:00:00+02:00,4,0\n2024-07-01T07:00:00+02:00,8,90\n"
    )
    text = """
duration = "1 h"
[lake]
file = "lake.geojson"
[grid]
cells = 40
[terrain]
show = false
[[seeds]]
lon = 6.5
lat = 46.425
radius = "500 m"
[drift]
station = "w.csv"
[render]
size = "320x240"
camera = "top"
"""
    return parse_scenario(tomllib.loads(text), source="t.toml", base=tmp_path)


def test_an_osm_outline_is_credited_and_the_wind_arrow_turns_with_the_station(tmp_path):
    case = build_case(osm_scenario(tmp_path))
    assert case.credits[0] == OSM_CREDIT and "wind w.csv" in case.credits
    with Scene(case) as scene:
        f = scene.furniture
        assert "\u00a9 OpenStreetMap contributors" in f.credit
        assert scene.plotter.actors["furniture credit"].input == f.credit
        first = scene.screenshot()
        assert f.wind == pytest.approx((4.0, 0.0))
        assert angle_between(f.wind_screen, (0.0, -1.0)) < 1.0  # from the north: southward
        assert "4.0 m/s from N" in scene.plotter.actors["furniture wind label"].input
        scene.update(phi=case.simulation.phi, time=3600.0)
        second = scene.screenshot()
        assert f.wind == pytest.approx((8.0, 90.0))
        assert angle_between(f.wind_screen, (-1.0, 0.0)) < 1.0  # from the east: westward
        assert "8.0 m/s from E" in scene.plotter.actors["furniture wind label"].input
        assert not np.array_equal(first, second)


def test_other_outlines_are_credited_by_their_source(tmp_path):
    plain = json.loads(json.dumps(LAKE))
    plain["features"][0]["properties"] = {"name": "Test Lake"}
    assert data_credits(osm_scenario(tmp_path, plain))[0] == "lake outline lake.geojson"
    text = 'duration = "1 h"\n[lake]\nlake_at = [120.2, 31.2]\n'
    text += '[render]\ncredit = "bloom map GF-1 WFV"\n'
    builtin = parse_scenario(tomllib.loads(text), source="t.toml")
    assert data_credits(builtin) == (GSHHG_CREDIT, "bloom map GF-1 WFV")


def test_a_case_without_credits_or_wind_draws_neither():
    with Scene(make_case()) as scene:
        f = scene.furniture
        scene.screenshot()
        assert f.credit == "" and f.wind is None and f.wind_screen is None
        assert scene.plotter.actors["furniture wind label"].input == ""


def test_a_constant_wind_and_a_case_with_wind_pickles(tmp_path):
    import pickle

    text = 'duration = "1 h"\n[lake]\nlake_at = [120.2, 31.2]\n'
    text += "[drift]\nwind_speed = 5\nwind_from = 225\n"
    wind = wind_function(parse_scenario(tomllib.loads(text), source="t.toml"), None)
    assert wind(0.0) == pytest.approx((5.0, 225.0)) and wind(1e6) == pytest.approx((5.0, 225.0))
    case = build_case(osm_scenario(tmp_path))
    again = pickle.loads(pickle.dumps(case.wind))
    assert again(1800.0) == pytest.approx(case.wind(1800.0))


def test_the_wind_arrow_shows_the_lake_mean_of_a_wind_field(tmp_path):
    from test_netcdf_forcing import curvilinear_current, era5
    from test_netcdf_forcing import scenario as netcdf_scenario

    # layers at 23:00, 00:30 and 02:00 UTC (the run starts at 00:00): from the west, then
    # from the south
    era5(
        tmp_path,
        u10=np.array([10.0, 10.0, 0.0])[:, None, None],
        v10=np.array([0, 0, 10.0])[:, None, None],
    )
    view = '[render]\nsize = "320x240"\ncamera = "top"\n'
    drift = '[drift]\nwind_field = "era5.nc"\nwind_deflection = 30\n'
    case = build_case(netcdf_scenario(tmp_path, drift + view))
    assert case.wind(1800.0) == pytest.approx((10.0, 270.0), abs=1e-3)  # over water only
    assert case.wind(7200.0) == pytest.approx((10.0, 180.0), abs=1e-3)
    assert case.wind(4500.0) == pytest.approx((math.hypot(5, 5), 225.0), abs=1e-3)
    with Scene(case) as scene:
        f = scene.furniture
        scene.update(time=1800.0)
        scene.screenshot()
        assert angle_between(f.wind_screen, (1.0, 0.0)) < 1.0  # from the west: eastward
        assert "10.0 m/s from W" in scene.plotter.actors["furniture wind label"].input
        scene.update(time=7200.0)
        scene.screenshot()
        assert angle_between(f.wind_screen, (0.0, 1.0)) < 1.0  # from the south: northward
    # with a current, the wind alone
    curvilinear_current(tmp_path, 10.0, 0.0)
    drift = '[drift]\nfield = "currents.nc"\nwind_field = "era5.nc"\n'
    case = build_case(netcdf_scenario(tmp_path, drift + view))
    assert case.wind(1800.0) == pytest.approx((10.0, 270.0), abs=1e-3)
    assert case.wind(7200.0) == pytest.approx((10.0, 180.0), abs=1e-3)


def test_a_steady_wind_field_with_a_constant_current(tmp_path):
    from test_netcdf_forcing import era5
    from test_netcdf_forcing import scenario as netcdf_scenario

    era5(tmp_path, u10=0.0, v10=-8.0)  # from the north
    data = xr.open_dataset(tmp_path / "era5.nc").isel(time=0).drop_vars("time").load()
    data.to_netcdf(tmp_path / "steady.nc")  # no time: a steady field
    drift = '[drift]\nspeed = 0.1\ntowards = 90\nwind_field = "steady.nc"\n'
    case = build_case(netcdf_scenario(tmp_path, drift))
    assert not callable(case.drift)
    assert case.wind(0.0) == pytest.approx((8.0, 0.0), abs=1e-3)
    assert case.wind(1e5) == pytest.approx((8.0, 0.0), abs=1e-3)
    # a wind factor of 0 drifts nothing: no wind to show
    case = build_case(netcdf_scenario(tmp_path, drift + "wind_factor = 0\n"))
    assert case.wind is None

"""gis Projection and rasterize: the boundary grid of DESIGN.md."""

from __future__ import annotations

import time

import numpy as np
import pytest
from geographiclib.geodesic import Geodesic

from gis import GISError, Outline, Projection, geodesic_area, lake_at, rasterize, read_outline


@pytest.fixture(scope="module")
def osm(shared_data):
    return read_outline(shared_data / "taihu_outline.geojson")


@pytest.fixture(scope="module")
def osm_grid(osm):
    projection = Projection.for_outline(osm)
    return (*rasterize(osm, projection, cells=1000), projection)


# --- Projection ------------------------------------------------------------------------


def test_projection_axes_and_centre():
    p = Projection(120.0, 31.0)
    x, y = p.forward(120.0, 31.0)
    assert abs(x) < 1e-9 and abs(y) < 1e-9
    x, y = p.forward(120.0, 31.1)  # north
    assert abs(x) < 1e-6 and y > 11_000
    x, y = p.forward(120.1, 31.0)  # east
    assert x > 9_000 and abs(y) < 100


def test_projection_matches_geographiclib():
    p = Projection(120.25, 31.23)
    g = Geodesic.WGS84.Inverse(31.23, 120.25, 31.5, 120.55)
    x, y = p.forward(120.55, 31.5)
    assert np.hypot(x, y) == pytest.approx(g["s12"], abs=1e-6)
    assert np.degrees(np.arctan2(x, y)) == pytest.approx(g["azi1"], abs=1e-9)
    q = Projection(120.25, 31.23, engine="geographiclib")
    xq, yq = q.forward(np.array([120.55, 119.9]), np.array([31.5, 30.95]))
    xp, yp = p.forward(np.array([120.55, 119.9]), np.array([31.5, 30.95]))
    assert np.allclose(xq, xp, atol=1e-6) and np.allclose(yq, yp, atol=1e-6)
    lon, lat = q.inverse(xq, yq)
    assert np.allclose(lon, [120.55, 119.9], atol=1e-11)


def test_projection_round_trip_over_lake_and_speed(osm):
    p = Projection.for_outline(osm)
    lb = osm.bounds
    assert (p.lon0, p.lat0) == pytest.approx(((lb[0] + lb[2]) / 2, (lb[1] + lb[3]) / 2))
    pts = np.concatenate(osm.rings)
    assert len(pts) > 9000
    t = time.perf_counter()
    x, y = p.forward(pts[:, 0], pts[:, 1])
    lon, lat = p.inverse(x, y)
    elapsed = time.perf_counter() - t
    assert elapsed < 0.5
    x2, y2 = p.forward(lon, lat)
    assert np.max(np.hypot(x2 - x, y2 - y)) < 1e-3  # better than 1 mm
    # angular error in metres
    err = np.hypot((lon - pts[:, 0]) * 95_000, (lat - pts[:, 1]) * 111_000)
    assert err.max() < 1e-3
    assert x.shape == pts[:, 0].shape


def test_projection_shapes():
    p = Projection(120.0, 31.0)
    x, y = p.forward(np.full((3, 4), 120.1), np.full((3, 4), 31.1))
    assert x.shape == (3, 4) and y.shape == (3, 4)
    lon, lat = p.inverse(np.zeros((2, 5)), 1000.0)
    assert lon.shape == (2, 5) and np.allclose(lon, 120.0)


def test_projection_rejects_projected_values():
    p = Projection(120.0, 31.0)
    with pytest.raises(
        GISError,
        match=r"Projection\.forward: coordinate \(204000, 3.4e\+06\) "
        r"is not lon/lat",
    ):
        p.forward(204000.0, 3.4e6)
    with pytest.raises(GISError, match=r"Projection centre.*not lon/lat"):
        Projection(500000.0, 3.4e6)
    with pytest.raises(GISError, match=r"engine='gdal' is unknown"):
        Projection(120.0, 31.0, engine="gdal")


def test_projection_rejects_non_numbers():
    with pytest.raises(GISError, match=r"Projection centre: \('a', 31\) must be numbers"):
        Projection("a", 31)
    p = Projection(120.0, 31.0)
    with pytest.raises(GISError, match=r"Projection\.forward: .* must be numbers"):
        p.forward("east", 31.0)
    with pytest.raises(GISError, match=r"Projection\.inverse: .* must be numbers"):
        p.inverse(np.zeros(3), np.zeros(4))
    with pytest.raises(GISError, match=r"Projection\.inverse: x/y contain NaN"):
        p.inverse(np.nan, 0.0)


# --- rasterize ------------------------------------------------------------------------


def square_outline(lon0=120.0, lat0=31.0, d=0.1, hole=None):
    sq = np.array([[0, 0], [d, 0], [d, d], [0, d]]) + [lon0, lat0]
    holes = () if hole is None else (np.array(hole),)
    return Outline(((sq, holes),), source="square")


def test_rasterize_grid_conventions():
    outline = square_outline()
    p = Projection.for_outline(outline)
    solid, spacing, origin = rasterize(outline, p, cells=100, margin=3)
    assert solid.dtype == bool and solid.ndim == 2
    ny, nx = solid.shape
    assert max(ny, nx) == 100
    assert isinstance(spacing, float) and len(origin) == 2
    # margin cells on all sides are land, the middle is water
    assert solid[:3].all() and solid[-3:].all() and solid[:, :3].all() and solid[:, -3:].all()
    assert not solid[ny // 2, nx // 2]
    # cell centres of the grid: the grid is centred on the square
    xs = origin[0] + spacing * np.arange(nx)
    ys = origin[1] + spacing * np.arange(ny)
    assert xs.mean() == pytest.approx(0.0, abs=spacing) and ys.mean() == pytest.approx(
        0.0, abs=spacing
    )


def test_rasterize_row_zero_is_south():
    # a triangle wide in the south, a point in the north
    tri = np.array([[120.0, 31.0], [120.2, 31.0], [120.1, 31.2]])
    outline = Outline(((tri, ()),), source="triangle")
    solid, spacing, origin = rasterize(outline, cells=60, margin=1)
    water = ~solid
    assert water[3].sum() > 3 * water[-4].sum()


def test_rasterize_spacing_and_margin():
    outline = square_outline()
    p = Projection.for_outline(outline)
    solid, spacing, origin = rasterize(outline, p, spacing=250.0, margin=0)
    assert spacing == 250.0
    # 0.1 deg x 0.1 deg at 31N: about 9.5 km x 11.1 km
    ny, nx = solid.shape
    assert nx == pytest.approx(9540 / 250, abs=2) and ny == pytest.approx(11090 / 250, abs=2)


def test_rasterize_majority_rule_exact():
    # a square whose edges fall exactly on cell edges: water cells exactly the square
    p = Projection(120.0, 31.0)
    lon, lat = p.inverse(
        np.array([-1000.0, 1000, 1000, -1000]), np.array([-1000.0, -1000, 1000, 1000])
    )
    outline = Outline(((np.column_stack([lon, lat]), ()),), source="sq")
    solid, spacing, origin = rasterize(outline, p, cells=20 + 2 * 3, margin=3)
    assert spacing == pytest.approx(100.0, rel=1e-6)
    assert (~solid).sum() == 400
    # an island covering 3/4 of one cell makes it land, 1/4 of a cell keeps it water
    x0, y0 = origin
    cx, cy = x0 + 10 * spacing, y0 + 10 * spacing  # centre of cell [10, 10]
    hole = np.array(
        [[cx - 50, cy - 50], [cx + 25, cy - 50], [cx + 25, cy + 50], [cx - 50, cy + 50]]
    )
    small = np.array(
        [[cx + 250, cy - 50], [cx + 275, cy - 50], [cx + 275, cy + 50], [cx + 250, cy + 50]]
    )
    rings = [np.column_stack(p.inverse(h[:, 0], h[:, 1])) for h in (hole, small)]
    outline2 = Outline(((np.column_stack([lon, lat]), tuple(rings)),), source="sq")
    solid2, _, _ = rasterize(outline2, p, cells=26, margin=3)
    assert solid2[10, 10] and not solid2[10, 13]
    assert (~solid2).sum() == 399


@pytest.mark.parametrize(("island", "is_solid"), [(0.45, False), (0.55, True)])
def test_rasterize_majority_rule_near_one_half(island, is_solid):
    # an island over 45 % of a cell leaves it water (55 % water), over 55 % makes it land
    p = Projection(120.0, 31.0)
    lon, lat = p.inverse(
        np.array([-1000.0, 1000, 1000, -1000]), np.array([-1000.0, -1000, 1000, 1000])
    )
    shore = np.column_stack([lon, lat])
    _, spacing, origin = rasterize(Outline(((shore, ()),)), p, cells=26, margin=3)
    cx, cy = origin[0] + 10 * spacing, origin[1] + 10 * spacing  # centre of cell [10, 10]
    left, right = cx - 0.5 * spacing, cx + (island - 0.5) * spacing
    hole = np.array([[left, cy - 50], [right, cy - 50], [right, cy + 50], [left, cy + 50]])
    ring = np.column_stack(p.inverse(hole[:, 0], hole[:, 1]))
    solid, _, _ = rasterize(Outline(((shore, (ring,)),)), p, cells=26, margin=3)
    assert solid[10, 10] == is_solid
    assert (~solid).sum() == 400 - is_solid


def test_rasterize_islands_are_solid(osm_grid, osm):
    solid, spacing, origin, p = osm_grid
    # Xishan island centre
    x, y = p.forward(120.27, 31.11)
    i = round((x - origin[0]) / spacing)
    j = round((y - origin[1]) / spacing)
    assert solid[j, i]
    x, y = p.forward(120.2, 31.25)  # open water
    assert not solid[round((y - origin[1]) / spacing), round((x - origin[0]) / spacing)]


def test_rasterize_area_within_one_percent_at_1000_cells(osm_grid, osm):
    solid, spacing, origin, _ = osm_grid
    assert max(solid.shape) == 1000
    water = (~solid).sum() * spacing**2
    assert water / geodesic_area(osm) == pytest.approx(1.0, abs=0.01)
    assert water / geodesic_area(osm) == pytest.approx(1.0, abs=0.001)  # in practice


def test_rasterize_gshhg_taihu_fast():
    taihu = lake_at(120.2, 31.2)
    t = time.perf_counter()
    solid, spacing, origin = rasterize(taihu, cells=1000)
    assert time.perf_counter() - t < 3.0
    assert (~solid).sum() * spacing**2 / geodesic_area(taihu) == pytest.approx(1.0, abs=0.01)


def test_rasterize_bad_arguments():
    outline = square_outline()
    with pytest.raises(GISError, match=r"exactly one of cells=N or spacing=S"):
        rasterize(outline)
    with pytest.raises(GISError, match=r"exactly one of cells=N or spacing=S"):
        rasterize(outline, cells=10, spacing=5.0)
    with pytest.raises(GISError, match=r"spacing=-5\.0 must be a positive"):
        rasterize(outline, spacing=-5.0)
    with pytest.raises(GISError, match=r"cells=3 must be an integer above"):
        rasterize(outline, cells=3)
    with pytest.raises(GISError, match=r"margin=-1"):
        rasterize(outline, cells=30, margin=-1)
    with pytest.raises(GISError, match=r"spacing='fine' must be a positive number"):
        rasterize(outline, spacing="fine")
    with pytest.raises(GISError, match=r"spacing=1e-320 m is far too fine.*spacing=\d"):
        rasterize(outline, spacing=1e-320)


def test_rasterize_grid_too_big_for_memory(osm):
    with pytest.raises(
        GISError,
        match=r"rasterize: a grid of \d+ x \d+ = [\d,]+ cells "
        r"\(spacing 0\.01 m\).*GiB.*coarser spacing",
    ):
        rasterize(osm, spacing=0.01)


def test_rasterize_limit_from_environment(monkeypatch):
    monkeypatch.setenv("BLOOMFRONT_MAX_CELLS", "1000")
    with pytest.raises(GISError, match=r"cells=33 or less"):
        rasterize(square_outline(), cells=100)
    monkeypatch.setenv("BLOOMFRONT_MAX_CELLS", "lots")
    with pytest.raises(GISError, match=r"BLOOMFRONT_MAX_CELLS='lots' in the environment"):
        rasterize(square_outline(), cells=100)


def test_rasterize_keeps_a_diagonal_channel_4_connected():
    """Two basins joined by a one-cell-wide diagonal channel: one 4-connected water body."""
    from scipy import ndimage

    from gis.rasterize import project_rings, water_fraction

    # two 0.04-degree squares joined corner to corner by a diagonal channel 0.0011 degrees
    # (about 115 m, one cell of the 100-cell grid) wide
    d, g, c = 0.04, 0.02, 0.0011 / np.sqrt(2)
    ring = np.array(
        [(0, 0), (d, 0), (d, d - c), (d + g + c, d + g), (2 * d + g, d + g)]
        + [(2 * d + g, 2 * d + g), (d + g, 2 * d + g), (d + g, d + g + c), (d - c, d), (0, d)]
    )
    outline = Outline(((ring + [120.0, 31.0], ()),), source="channel")
    four = ndimage.generate_binary_structure(2, 1)
    solid, spacing, origin = rasterize(outline, cells=100)
    assert ndimage.label(~solid, structure=four)[1] == 1
    # the majority rule alone leaves the channel as cells touching at corners only
    p = Projection.for_outline(outline)
    fraction = water_fraction(project_rings(outline, p), solid.shape, spacing, origin, 5)
    majority = fraction < 0.5
    assert ndimage.label(~majority, structure=np.ones((3, 3), bool))[1] == 1
    assert ndimage.label(~majority, structure=four)[1] > 5
    # only land cells of the channel became water, a cell per corner join
    assert (solid <= majority).all() and 0 < (majority & ~solid).sum() < 20
    area = (~solid).sum() * spacing**2
    assert area / geodesic_area(outline) == pytest.approx(1.0, abs=0.02)


def test_rasterize_keeps_basins_apart_across_a_diagonal_land_strip():
    """Two squares meeting only at a corner (no water between): they stay two bodies."""
    from scipy import ndimage

    d = 0.05
    a = np.array([[0, 0], [d, 0], [d, d], [0, d]]) + [120.0, 31.0]
    b = a + [d + 0.0004, d + 0.0004]
    solid, _, _ = rasterize(Outline(((a, ()), (b, ())), source="two"), cells=100)
    four = ndimage.generate_binary_structure(2, 1)
    assert ndimage.label(~solid, structure=four)[1] == 2

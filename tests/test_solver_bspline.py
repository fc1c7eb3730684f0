"""Cubic B-spline prefilter and evaluation on a band of tiles, against scipy.ndimage."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.ndimage as ndi
from numba import njit

from solver._bspline import evaluate, prefilter
from solver._kernels import TILE, active_tiles, grow_band


def _tile_shape(shape):
    return -(-shape[0] // TILE), -(-shape[1] // TILE)


def _all_tiles(shape):
    nty, ntx = _tile_shape(shape)
    return np.array([(a, b) for a in range(nty) for b in range(ntx)], dtype=np.int64)


def _whole(phi):
    coef = np.zeros_like(phi)
    mark = np.zeros(_tile_shape(phi.shape), dtype=np.uint8)
    prefilter(phi, coef, _all_tiles(phi.shape), mark, 0)
    assert not mark.any()
    return coef


def _points(tiles, shape):
    """Boolean mask of the grid points on ``tiles``."""
    out = np.zeros(shape, dtype=bool)
    for a, b in tiles:
        out[a * TILE:(a + 1) * TILE, b * TILE:(b + 1) * TILE] = True
    return out


@pytest.mark.parametrize("shape", [(1, 1), (1, 6), (5, 1), (2, 3), (8, 8), (17, 23), (41, 70)])
def test_whole_grid_prefilter_is_scipys_mirror_spline_filter(shape):
    phi = np.random.default_rng(1).standard_normal(shape)
    ref = ndi.spline_filter(phi, order=3, mode="mirror")
    np.testing.assert_allclose(_whole(phi), ref, rtol=0, atol=1e-10 * np.abs(ref).max())


def test_whole_grid_prefilter_in_float32():
    phi = (np.random.default_rng(2).standard_normal((33, 47)) * 3.0).astype(np.float32)
    coef = _whole(phi)
    assert coef.dtype == np.float32
    ref = ndi.spline_filter(phi.astype(np.float64), order=3, mode="mirror")
    np.testing.assert_allclose(coef, ref, rtol=0, atol=1e-5 * np.abs(ref).max())


def _circle(ny=100, nx=120, r=30.0, width=5.0):
    y, x = np.mgrid[0:ny, 0:nx].astype(np.float64)
    return np.clip(np.hypot(x - 57.3, y - 48.6) - r, -width, width), width


def test_band_prefilter_matches_scipy_on_the_band():
    phi, width = _circle()
    tiles = _all_tiles(phi.shape)
    flags = np.zeros(_tile_shape(phi.shape), dtype=np.uint8)
    mark = np.zeros_like(flags)
    active_tiles(phi, tiles, width, flags)
    band = grow_band(tiles, flags, 1, mark)
    assert 0 < len(band) < len(tiles)
    coef = np.full_like(phi, np.nan)
    region = prefilter(phi, coef, band, mark, 1)
    assert not mark.any()
    # The region is the band dilated by one ring of tiles, each tile once.
    assert len({tuple(t) for t in region}) == len(region)
    expected = grow_band(band, np.ones_like(flags), 1, mark)
    assert {tuple(t) for t in region} == {tuple(t) for t in expected}
    inside = _points(region, phi.shape)
    assert np.isfinite(coef[inside]).all()
    assert np.isnan(coef[~inside]).all()  # nothing outside R is written
    ref = ndi.spline_filter(phi, order=3, mode="mirror")
    on_band = _points(band, phi.shape)
    np.testing.assert_allclose(coef[on_band], ref[on_band], rtol=0,
                               atol=1e-6 * np.abs(phi).max())


def test_band_prefilter_with_no_halo_writes_the_tiles_only():
    phi, _ = _circle()
    band = np.array([[3, 4], [3, 5], [3, 5], [6, 2]], dtype=np.int64)
    coef = np.full_like(phi, np.nan)
    mark = np.zeros(_tile_shape(phi.shape), dtype=np.uint8)
    region = prefilter(phi, coef, band, mark, 0)
    assert sorted(map(tuple, region)) == [(3, 4), (3, 5), (6, 2)]
    assert np.array_equal(np.isfinite(coef), _points(region, phi.shape))
    assert not mark.any()


def test_evaluate_is_scipys_map_coordinates():
    rng = np.random.default_rng(3)
    ny, nx = 21, 34
    phi = rng.standard_normal((ny, nx))
    coef = _whole(phi)
    x = rng.uniform(0.0, nx - 1.0, 300)
    y = rng.uniform(0.0, ny - 1.0, 300)
    # Near and on the edges and corners.
    x[:40] = rng.choice([0.0, 1e-9, 0.3, 0.999, nx - 2.5, nx - 1.0 - 1e-9, nx - 1.0], 40)
    y[20:60] = rng.choice([0.0, 1e-9, 0.7, 1.0, ny - 1.6, ny - 1.0 - 1e-9, ny - 1.0], 40)
    got = np.array([evaluate(coef, a, b) for a, b in zip(x, y, strict=True)])
    ref = ndi.map_coordinates(phi, [y, x], order=3, mode="mirror")
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-10 * np.abs(phi).max())


def test_evaluate_clamps_positions_into_the_grid():
    phi = np.random.default_rng(4).standard_normal((9, 12))
    coef = _whole(phi)
    assert evaluate(coef, -3.0, 2.5) == evaluate(coef, 0.0, 2.5)
    assert evaluate(coef, 4.2, 30.0) == evaluate(coef, 4.2, 8.0)


def test_evaluate_interpolates_the_samples():
    phi = np.random.default_rng(5).standard_normal((13, 19))
    coef = _whole(phi)
    got = np.array([[evaluate(coef, float(i), float(j)) for i in range(19)]
                    for j in range(13)])
    np.testing.assert_allclose(got, phi, rtol=0, atol=1e-12)


def test_a_linear_function_is_reproduced_in_the_interior():
    ny = nx = 96
    y, x = np.mgrid[0:ny, 0:nx].astype(np.float64)
    phi = 2.0 + 0.7 * x - 1.3 * y
    coef = _whole(phi)
    rng = np.random.default_rng(6)
    px = rng.uniform(32.0, 64.0, 100)
    py = rng.uniform(32.0, 64.0, 100)
    got = np.array([evaluate(coef, a, b) for a, b in zip(px, py, strict=True)])
    np.testing.assert_allclose(got, 2.0 + 0.7 * px - 1.3 * py, rtol=0, atol=1e-10)


@njit
def _translate(phi, steps, t):
    """Semi-Lagrangian steps of a shift by t cells along x, re-prefiltering each step."""
    ny, nx = phi.shape
    nty = (ny + TILE - 1) // TILE
    ntx = (nx + TILE - 1) // TILE
    tiles = np.empty((nty * ntx, 2), dtype=np.int64)
    for a in range(nty):
        for b in range(ntx):
            tiles[a * ntx + b, 0] = a
            tiles[a * ntx + b, 1] = b
    mark = np.zeros((nty, ntx), dtype=np.uint8)
    coef = np.empty_like(phi)
    for _ in range(steps):
        prefilter(phi, coef, tiles, mark, 0)
        for j in range(ny):
            for i in range(nx):
                phi[j, i] = evaluate(coef, i - t, float(j))
    return phi


def _centroid(row):
    x = np.arange(row.size)
    return (x * row).sum() / row.sum()


def test_translation_has_no_phase_drift():
    nx = 128
    x = np.arange(nx, dtype=np.float64)
    phi = np.tile(np.exp(-0.5 * ((x - 40.0) / 3.0) ** 2), (8, 1))
    start = _centroid(phi[4])
    out = _translate(phi.copy(), 100, 0.3)
    assert abs(_centroid(out[4]) - start - 30.0) < 0.05
    # Any scheme that reproduces linear functions keeps the centroid (Catmull-Rom too); the
    # phase error shows as a skewed bump whose peak lags. Catmull-Rom, measured: peak at
    # 69.64, skewness 0.31, max error 0.073; the B-spline: 69.988, 5e-15, 0.0074.
    row = out[4]
    c = _centroid(row)
    var = ((x - c) ** 2 * row).sum() / row.sum()
    skew = ((x - c) ** 3 * row).sum() / row.sum() / var**1.5
    k = int(np.argmax(row))
    peak = k + 0.5 * (row[k - 1] - row[k + 1]) / (row[k - 1] - 2.0 * row[k] + row[k + 1])
    assert abs(peak - 70.0) < 0.05
    assert abs(skew) < 0.01
    np.testing.assert_allclose(row, np.exp(-0.5 * ((x - 70.0) / 3.0) ** 2), rtol=0, atol=0.02)
    assert np.abs(out - out[:1]).max() < 1e-12  # the rows stay alike
    # Translating by whole cells (t = 1) is exact: the spline interpolates.
    np.testing.assert_allclose(_translate(phi.copy(), 5, 1.0)[4, 5:], phi[4, :-5],
                               rtol=0, atol=1e-12)

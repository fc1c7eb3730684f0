"""Observed bloom maps cleaned at a length in metres, and their start on the lake grid."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gis import GISError, Projection
from gis.bloom import clean_bloom, read_bloom_phi


def disc_with_specks(n=400, h=10.0, radius=1200.0, seed=1):
    """A disc of ``radius`` metres plus 1-3 pixel specks (well under 250 m) around it."""
    y, x = (np.mgrid[0:n, 0:n] - (n - 1) / 2) * h
    disc = np.hypot(x, y) <= radius
    rng = np.random.default_rng(seed)
    specks = np.zeros_like(disc)
    for _ in range(300):
        j, i = rng.integers(0, n - 3, size=2)
        a, b = rng.integers(1, 4, size=2)
        specks[j : j + a, i : i + b] = True
    specks &= np.hypot(x, y) > radius + 300.0  # apart from the disc: not merged into it
    return disc, specks


def test_clean_bloom_drops_specks_keeps_the_disc_and_reports_the_area():
    h = 10.0
    disc, specks = disc_with_specks(h=h)
    cleaned, removed, added = clean_bloom(disc | specks, h, 250.0)
    assert not (cleaned & specks).any()  # every speck is gone
    area = np.count_nonzero(cleaned) * h * h
    assert area == pytest.approx(np.count_nonzero(disc) * h * h, rel=0.02)
    assert removed == pytest.approx(np.count_nonzero(specks) * h * h, rel=0.02)
    assert added < 0.005 * area
    # 0 m: no cleaning
    same, removed0, added0 = clean_bloom(disc | specks, h, 0.0)
    assert (same == (disc | specks)).all() and removed0 == added0 == 0.0


def test_clean_bloom_merges_close_patches_and_keeps_shore_bloom():
    h = 10.0
    bloom = np.zeros((100, 200), bool)
    bloom[30:70, 20:95] = True
    bloom[30:70, 105:180] = True  # 100 m apart: closed at 250 m
    cleaned, _, added = clean_bloom(bloom, h, 250.0)
    assert cleaned[50, 100] and added == pytest.approx(40 * 10 * h * h, rel=0.1)
    # a strip 80 m wide along a shore (no data) stays: the shore cuts it, it is not small
    land = np.zeros((100, 200), bool)
    land[:, :50] = True
    strip = np.zeros_like(land)
    strip[:, 50:58] = True
    kept, removed, _ = clean_bloom(strip, h, 250.0, nodata=land)
    assert (kept == strip).all() and removed == 0.0
    # the same strip in open water is narrower than 250 m: dropped
    gone, removed, _ = clean_bloom(strip, h, 250.0)
    assert not gone.any() and removed == pytest.approx(strip.sum() * h * h)


def test_clean_bloom_bad_length():
    with pytest.raises(GISError, match=r"min_patch=-1.0 must be a length >= 0 m"):
        clean_bloom(np.zeros((4, 4), bool), 10.0, -1.0)
    with pytest.raises(GISError, match=r"min_patch=nan"):
        clean_bloom(np.zeros((4, 4), bool), 10.0, "wide")


def test_read_bloom_phi_of_an_image_laid_over_the_grid():
    """The cleaned map's signed distance, sampled bilinearly: a disc's area on any grid."""
    disc, specks = disc_with_specks(n=400, h=10.0)  # 4 km x 4 km, 10 m pixels
    p = Projection(120.0, 31.0)
    areas = []
    for n in (40, 80, 120):
        dx = 4000.0 / n
        origin = (-2000.0 + dx / 2, -2000.0 + dx / 2)
        start = read_bloom_phi((disc | specks)[::-1], p, (n, n), dx, origin, colormap=None,
                               min_patch=250.0)  # the specks' scale
        assert start.phi.shape == (n, n) and start.min_patch == 250.0
        assert start.work_spacing == pytest.approx((10.0, 10.0))
        assert start.removed_m2 == pytest.approx(np.count_nonzero(specks) * 100.0, rel=0.02)
        areas.append(np.count_nonzero(start.phi <= 0) * dx * dx)
        # a speck's place is clear water; the disc's centre is deep inside
        assert start.phi[n // 2, n // 2] == pytest.approx(-1200.0, abs=dx)
    assert areas == pytest.approx([np.pi * 1200.0**2] * 3, rel=0.02)
    with pytest.raises(GISError, match=r"min_patch=-5.0 must be a length >= 0 m"):
        read_bloom_phi(disc, p, (4, 4), 100.0, (0.0, 0.0), min_patch=-5.0)


@pytest.mark.slow
def test_observed_map_start_converges_with_the_grid():
    """examples/taihu_bloom_map.toml: the start's area at 300, 600, 900 cells within 3 %."""
    from pathlib import Path

    from app.scenario import load_scenario
    from app.setup import initial_start, lake_grid

    toml = Path(__file__).resolve().parents[1] / "examples" / "taihu_bloom_map.toml"
    scenario = load_scenario(toml)
    if not scenario.seed_map.file.is_file():
        pytest.skip(f"shared test data not found at {scenario.seed_map.file}")
    areas = []
    for cells in (300, 600, 900):
        case = scenario.replace(grid=dataclasses.replace(scenario.grid, cells=cells))
        domain, projection, _ = lake_grid(case)
        phi, bloom = initial_start(case, domain, projection)
        dx, dy = domain.spacing
        areas.append(np.count_nonzero(phi <= 0) * dx * dy / 1e6)
        assert bloom.min_patch == 500.0 and bloom.removed_m2 > 0 and bloom.added_m2 > 0
        assert not (phi[domain.solid] <= 0).any()  # no bloom on land
    assert max(areas) / min(areas) < 1.03, areas
    assert bloom.area_m2 / 1e6 == pytest.approx(np.mean(areas), rel=0.03)

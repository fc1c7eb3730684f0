"""Congestion: a mat pressed against land is projected so it does not drift into the shore."""

from __future__ import annotations

import numpy as np
import pytest

from solver._congestion import Congestion, CongestionStats, mat_mask

H = 10.0
U0 = 0.1


def _uniform(shape, u, v):
    return np.full(shape, float(u)), np.full(shape, float(v))


def _rectangle(ny=60, nx=90, wall=70):
    """A rectangle patch touching a straight wall (land in the columns from ``wall``)."""
    jj, ii = np.mgrid[0:ny, 0:nx].astype(float)
    solid = np.zeros((ny, nx), dtype=bool)
    solid[:, wall:] = True
    phi = np.maximum(np.abs(ii - 55.2) - 14.8, np.abs(jj - 30.0) - 12.6) * H
    return phi, solid


def _interior(mask, layers):
    inner = mask.copy()
    for _ in range(layers):
        inner[1:-1, 1:-1] &= mask[1:-1, 2:] & mask[1:-1, :-2] & mask[2:, 1:-1] & mask[:-2, 1:-1]
        inner[[0, -1], :] = False
        inner[:, [0, -1]] = False
    return inner


def test_onshore_drift_against_a_straight_wall_is_stopped_at_the_shore():
    phi, solid = _rectangle()
    ux, uy = _uniform(phi.shape, U0, 0.3 * U0)
    c = Congestion()
    u, v, stats = c.project(phi, solid, ux, uy, H, H)
    p = c.pressure
    mat = (phi <= 0) & ~solid
    assert stats.mat_points == mat.sum() and stats.max_p > 0
    assert (p >= 0).all()
    rows = slice(22, 39)  # away from the rectangle's corners
    # Face value at the wall: the shore points' u_x extrapolated half a cell to the face.
    face = 1.5 * u[rows, 69] - 0.5 * u[rows, 68]
    assert np.abs(face).max() < 0.02 * U0
    assert np.abs(u[rows, 69]).max() < 0.08 * U0  # it was U0
    # p is discretely harmonic on the interior (-Laplace p = div U = 0) ...
    inner = _interior(mat, 1)
    lap = (p[1:-1, 2:] + p[1:-1, :-2] + p[2:, 1:-1] + p[:-2, 1:-1] - 4 * p[1:-1, 1:-1]) / H**2
    # (to CG's tolerance: the error's energy is 1e-3 of the solution's)
    assert np.abs(lap[inner[1:-1, 1:-1]]).max() < 1e-3 * stats.max_p / H**2
    # ... and the central divergence of u is small there.
    div = (u[1:-1, 2:] - u[1:-1, :-2] + v[2:, 1:-1] - v[:-2, 1:-1]) / (2 * H)
    assert np.abs(div[_interior(mat, 2)[1:-1, 1:-1]]).max() < 0.05 * U0 / H
    # Tangential drift unchanged on the symmetry row (p is even about it, to CG's tolerance).
    np.testing.assert_allclose(v[30, 41:70], 0.3 * U0, rtol=0, atol=1e-3 * U0)
    # Untouched far away.
    np.testing.assert_array_equal(u[:, :30], ux[:, :30])


def test_offshore_drift_frees_the_whole_mat():
    phi, solid = _rectangle()
    ux, uy = _uniform(phi.shape, -U0, 0.2 * U0)
    c = Congestion()
    u, v, stats = c.project(phi, solid, ux, uy, H, H)
    assert stats.rounds >= 1 and stats.unknowns == 0 and stats.max_p == 0.0
    np.testing.assert_array_equal(c.pressure, 0.0)
    np.testing.assert_array_equal(u, ux)
    np.testing.assert_array_equal(v, uy)


def test_drift_along_the_wall_needs_no_pressure():
    phi, solid = _rectangle()
    ux, uy = _uniform(phi.shape, 0.0, U0)
    c = Congestion()
    u, v, stats = c.project(phi, solid, ux, uy, H, H)
    assert stats.max_p == 0.0
    np.testing.assert_array_equal(c.pressure, 0.0)
    np.testing.assert_array_equal(u, ux)
    np.testing.assert_array_equal(v, uy)


def test_a_patch_off_the_shore_keeps_its_drift_exactly():
    phi, solid = _rectangle()
    phi = phi + 3 * H  # shrinks it away from the wall
    ux, uy = _uniform(phi.shape, U0, -0.4 * U0)
    u, v, stats = Congestion().project(phi, solid, ux, uy, H, H)
    assert stats == CongestionStats()
    assert not mat_mask(phi, solid).any()
    np.testing.assert_array_equal(u, ux)
    np.testing.assert_array_equal(v, uy)


def test_disc_against_a_wavy_shore_does_not_enter_it():
    ny = nx = 120
    jj, ii = np.mgrid[0:ny, 0:nx].astype(float)
    slope = 3 * 2 * np.pi / 40 * np.cos(2 * np.pi * jj / 40)
    solid = ii > 80 + 3 * np.sin(2 * np.pi * jj / 40)
    phi = (np.hypot(ii - 80, jj - 60.3) - 30.4) * H
    ux, uy = _uniform(phi.shape, U0, 0.3 * U0)
    speed = np.hypot(U0, 0.3 * U0)
    c = Congestion()
    u, v, stats = c.project(phi, solid, ux, uy, H, H)
    p = c.pressure
    assert (p >= 0).all() and stats.max_p > 0
    mat = mat_mask(phi, solid)
    assert stats.mat_points == mat.sum()
    shore = mat & (p > 0) & (
        np.roll(solid, -1, 1) | np.roll(solid, 1, 1) | np.roll(solid, -1, 0) | np.roll(solid, 1, 0)
    )
    assert shore.sum() > 40
    n_x = 1.0 / np.sqrt(1 + slope**2)
    n_y = -slope * n_x
    assert np.abs(ux * n_x + uy * n_y)[shore].max() > 0.95 * speed  # it was pressing...
    assert np.abs(u * n_x + v * n_y)[shore].max() < 0.35 * speed  # ...and is held
    # At the shore the drift into land is gone: what is left is mostly along the shore.
    inward = (u * n_x + v * n_y)[shore]
    along = np.abs(-u * n_y + v * n_x)[shore]
    assert np.mean(np.abs(inward)) < 0.25 * np.mean(along)


def test_a_basin_covered_whole_stands_still():
    solid = np.zeros((30, 40), dtype=bool)
    solid[[0, -1], :] = True
    solid[:, [0, -1]] = True
    phi = np.full(solid.shape, -H)
    ux, uy = _uniform(phi.shape, U0, U0)
    u, v, stats = Congestion().project(phi, solid, ux, uy, H, H)
    water = ~solid
    assert stats.mat_points == water.sum() and stats.rounds == 0
    np.testing.assert_array_equal(u[water], 0.0)
    np.testing.assert_array_equal(v[water], 0.0)
    np.testing.assert_array_equal(u[solid], U0)


@pytest.mark.parametrize(
    ("arg", "value", "match"),
    [
        ("phi", np.zeros(10), "phi"),
        ("solid", np.zeros((5, 6), dtype=bool), "solid"),
        ("ux", np.zeros((6, 5)), "ux"),
        ("uy", np.zeros(3), "uy"),
        ("dx", -1.0, "dx"),
        ("dy", "a", "dy"),
        ("extend", -1, "extend"),
    ],
)
def test_bad_arguments_are_refused_by_name(arg, value, match):
    args = dict(
        phi=-np.ones((5, 5)), solid=np.zeros((5, 5), dtype=bool), ux=np.zeros((5, 5)),
        uy=np.zeros((5, 5)), dx=1.0, dy=1.0, extend=3,
    )
    args[arg] = value
    with pytest.raises(ValueError, match=match):
        Congestion().project(**args)


@pytest.mark.parametrize(("ny", "channel"), [(20, True), (1, False), (2, False), (5, False)])
def test_strip_against_a_wall_has_the_analytic_linear_pressure(ny, channel):
    # A channel (walls top and bottom, or the grid's own edges: zero flux too, on a mat
    # of 1, 2 or 5 rows), land at x < 0 (the wall face is x = 0), the front at x = L
    # between grid points, drift U = (-U0, 0) onshore.
    # dp/dn_out = U . n_out with n_out = -x: dp/dx = -U0; p(L) = 0: p = U0 (L - x) >= 0.
    nx, dx, dy = 80, 2.0, 3.0
    solid = np.zeros((ny, nx), dtype=bool)
    solid[:, 0] = True
    if channel:
        solid[[0, -1], :] = True
    rows = slice(1, -1) if channel else slice(None)
    x = (np.arange(nx) - 0.5) * dx
    length = 37.3 * dx + 0.37
    phi = np.broadcast_to(x - length, (ny, nx)).copy()
    ux, uy = _uniform(phi.shape, -U0, 0.0)
    c = Congestion(rtol=1e-8)
    u, v, stats = c.project(phi, solid, ux, uy, dx, dy)
    mat = (phi <= 0) & ~solid
    exact = np.broadcast_to(U0 * (length - x), (ny, nx))
    np.testing.assert_allclose(c.pressure[mat], exact[mat], rtol=0.01)
    assert abs(stats.max_p - U0 * (length - 0.5 * dx)) < 0.01 * stats.max_p
    np.testing.assert_allclose(u[mat], 0.0, atol=1e-6 * U0)
    np.testing.assert_allclose(v[mat], 0.0, atol=1e-6 * U0)
    # grad p is extended 3 cells beyond the front: the front moves with the mat.
    front = int(np.ceil(length / dx + 0.5))
    np.testing.assert_allclose(u[rows, front:front + 3], 0.0, atol=1e-6 * U0)
    np.testing.assert_array_equal(u[rows, front + 3:], -U0)


def test_the_last_pressure_as_first_guess_gives_the_fresh_answer_after_a_small_move():
    ny = nx = 120
    jj, ii = np.mgrid[0:ny, 0:nx].astype(float)
    solid = ii >= 90
    ux, uy = _uniform((ny, nx), U0, 0.2 * U0)
    c = Congestion(rtol=1e-8)
    for k, shift in enumerate((0.0, 0.3, 0.6)):
        phi = (np.hypot(ii - 89.5 + shift, jj - 60.0) - 35.0) * H
        u, v, stats = c.project(phi, solid, ux, uy, H, H)
        fresh = Congestion(rtol=1e-8)
        u0, v0, cold = fresh.project(phi, solid, ux, uy, H, H)
        assert stats.iterations > 0
        if k:
            assert stats.iterations < cold.iterations
        np.testing.assert_allclose(u, u0, rtol=0, atol=1e-6 * U0)
        np.testing.assert_allclose(v, v0, rtol=0, atol=1e-6 * U0)
        np.testing.assert_allclose(c.pressure, fresh.pressure, rtol=0, atol=1e-6 * stats.max_p)


def test_a_window_hint_gives_the_plain_answer_and_the_correction_is_its_difference():
    # within: the tight rows and columns of the covered points (no padding: the box's
    # own padding must reach past them). correction: what project takes off U, on the
    # window only.
    phi, solid = _rectangle()
    ux, uy = _uniform(phi.shape, U0, 0.3 * U0)
    u0, v0, _ = Congestion().project(phi, solid, ux, uy, H, H)
    rows = np.flatnonzero((phi <= 0).any(axis=1))
    cols = np.flatnonzero((phi <= 0).any(axis=0))
    within = (slice(rows[0], rows[-1] + 1), slice(cols[0], cols[-1] + 1))
    for field in (phi, np.full(phi.shape, 5 * H)):  # a mat, and nothing covered
        u, v, _ = Congestion().project(field, solid, ux, uy, H, H, within=within)
        expected = (u0, v0) if field is phi else (ux, uy)
        np.testing.assert_array_equal(u, expected[0])
        np.testing.assert_array_equal(v, expected[1])
        window, gx, gy, _ = Congestion().correction(field, solid, ux, uy, H, H, within=within)
        if field is phi:
            u, v = ux.copy(), uy.copy()
            u[window] -= gx
            v[window] -= gy
            np.testing.assert_array_equal(u, u0)
            np.testing.assert_array_equal(v, v0)
            assert gx.shape == phi[window].shape
        else:
            assert window is None

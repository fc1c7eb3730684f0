"""The multigrid-preconditioned CG of the mat's pressure against a direct sparse solve."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from solver._multigrid import Hierarchy


def _operator(mask, rng, inv_dx2=1.0, inv_dy2=2.5):
    """A masked five-point SPD operator: links inside the mask, a Dirichlet excess on
    the points next to its edge (like the ghost fluid's front), random in size."""
    act = np.zeros((mask.shape[0] + 2, mask.shape[1] + 2), dtype=bool)
    act[1:-1, 1:-1] = mask
    wx = np.where(act[:, :-1] & act[:, 1:], inv_dx2, 0.0)
    wy = np.where(act[:-1] & act[1:], inv_dy2, 0.0)
    wx = np.pad(wx, ((0, 0), (0, 1)))
    wy = np.pad(wy, ((0, 1), (0, 0)))
    links = wx + np.roll(wx, 1, axis=1) + wy + np.roll(wy, 1, axis=0)
    edge = act & (links < 2 * (inv_dx2 + inv_dy2))
    diag = np.where(act, links, 0.0)
    diag[edge] += rng.uniform(0.05, 50.0, edge.sum())  # 1 / theta, theta in (0.02, 1]
    return diag, wx, wy, act


def _csr(diag, wx, wy, act):
    points = np.flatnonzero(act)
    where = np.full(act.size, -1)
    where[points] = np.arange(points.size)
    rows, cols, vals = [np.arange(points.size)], [np.arange(points.size)], [diag.ravel()[points]]
    nx = act.shape[1]
    for w, off in ((wx.ravel(), 1), (wy.ravel(), nx)):
        a = points[w[points] != 0]
        rows += [where[a], where[a + off]]
        cols += [where[a + off], where[a]]
        vals += [-w[a], -w[a]]
    n = points.size
    matrix = sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    )
    return matrix, points


@pytest.mark.parametrize("shape", [(37, 53), (120, 9), (2, 300)])
def test_cg_matches_a_direct_solve_on_masked_domains(shape):
    rng = np.random.default_rng(sum(shape))
    jj, ii = np.mgrid[0 : shape[0], 0 : shape[1]]
    mask = rng.random(shape) < 0.85  # holes, several components, odd sizes
    mask &= ~((jj - shape[0] // 2) ** 2 + (ii - shape[1] // 3) ** 2 < 16)
    diag, wx, wy, act = _operator(mask, rng)
    rhs = np.where(act, rng.normal(size=act.shape), 0.0)
    hierarchy = Hierarchy(diag, wx, wy, act)
    p, iterations = hierarchy.solve(rhs, np.zeros(act.shape), 1e-10, 200)
    matrix, points = _csr(diag, wx, wy, act)
    exact = spsolve(matrix.tocsc(), rhs.ravel()[points])
    assert 0 < iterations < 60
    np.testing.assert_allclose(p.ravel()[points], exact, rtol=0, atol=1e-7 * np.abs(exact).max())
    assert not p[~act].any()


def test_the_preconditioner_is_symmetric_and_positive():
    rng = np.random.default_rng(3)
    diag, wx, wy, act = _operator(rng.random((64, 40)) < 0.9, rng)
    hierarchy = Hierarchy(diag, wx, wy, act)
    assert hierarchy.levels > 2
    r1, r2 = (np.where(act, rng.normal(size=act.shape), 0.0) for _ in range(2))
    z1, z2 = hierarchy.precondition(r1), hierarchy.precondition(r2)
    assert abs(np.sum(z1 * r2) - np.sum(r1 * z2)) < 1e-9 * np.sqrt(
        np.sum(z1 * r1) * np.sum(z2 * r2)
    )
    assert np.sum(z1 * r1) > 0 and np.sum(z2 * r2) > 0


def test_a_good_first_guess_needs_no_iteration():
    rng = np.random.default_rng(4)
    diag, wx, wy, act = _operator(rng.random((30, 30)) < 0.95, rng)
    hierarchy = Hierarchy(diag, wx, wy, act)
    rhs = np.where(act, 1.0, 0.0)
    p, _ = hierarchy.solve(rhs, np.zeros(act.shape), 1e-12, 200)
    again, iterations = hierarchy.solve(rhs, p, 1e-6, 200)
    assert iterations == 0
    np.testing.assert_array_equal(again, p)


def test_a_zero_right_hand_side_gives_zero_whatever_the_guess():
    rng = np.random.default_rng(5)
    diag, wx, wy, act = _operator(rng.random((20, 20)) < 0.9, rng)
    guess = np.where(act, rng.normal(size=act.shape), 0.0)
    p, iterations = Hierarchy(diag, wx, wy, act).solve(np.zeros(act.shape), guess, 1e-3, 50)
    assert iterations == 0 and not p.any()

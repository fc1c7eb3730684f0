"""The mats' box: patch labels against scipy's, the covered window, its scratch arrays."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from solver._congestion import covered_window, label_patches
from solver._workspace import Workspace


def _same_partition(a, b):
    """Whether two labellings (0 = background) split the points alike."""
    if not np.array_equal(a > 0, b > 0):
        return False
    pairs = np.unique(np.stack([a[a > 0], b[b > 0]]), axis=1)
    return len(set(pairs[0])) == pairs.shape[1] == len(set(pairs[1]))


@pytest.mark.parametrize("fill", [0.0, 0.3, 0.55, 0.8, 1.0])
def test_patches_are_scipys_four_connected_components(fill):
    rng = np.random.default_rng(int(fill * 10))
    covered = rng.random((47, 61)) < fill  # holes, touching the edges, diagonal contacts
    labels, count = label_patches(covered)
    expected, expected_count = ndimage.label(covered)  # 4-connected by default
    assert labels.dtype == np.int32 and labels.shape == covered.shape
    assert count == expected_count
    assert _same_partition(labels, expected)
    out = np.full(covered.shape, -7, dtype=np.int32)
    again, _ = label_patches(covered, out)
    assert again is out or np.shares_memory(again, out)
    assert _same_partition(out, expected)


def test_the_covered_window_is_the_padded_bounding_box_of_covered_water():
    rng = np.random.default_rng(5)
    phi = rng.normal(size=(80, 70)) + 2.5  # a few scattered covered points
    solid = np.zeros(phi.shape, dtype=bool)
    solid[:, 60:] = True
    phi[5, 65] = -1.0  # covered land is not water: ignored
    water = (phi <= 0) & ~solid
    rows, cols = np.flatnonzero(water.any(axis=1)), np.flatnonzero(water.any(axis=0))
    assert covered_window(phi, solid, 3) == (
        slice(max(rows[0] - 3, 0), min(rows[-1] + 4, 80)),
        slice(max(cols[0] - 3, 0), min(cols[-1] + 4, 70)))
    # only within is searched; the window is in the grid's indices
    within = (slice(20, 50), slice(10, 40))
    part = np.zeros_like(water)
    part[within] = water[within]
    rows, cols = np.flatnonzero(part.any(axis=1)), np.flatnonzero(part.any(axis=0))
    assert covered_window(phi, solid, 0, within) == (
        slice(rows[0], rows[-1] + 1), slice(cols[0], cols[-1] + 1))
    assert covered_window(np.ones(phi.shape), solid, 3) is None


def test_a_workspace_hands_back_its_buffers_and_grows_them():
    ws = Workspace()
    a = ws.empty("a", (30, 40))
    a[...] = 1.0
    b = ws.empty("a", (20, 40))  # smaller: the same memory
    assert np.shares_memory(a, b) and b.shape == (20, 40)
    flags = ws.zeros("a", (30, 40), np.bool_)  # another dtype: its own buffer, cleared
    assert not np.shares_memory(a, flags) and flags.dtype == np.bool_ and not flags.any()
    c = ws.zeros("a", (100, 100))  # larger: a new buffer, cleared
    assert not np.shares_memory(a, c) and c.shape == (100, 100) and not c.any()
    assert np.shares_memory(c, ws.empty("a", (30, 40)))

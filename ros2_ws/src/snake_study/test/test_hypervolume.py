"""Hypervolume on hand-made point sets."""

import numpy as np
import pytest
from snake_study.hypervolume import hypervolume, log_points, reference_point


def test_single_point_is_its_rectangle():
    assert hypervolume(np.array([[2.0, 3.0]]), (0.0, 0.0)) == 6.0
    assert hypervolume(np.array([[2.0, 3.0]]), (1.0, -1.0)) == 4.0


def test_staircase_by_hand():
    # ref (0, 0); points (1, 3), (2, 2), (3, 1): 1*3 + 1*2 + 1*1 = 6
    pts = np.array([[3.0, 1.0], [1.0, 3.0], [2.0, 2.0]])
    assert hypervolume(pts, (0.0, 0.0)) == pytest.approx(6.0, abs=1e-15)


def test_dominated_duplicate_and_outside_points_add_nothing():
    base = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0]])
    extra = np.array([[1.5, 1.5], [2.0, 2.0], [-1.0, 10.0], [10.0, -1.0], [np.nan, 5.0]])
    assert hypervolume(np.vstack((base, extra)), (0.0, 0.0)) == pytest.approx(6.0)


def test_empty_and_monotone():
    assert hypervolume(np.empty((0, 2)), (0.0, 0.0)) == 0.0
    a = np.array([[1.0, 1.0]])
    b = np.array([[1.0, 1.0], [0.5, 2.0]])
    assert hypervolume(b, (0.0, 0.0)) == pytest.approx(1.5)
    assert hypervolume(b, (0.0, 0.0)) > hypervolume(a, (0.0, 0.0))


def test_random_sets_match_a_grid_count():
    rng = np.random.default_rng(3)
    pts = rng.random((12, 2))
    g = (np.arange(800) + 0.5) / 800
    X, Y = np.meshgrid(g, g)
    inside = np.zeros(X.shape, dtype=bool)
    for x, y in pts:
        inside |= (X < x) & (Y < y)
    assert hypervolume(pts, (0.0, 0.0)) == pytest.approx(inside.mean(), abs=3e-3)


def test_log_points_and_reference():
    lp = log_points(np.array([0.1, 1.0, 0.0, -1.0]), np.array([0.01, 0.1, 1.0, 1.0]))
    np.testing.assert_allclose(lp, [[-1.0, -2.0], [0.0, -1.0]])
    assert reference_point([lp, np.array([[-3.0, 0.0]])]) == pytest.approx((-3.1, -2.1))
    with pytest.raises(ValueError):
        reference_point([np.empty((0, 2))])

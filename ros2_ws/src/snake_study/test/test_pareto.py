"""Pareto extraction and front comparisons on hand-made data."""

import itertools

import numpy as np
import pytest
from snake_study.pareto import (
    efficiency_gain,
    front_crossings,
    front_winners,
    pareto_front,
)


def front(xs, ys):
    """A front from log10 coordinates."""
    return 10.0 ** np.asarray(xs, float), 10.0 ** np.asarray(ys, float)


def brute(s, e):
    keep = []
    for i in range(len(s)):
        if not (np.isfinite(s[i]) and np.isfinite(e[i])):
            continue
        dom = any(s[j] >= s[i] and e[j] >= e[i] and (s[j] > s[i] or e[j] > e[i])
                  for j in range(len(s)))
        dup = any(s[j] == s[i] and e[j] == e[i] for j in range(i))
        if not dom and not dup:
            keep.append(i)
    return sorted(keep, key=lambda i: s[i])


@pytest.mark.parametrize(
    "pts, expected",
    [
        ([(1, 5), (1, 3), (2, 1)], [0, 2]),                      # tie in speed
        ([(1, 5), (2, 5), (3, 1)], [1, 2]),                      # tie in efficiency
        ([(1, 5), (2, 3), (1, 5), (2, 3)], [0, 1]),              # exact duplicates: first kept
        ([(1, 1), (2, 2), (3, 0.5), (0.5, 3)], [3, 1, 2]),       # dominated point, speed order
        ([(4, 2)], [0]),                                         # single point
        ([(np.nan, 9), (9, np.nan), (1, 1), (2, 0.5)], [2, 3]),  # NaN rows excluded
        ([(np.inf, 1), (1, 1)], [1]),                            # inf is not a number either
        ([(3, 3), (3, 3), (3, 3)], [0]),                         # all identical
    ],
)
def test_pareto_hand_made(pts, expected):
    s, e = np.array(pts, float).T
    assert pareto_front(s, e).tolist() == expected


def test_pareto_empty_and_length_mismatch():
    assert pareto_front([], []).tolist() == []
    with pytest.raises(ValueError):
        pareto_front([1, 2], [1])


def test_pareto_matches_brute_force_with_ties():
    rng = np.random.default_rng(3)
    for _ in range(50):
        s = rng.integers(0, 6, 25).astype(float)  # many ties and duplicates
        e = rng.integers(0, 6, 25).astype(float)
        s[rng.integers(0, 25)] = np.nan
        got = pareto_front(s, e).tolist()
        assert got == brute(s, e)
        fs, fe = s[got], e[got]
        assert np.all(np.diff(fs) > 0) and np.all(np.diff(fe) < 0)


def test_no_crossing():
    a = front([0, 1], [1, 0])
    b = front([0, 1], [0.5, -0.5])
    cross, bands = front_crossings(a, b, names=("LU", "SW"))
    assert cross.size == 0
    assert bands == [(1.0, 10.0, "LU")]


def test_one_crossing_known_speed():
    # a: log e = 2 - log v on [1, 100]; b through (2, 20) and (50, 5), i.e. through (10, 10)
    a = (np.array([1.0, 100.0]), np.array([100.0, 1.0]))
    b = (np.array([2.0, 50.0]), np.array([20.0, 5.0]))
    cross, bands = front_crossings(a, b)
    assert cross == pytest.approx([10.0], rel=1e-12)
    assert [w for *_, w in bands] == ["a", "b"]
    assert bands[0][0] == 2.0 and bands[-1][1] == 50.0   # overlap only
    assert bands[0][1] == pytest.approx(10.0)


def test_two_crossings_known_speeds():
    a = front([0, 1, 2], [2, 0.2, -0.2])
    b = front([0, 2], [1.5, -1.0])
    cross, bands = front_crossings(a, b)
    # 2 - 1.8x = 1.5 - 1.25x -> x = 10/11 ; 0.6 - 0.4x = 1.5 - 1.25x -> x = 18/17
    assert cross == pytest.approx([10 ** (10 / 11), 10 ** (18 / 17)], rel=1e-12)
    assert [w for *_, w in bands] == ["a", "b", "a"]


def test_crossing_on_a_breakpoint_and_touching():
    a = front([0, 1, 2], [1, 0, -1])
    b = front([0, 1, 2], [0.5, 0, -0.5])
    cross, bands = front_crossings(a, b)
    assert cross == pytest.approx([10.0])
    assert [w for *_, w in bands] == ["a", "b"]
    touch = front([0, 1, 2], [0.5, 0, -2])       # meets a at v = 10, stays below
    cross, bands = front_crossings(a, touch)
    assert cross.size == 0 and [w for *_, w in bands] == ["a"]


def test_fronts_not_overlapping():
    a = (np.array([1.0, 2.0]), np.array([2.0, 1.0]))
    b = (np.array([3.0, 4.0]), np.array([2.0, 1.0]))
    cross, bands = front_crossings(a, b)
    assert cross.size == 0 and bands == []


def test_identical_fronts_tie():
    a = front([0, 1], [1, 0])
    cross, bands = front_crossings(a, a)
    assert cross.size == 0 and bands == [(1.0, 10.0, "tie")]


def test_step_interpolation_crossing_on_points():
    a = (np.array([1.0, 10.0]), np.array([10.0, 1.0]))
    b = (np.array([1.0, 5.0, 10.0]), np.array([5.0, 4.0, 2.0]))
    # staircase: a = 10 on [1, 1], 1 on (1, 10]; b = 4 on (1, 5], 2 on (5, 10]
    cross, bands = front_crossings(a, b, interp="step")
    assert cross.size == 0 and [w for *_, w in bands] == ["b"]
    cross, _ = front_crossings(a, b)                 # log-linear: a wins at low speed
    assert cross.size == 1 and 1 < cross[0] < 5


def test_unsorted_front_rejected():
    with pytest.raises(ValueError):
        front_crossings((np.array([2.0, 1.0]), np.array([1.0, 2.0])), front([0], [0]))


def test_front_winners_three_gaits():
    lu = front([0, 1], [2, 0])      # best at low speed
    sl = front([0, 2], [1.5, -0.5])
    sw = front([0.5, 2.5], [0.8, 0.2])
    bands = front_winners({"LU": lu, "SL": sl, "SW": sw})
    assert [w for *_, w in bands] == ["LU", "SL", "SW"]
    # LU/SL: 2 - 2x = 1.5 - x -> x = 0.5 ; SL/SW: 1.5 - x = 0.95 - 0.3x -> x = 11/14
    assert bands[0][1] == pytest.approx(10**0.5)
    assert bands[1][1] == pytest.approx(10 ** (11 / 14))
    assert bands[0][0] == 1.0 and bands[-1][1] == pytest.approx(10**2.5)
    for (_, h, _), (lo, _, _) in itertools.pairwise(bands):
        assert h == lo


def test_efficiency_gain():
    lo = (np.array([1.0, 10.0, 100.0]), np.array([8.0, 4.0, 1.0]))
    hi = (lo[0], 2 * lo[1])
    g = efficiency_gain(lo, hi)
    assert g["median"] == pytest.approx(2.0) and g["n"] == 3
    # partial overlap with log interpolation: both lines have slope -1 in log-log
    lo = (np.array([1.0, 100.0]), np.array([10.0, 0.1]))
    hi = (np.array([10.0, 1000.0]), np.array([4.0, 0.04]))
    g = efficiency_gain(lo, hi)
    assert g["median"] == pytest.approx(4.0) and (g["lo"], g["hi"]) == (10.0, 100.0)
    g = efficiency_gain(lo, (np.array([500.0]), np.array([1.0])))
    assert g["n"] == 0 and np.isnan(g["median"])

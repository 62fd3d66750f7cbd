"""The study's remaining readers and writers, by hand-made inputs: the summary text of an
analysis (every line and field), the engine of a row, and the numeric cells of a table."""

import math

import numpy as np
from snake_study import fronts
from snake_study.pareto import _breaks, _log_eval


def test_summary_lines_by_hand():
    an = {
        "envs": {
            "a": {"c_xo": 0.01, "c_yo": 0.03, "n_rows": 7, "n_points": {"LU": 3, "SW": 2},
                  "crossings": {"LU-SW": {"speeds": [0.012345], "bands": [
                      [0.01, 0.012345, "LU"], [0.012345, 0.2, "SW"]]}},
                  "winners": [[0.01, 0.012345, "LU"], [0.012345, 0.2, "SW"]],
                  "best_coverage": "SW", "best_peak": "LU"},
            "b": {"c_xo": 0.1, "c_yo": 0.3, "n_rows": 2, "n_points": {},
                  "crossings": {"LU-SW": {"speeds": [], "bands": []}},
                  "winners": [], "best_coverage": None, "best_peak": None},
        },
        "cyo_doubling": {"a->b": {"SW": {"median": 1.23456}, "LU": {"median": 2.0}},
                         "c->d": {}},
    }
    assert list(fronts.summary_lines(an)) == [
        "(a) c_xo=0.01 c_yo=0.03: 7 rows (LU 3, SW 2 ok)",
        "    LU-SW: crossings at 0.0123 m/s | 0.01-0.0123 LU; 0.0123-0.2 SW",
        "    most efficient by speed band: 0.01-0.0123 LU; 0.0123-0.2 SW",
        "    most efficient overall: SW (widest speed range), LU (highest peak efficiency)",
        "(b) c_xo=0.1 c_yo=0.3: 2 rows (no ok rows ok)",
        "    LU-SW: crossings at none m/s | no overlap",
        "    most efficient by speed band: -",
        "    most efficient overall: None (widest speed range), None (highest peak efficiency)",
        "c_yo doubling a->b: median efficiency gain SW x1.23, LU x2",
        "c_yo doubling c->d: median efficiency gain no overlap",
    ]


def test_engine_of_a_row_and_numeric_cells():
    assert fronts.engine_of({"engine": "mujoco"}) == "mujoco"
    assert fronts.engine_of({"engine": ""}) == "planar"
    assert fronts.engine_of({}) == "planar"
    assert fronts.engine_of({"engine": math.nan}) == "planar"  # a blank read as NaN
    assert fronts._num("2.5") == 2.5 and fronts._num("ok") == "ok"
    assert fronts._lists({"a": np.array([1, 2])}) == {"a": [1.0, 2.0]}
    assert type(fronts._lists({"a": np.array([1])})["a"][0]) is float


def test_environments_and_doubling_pairs_by_hand():
    rows = [{"env": "h", "c_xo": 0.1, "c_yo": 1.0}, {"env": "f", "c_xo": "0.1", "c_yo": 0.5},
            {"env": "g", "c_xo": 0.01, "c_yo": 0.1}, {"env": "e", "c_xo": 0.01, "c_yo": 0.05}]
    envs = fronts.environments_of(rows)
    assert list(envs) == ["e", "f", "g", "h"] and envs["f"] == (0.1, 0.5)
    assert fronts.doubling_pairs(envs) == [("e", "g"), ("f", "h")]
    # the same c_yo doubled but another c_xo is not a pair; the reverse direction is not
    assert fronts.doubling_pairs({"x": (0.1, 0.5), "y": (0.2, 1.0), "z": (0.1, 0.25)}) == [
        ("z", "x")]


def test_front_evaluation_and_breaks_by_hand():
    front = (np.array([1.0, 10.0, 100.0]), np.array([100.0, 10.0, 0.1]))
    # log-log interpolation: at sqrt(10) halfway in log between 100 and 10
    np.testing.assert_allclose(_log_eval(front, np.array([10 ** 0.5, 10.0]), "loglinear"),
                               [1.5, 1.0])
    # the staircase: the efficiency of the first point at or above the speed
    np.testing.assert_allclose(_log_eval(front, np.array([1.0, 2.0, 10.0, 50.0]), "step"),
                               [2.0, 1.0, 1.0, -1.0])
    one = (np.array([3.0]), np.array([7.0]))
    np.testing.assert_allclose(_log_eval(one, np.array([3.0, 3.0]), "loglinear"),
                               [math.log10(7.0)] * 2)
    b = _breaks([front, (np.array([5.0, 20.0]), np.array([2.0, 1.0]))], 2.0, 50.0)
    np.testing.assert_array_equal(b, [2.0, 5.0, 10.0, 20.0, 50.0])

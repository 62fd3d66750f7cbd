"""The study's remaining readers and writers, by hand-made inputs: the summary text of an
analysis (every line and field), the engine of a row, and the numeric cells of a table."""

import math

import numpy as np
import pytest
from snake_study import fronts
from snake_study.pareto import _breaks, _log_eval


def test_summary_lines_by_hand():
    an = {
        "envs": {
            "a": {"c_xo": 0.01, "c_yo": 0.03, "n_rows": 7, "n_points": {"LU": 3, "SW": 2},
                  "crossings": {"LU-SW": {"speeds": [0.012345, 0.15], "bands": [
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
        "    LU-SW: crossings at 0.0123, 0.15 m/s | 0.01-0.0123 LU; 0.0123-0.2 SW",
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


# ------------------------------------------------------------------------ load_table

def _write(tmp_path, rows, name="t.csv"):
    import csv
    cols = ["case_id", "gait", "env", "c_xo", "c_yo", "status", "speed", "efficiency",
            "E_pitch", "E_total", "omega", "alpha", "engine"]
    path = tmp_path / name
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, cols)
        w.writeheader()
        for r in rows:
            w.writerow(r)
    return path


def _row(i, engine="", gait="sidewinding", case_id=None):
    return {"case_id": f"{i:04x}" if case_id is None else case_id, "gait": gait, "env": "a",
            "c_xo": "0.1", "c_yo": "0.5", "status": "ok", "speed": str(0.1 * (i + 1)),
            "efficiency": "2.0", "E_pitch": "0", "E_total": "1", "omega": "5", "alpha": "1",
            "engine": engine}


def test_load_table_engines_gaits_and_case_ids(tmp_path):
    import pytest
    from snake_study.sweep_table import TableError
    one = _write(tmp_path, [_row(0), _row(1)])
    assert [r["speed"] for r in fronts.load_table(one)] == [0.1, 0.2]  # planar by default
    assert len(fronts.load_table(one, "planar")) == 2
    with pytest.raises(TableError, match=r"t\.csv: no rows of engine mujoco \(it has planar\)$"):
        fronts.load_table(one, "mujoco")
    mixed = _write(tmp_path, [_row(0), _row(1, "mujoco"), _row(2, "mujoco")], "m.csv")
    with pytest.raises(TableError, match=r"m\.csv: rows of engines mujoco, planar: choose one "
                                         r"\(--engine\)$"):
        fronts.load_table(mixed)
    assert [r["speed"] for r in fronts.load_table(mixed, "mujoco")] == [0.2, pytest.approx(0.3)]
    assert [r["speed"] for r in fronts.load_table(mixed, "planar")] == [0.1]
    bad = _write(tmp_path, [_row(0), _row(1, gait="crawl")], "g.csv")
    with pytest.raises(TableError, match=r"g\.csv: line 3: gait must be one of .*sidewinding.*; "
                                         r"got 'crawl'$"):
        fronts.load_table(bad)
    twice = _write(tmp_path, [_row(0), _row(1), _row(2, case_id="0000")], "d.csv")
    with pytest.raises(TableError, match=r"d\.csv: line 4: case_id 0000 already on line 2$"):
        fronts.load_table(twice)
    no_id = _write(tmp_path, [_row(0, case_id=""), _row(1, case_id="")], "n.csv")
    with pytest.raises(TableError, match="case_id"):  # blank ids are ids too (read as NaN)
        fronts.load_table(no_id)


# ------------------------------------------------------------------- _check, spearman

def test_front_checks_name_the_fault():
    import pytest
    from snake_study.pareto import _check
    with pytest.raises(ValueError, match=r"^front speed and efficiency differ in length$"):
        _check((np.array([1.0, 2.0]), np.array([1.0])))
    for s, e in (([0.0, 1.0], [2.0, 1.0]), ([1.0, 2.0], [1.0, 0.0]), ([-1.0, 2.0], [2.0, 1.0])):
        with pytest.raises(ValueError, match=r"^fronts are compared on log-log axes: speed and "
                                             r"efficiency must be > 0$"):
            _check((np.array(s), np.array(e)))
    with pytest.raises(ValueError, match=r"^front speeds must be strictly ascending$"):
        _check((np.array([1.0, 1.0]), np.array([2.0, 1.0])))
    s, e = _check(([1, 2], [[3], [1]]))  # ints and a column: flat floats
    assert s.dtype == e.dtype == np.float64 and e.shape == (2,)
    empty = _check((np.array([]), np.array([])))
    assert empty[0].size == 0


def test_spearman_over_the_finite_pairs():
    x = np.array([1.0, 2.0, np.nan, 3.0, 4.0])
    y = np.array([4.0, 3.0, 1.0, np.inf, 1.0])
    # finite pairs (1, 4), (2, 3), (4, 1): perfectly decreasing
    assert fronts.spearman(x, y) == -1.0
    assert math.isnan(fronts.spearman(np.array([1.0, 2.0, np.nan]), np.array([1.0, 2.0, 3.0])))
    assert math.isnan(fronts.spearman(np.array([1.0, 1.0, 1.0]), np.array([1.0, 2.0, 3.0])))
    assert math.isnan(fronts.spearman(np.array([1.0, 2.0, 3.0]), np.array([5.0, 5.0, 5.0])))
    # a spread of exactly 1 is not constant
    assert fronts.spearman(np.array([0.0, 0.5, 1.0]), np.array([0.0, 1.0, 0.5])) == 0.5


# ------------------------------------------------------------ crossings on the staircase

def test_step_crossings_lie_on_front_points():
    """interp="step": e(v) = max{e_i : v_i >= v}; a: (1, 8), (4, 2); b: (2, 5), (8, 1). On
    the overlap [2, 4] a is 2 on (2, 4] and b is 1 there (b's next point at or above v is
    (8, 1)); at v = 2 a is 2, b 5: b wins at 2, a above: one crossing, at 2."""
    from snake_study.pareto import front_crossings, front_winners
    a = (np.array([1.0, 4.0]), np.array([8.0, 2.0]))
    b = (np.array([2.0, 8.0]), np.array([5.0, 1.0]))
    cross, bands = front_crossings(a, b, names=("A", "B"), interp="step")
    assert cross.tolist() == [] and bands == [(2.0, 4.0, "A")]
    c = (np.array([1.0, 3.0, 6.0]), np.array([9.0, 4.0, 1.0]))
    d = (np.array([2.0, 5.0]), np.array([6.0, 3.0]))
    # on (2, 3]: c 4, d 3 -> c; (3, 5]: c 1, d 3 -> d; the change sits at 3
    cross, bands = front_crossings(c, d, names=("C", "D"), interp="step")
    assert cross.tolist() == [3.0]
    assert [b[2] for b in bands] == ["C", "D"] and bands[0][:2] == (2.0, 3.0)
    w = front_winners({"C": c, "D": d}, interp="step")
    assert [x[2] for x in w] == ["C", "D", "C"] and w[1][:2] == (3.0, 5.0)


def test_single_point_fronts_and_the_shape_of_an_evaluation():
    from snake_study.pareto import front_winners
    one = (np.array([3.0]), np.array([7.0]))
    got = _log_eval(one, np.array([3.0, 3.0, 3.0]), "loglinear")
    assert got.shape == (3,)
    # two fronts of one point each, at the same speed: one band there, the better one
    w = front_winners({"A": one, "B": (np.array([3.0]), np.array([9.0]))})
    assert w == [(3.0, 3.0, "B")]
    # bands at low speeds: the winner of each band is read at its log-midpoint
    a = (np.array([0.01, 0.1]), np.array([10.0, 1.0]))
    b = (np.array([0.01, 0.1]), np.array([5.0, 2.0]))
    w = front_winners({"A": a, "B": b})
    assert [x[2] for x in w] == ["A", "B"]
    x = w[0][1]  # the crossing: log e_a - log e_b = log 2 - t log 4 = 0 at t = 1/2
    assert x == np.float64(10 ** -1.5) or abs(x - 10 ** -1.5) < 1e-15


def test_more_crossings_by_hand():
    from snake_study.pareto import front_crossings, front_winners
    c = (np.array([1.0, 3.0, 6.0]), np.array([9.0, 4.0, 1.0]))
    d = (np.array([2.0, 5.0]), np.array([6.0, 3.0]))
    # the same staircases the other way round: the change from below to above is found too
    cross, bands = front_crossings(d, c, names=("D", "C"), interp="step")
    assert cross.tolist() == [3.0] and [b[2] for b in bands] == ["C", "D"]
    # staircases overlapping at one speed only: no crossing, one band there
    e = (np.array([5.0, 9.0]), np.array([2.0, 1.0]))
    cross, bands = front_crossings(d, e, names=("D", "E"), interp="step")
    assert cross.tolist() == [] and bands == [(5.0, 5.0, "D")]
    # log-linear fronts equal on [2, 4], a above before, below after: the crossing is the
    # log-midpoint of the touching stretch, sqrt(2 * 4)
    a = (np.array([1.0, 2.0, 4.0, 8.0]), np.array([10.0, 5.0, 2.5, 1.0]))
    b = (np.array([1.0, 2.0, 4.0, 8.0]), np.array([5.0, 5.0, 2.5, 2.0]))
    cross, _ = front_crossings(a, b)
    assert cross.tolist() == [pytest.approx(8 ** 0.5, rel=1e-12)]
    # an empty front takes no part
    empty = (np.array([]), np.array([]))
    assert front_winners({"A": a, "E": empty}) == front_winners({"A": a})


def test_load_table_messages_list_engines_and_gaits(tmp_path):
    from snake_model.spec import GAITS
    from snake_study.sweep_table import TableError
    mixed = _write(tmp_path, [_row(0), _row(1, "mujoco")], "m.csv")
    with pytest.raises(TableError, match=r"no rows of engine other \(it has mujoco, planar\)$"):
        fronts.load_table(mixed, "other")
    bad = _write(tmp_path, [_row(0, gait="crawl")], "g.csv")
    with pytest.raises(TableError) as info:
        fronts.load_table(bad)
    assert f"gait must be one of {', '.join(GAITS)}; got 'crawl'" in str(info.value)


def test_band_winners_read_inside_narrow_zero_width_and_touching_bands():
    """Each band's winner is read at points inside it: a narrow band at low speed, a band of
    zero width (fronts overlapping at one speed) and a band whose first stretch touches."""
    from snake_study.pareto import front_crossings
    # log e_a - log e_b = -1, 0.01, -1 at v = 0.001, 0.0105, 0.1 (log-linear between): a wins
    # only on the narrow band around 0.0105 between the two exact roots
    L = math.log10(0.0105)
    a = (np.array([0.001, 0.0105, 0.1]), np.array([0.1, 10 ** 0.01, 0.1]))
    b = (np.array([0.001, 0.0105, 0.1]), np.array([1.0, 1.0, 1.0]))
    c1 = 10 ** (-3 + (1 / 1.01) * (L + 3))
    c2 = 10 ** (L + (0.01 / 1.01) * (-1 - L))
    cross, bands = front_crossings(a, b, names=("A", "B"))
    assert cross.tolist() == [pytest.approx(c1, rel=1e-12), pytest.approx(c2, rel=1e-12)]
    assert [w for _, _, w in bands] == ["B", "A", "B"]
    assert c2 / c1 < 1.05  # the band is narrow
    # overlap at v = 2 only: a is 1 there, b 1.01 (b falls steeply above 2): b wins
    a = (np.array([1.0, 2.0]), np.array([3.0, 1.0]))
    b = (np.array([2.0, 4.0]), np.array([1.01, 0.001]))
    cross, bands = front_crossings(a, b, names=("A", "B"))
    assert cross.tolist() == [] and bands == [(2.0, 2.0, "B")]
    # equal on [1, 2], a twice b at 4: no crossing, one band, won by a (not a tie)
    a = (np.array([1.0, 2.0, 4.0]), np.array([1.0, 1.0, 2.0]))
    b = (np.array([1.0, 2.0, 4.0]), np.array([1.0, 1.0, 1.0]))
    cross, bands = front_crossings(a, b, names=("A", "B"))
    assert cross.tolist() == [] and bands == [(1.0, 4.0, "A")]

"""fronts.analyse and pareto on study data worked by hand: fronts that share only part of their
speed range, varied pitch ratios (median != mean), ties, touching ranges, narrow bands.

Env a (c_xo 0.1, c_yo 0.5) and env b (c_yo doubled). LU's front is e = 1/v on [0.01, 1] in
both. SW's is e = k / v^2 on [0.1, 10] (log-log slope -2, above LU below the crossing at
v_c = k): k = 0.5 in a, 0.2 in b. So in a the envelope is LU on [0.01, 0.1] (alone), SW on
[0.1, 0.5], LU on [0.5, 1], SW on [1, 10] (alone); in b the crossing is at 0.2.
"""

import math

import numpy as np
import pytest
from snake_study import fronts
from snake_study.pareto import efficiency_gain, front_crossings, front_winners, pareto_front

ENV = {"a": (0.1, 0.5), "b": (0.1, 1.0), "c": (0.2, 0.5)}
LOG2, LOG5 = math.log10(2.0), math.log10(5.0)


def row(gait, env, v, e, e_pitch=0.0, e_total=1.0, status="ok"):
    return {"gait": gait, "env": env, "c_xo": ENV[env][0], "c_yo": ENV[env][1], "speed": v,
            "efficiency": e, "E_pitch": e_pitch, "E_total": e_total, "omega": 1.0,
            "alpha": 0.5, "status": status}


def study_rows():
    rows = []
    for env, k, ratios in (("a", 0.5, (0.1, 0.2, 0.6)), ("b", 0.2, (0.3, 0.3, 0.1))):
        rows += [row("lateral_undulation", env, v, 1.0 / v) for v in (0.01, 0.1, 1.0)]
        rows.append(row("lateral_undulation", env, 0.5, 0.5))  # dominated (below 1/v = 2)
        rows += [row("sidewinding", env, v, k / v**2, e_pitch=r * 4.0, e_total=4.0)
                 for v, r in zip((0.1, 1.0, 10.0), ratios, strict=True)]
        rows.append(row("sidewinding", env, 2.0, 9.0, status="error"))  # not an ok row
    # SL in b only, far below the others (never a winner), not in a: no doubling gain for it
    rows += [row("sinus_lifting", "b", v, 1e-3 / v) for v in (0.1, 1.0, 10.0)]
    rows.append(row("sidewinding", "c", 0.5, 1.0, status="error"))  # c: no ok row at all
    return rows


@pytest.fixture  # per test, not per module: mutmut maps a function to the tests that call it
def an():
    return fronts.analyse(study_rows())


def test_envelope_bands_and_crossing_by_hand(an):
    a = an["envs"]["a"]
    assert a["n_points"] == {"LU": 4, "SW": 3} and a["n_rows"] == 8
    assert (a["c_xo"], a["c_yo"]) == (0.1, 0.5) and an["envs"]["b"]["c_yo"] == 1.0
    assert a["fronts"]["LU"]["speed"] == [0.01, 0.1, 1.0]
    wins = [(pytest.approx(lo), pytest.approx(hi), w) for lo, hi, w in a["winners"]]
    assert wins == [(0.01, 0.1, "LU"), (0.1, 0.5, "SW"), (0.5, 1.0, "LU"), (1.0, 10.0, "SW")]
    assert a["crossings"]["LU-SW"]["speeds"] == [pytest.approx(0.5)]
    assert a["coverage_decades"] == {"LU": pytest.approx(1 + LOG2),
                                     "SW": pytest.approx(LOG5 + 1)}
    b = an["envs"]["b"]
    assert b["crossings"]["LU-SW"]["speeds"] == [pytest.approx(0.2)]
    assert [w for _, _, w in b["winners"]] == ["LU", "SW", "LU", "SW"]  # SL never on top


def test_an_environment_without_ok_rows(an):
    c = an["envs"]["c"]
    assert c["n_rows"] == 1 and c["n_points"] == {} and c["fronts"] == {}
    assert c["winners"] == [] and c["crossings"] == {} and c["coverage_decades"] == {}
    assert c["best_coverage"] is None and c["best_common"] is None and c["best_peak"] is None


def test_best_over_the_common_speed_range(an):
    # common range [0.1, 1] (the highest lower end, the lowest upper end of the fronts):
    # a: SW 0.699 decades against LU 0.301; widening it down to 0.01 would give LU the lead.
    assert an["envs"]["a"]["best_common"] == "SW"
    # b: LU 0.699 against SW 0.301; widening it up to 10 would give SW the lead.
    assert an["envs"]["b"]["best_common"] == "LU"
    assert an["envs"]["a"]["best_coverage"] == "SW"  # 1.699 decades against 1.301
    # b: LU wins [0.01, 0.1] alone and [0.2, 1]: 1.699; SW [0.1, 0.2] and [1, 10]: 1.301
    assert an["envs"]["b"]["best_coverage"] == "LU"
    assert an["envs"]["b"]["coverage_decades"] == {"LU": pytest.approx(1 + math.log10(5)),
                                                   "SW": pytest.approx(LOG2 + 1)}


def test_pitch_trend_is_the_median_of_varied_ratios(an):
    tr = an["pitch_trend"]["SW"]
    assert tr["a"]["median_ratio"] == pytest.approx(0.2)  # (0.1, 0.2, 0.6): the mean is 0.3
    assert tr["a"]["spearman_speed"] == pytest.approx(1.0)
    assert tr["b"]["median_ratio"] == pytest.approx(0.3)  # (0.3, 0.3, 0.1): a tie
    # ranks (1, 2, 3) against (2.5, 2.5, 1): r = -1.5 / sqrt(2 * 1.5)
    assert tr["b"]["spearman_speed"] == pytest.approx(-1.5 / math.sqrt(3.0))
    assert an["envs"]["a"]["fronts"]["SW"]["E_pitch_ratio"] == pytest.approx([0.1, 0.2, 0.6])
    sl = an["pitch_trend"]["SL"]  # SL in b only, no pitch energy: a constant ratio
    assert list(sl) == ["b"] and sl["b"]["median_ratio"] == 0.0
    assert math.isnan(sl["b"]["spearman_speed"])


def test_c_yo_doubling_gain(an):
    gains = an["cyo_doubling"]["a->b"]
    assert set(gains) == {"LU", "SW"}  # the gaits of both environments only
    assert gains["LU"]["median"] == pytest.approx(1.0)
    assert gains["SW"]["median"] == pytest.approx(0.4)  # 0.2 / 0.5 at every speed
    assert fronts.doubling_pairs(fronts.environments_of(study_rows())) == [("a", "b")]


def test_efficiency_gain_median_min_max_by_hand():
    lo = (np.array([1.0, 10.0, 100.0]), np.array([8.0, 4.0, 1.0]))
    hi = (np.array([1.0, 10.0, 100.0]), np.array([16.0, 5.0, 4.0]))  # ratios 2, 1.25, 4
    g = efficiency_gain(lo, hi)
    assert g == {"median": pytest.approx(2.0), "min": pytest.approx(1.25),
                 "max": pytest.approx(4.0), "n": 3, "lo": 1.0, "hi": 100.0}
    none = efficiency_gain(lo, (np.array([200.0]), np.array([1.0])))
    assert none["n"] == 0 and math.isnan(none["median"])


def test_fronts_touching_at_one_speed():
    a = (np.array([0.1, 1.0]), np.array([10.0, 1.0]))
    b = (np.array([1.0, 10.0]), np.array([5.0, 0.5]))
    cross, bands = front_crossings(a, b, names=("A", "B"))
    assert cross.size == 0 and bands == [(1.0, 1.0, "B")]  # the one common speed, B above
    g = efficiency_gain(a, b)
    assert g["n"] == 1 and g["median"] == pytest.approx(5.0) and g["lo"] == g["hi"] == 1.0


def test_merge_bands_minimum_width():
    w = fronts.MIN_BAND_DECADES
    assert w == 0.02  # 5 % in speed
    narrow = [(1.0, 10.0, "A"), (10.0, 10.4, "B"), (10.4, 100.0, "A")]  # 0.017 decades
    assert fronts.merge_bands(narrow) == [(1.0, 100.0, "A")]
    wide = [(1.0, 10.0, "A"), (10.0, 10.5, "B"), (10.5, 100.0, "A")]  # 0.0212 decades
    assert fronts.merge_bands(wide) == wide
    exact = [(1.0, 10.0, "A"), (10.0, 10.5, "B"), (10.5, 100.0, "A")]
    assert fronts.merge_bands(exact, min_decades=math.log10(10.5 / 10.0)) == exact  # kept
    edge = [(1.0, 1.01, "B"), (1.01, 100.0, "A")]  # an end band is never merged away
    assert fronts.merge_bands(edge) == edge
    # the narrowest inner band goes first, to its left neighbour: C (0.0042) into B, which
    # is then 0.0212 decades wide and stays
    three = [(1.0, 10.0, "A"), (10.0, 10.4, "B"), (10.4, 10.5, "C"), (10.5, 100.0, "D")]
    assert fronts.merge_bands(three) == [(1.0, 10.0, "A"), (10.0, 10.5, "B"),
                                         (10.5, 100.0, "D")]
    # two narrow inner bands: B (0.0086) goes first, then C (0.0167) too
    two = [(1.0, 10.0, "A"), (10.0, 10.2, "B"), (10.2, 10.6, "C"), (10.6, 100.0, "D")]
    assert fronts.merge_bands(two) == [(1.0, 10.6, "A"), (10.6, 100.0, "D")]


def test_pareto_ties_by_hand():
    s = np.array([1.0, 1.0, 2.0, 2.0, 3.0, 0.5, np.nan])
    e = np.array([5.0, 5.0, 5.0, 4.0, 1.0, 9.0, 99.0])
    # (2, 5) beats both (1, 5) (same efficiency, faster) and (2, 4); (0.5, 9), (3, 1) stand
    assert pareto_front(s, e).tolist() == [5, 2, 4]
    assert pareto_front(np.array([1.0, 1.0]), np.array([2.0, 2.0])).tolist() == [0]


def test_winners_with_a_tie():
    a = (np.array([1.0, 10.0]), np.array([10.0, 1.0]))
    bands = front_winners({"A": a, "B": a})
    assert bands == [(1.0, 10.0, "tie")]
    bands = front_winners({"A": a, "B": (np.array([1.0, 10.0]), np.array([20.0, 2.0]))})
    assert bands == [(1.0, 10.0, "B")]


def test_clip_to_the_common_range():
    bands = [(1.0, 2.0, "A"), (2.0, 5.0, "B"), (5.0, 9.0, "A")]
    assert fronts._clip(bands, 2.0, 4.0) == [(2.0, 4.0, "B")]  # A only touches it at 2
    assert fronts._clip(bands, 1.5, 6.0) == [(1.5, 2.0, "A"), (2.0, 5.0, "B"), (5.0, 6.0, "A")]
    assert fronts._clip(bands, 9.0, 10.0) == []


def test_points_keeps_the_ok_positive_finite_rows():
    rows = [
        {**row("sidewinding", "a", "x", 1.0)},  # speed not a number: skipped, not the end
        row("sidewinding", "a", 0.0, 1.0),  # zero speed
        row("sidewinding", "a", 1.0, 0.0),  # zero efficiency
        row("sidewinding", "a", 1e200, 1e200),  # speed x efficiency overflows
        row("sidewinding", "a", 0.3, 2.0, status="error"),
        row("sidewinding", "a", 0.2, 3.0),
        row("crawl", "a", 0.4, 1.5),  # an unknown gait keeps its own name
    ]
    del rows[-2]["omega"]  # a missing column is NaN
    pts = fronts.points(rows)
    assert list(pts["a"]) == ["SW", "crawl"]
    assert pts["a"]["SW"]["speed"].tolist() == [0.2]
    assert pts["a"]["SW"]["efficiency"].tolist() == [3.0]
    assert np.isnan(pts["a"]["SW"]["omega"][0]) and pts["a"]["SW"]["alpha"].tolist() == [0.5]
    assert pts["a"]["crawl"]["speed"].tolist() == [0.4]


def test_front_of_without_energy_is_quiet():
    import warnings
    pts = {"speed": np.array([1.0, 2.0]), "efficiency": np.array([2.0, 1.0]),
           "E_pitch": np.array([0.0, 1.0]), "E_total": np.array([0.0, 0.0]),
           "omega": np.ones(2), "alpha": np.ones(2)}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # 0/0 and 1/0 give NaN and inf, without a warning
        f = fronts.front_of(pts)
    assert np.isnan(f["E_pitch_ratio"][0]) and np.isinf(f["E_pitch_ratio"][1])


def test_load_table_numbers_blanks_and_bad_friction(tmp_path):
    import csv

    from snake_study.sweep_table import TableError
    cols = ["case_id", "gait", "env", "c_xo", "c_yo", "status", "speed", "efficiency",
            "E_pitch", "E_total", "omega", "alpha", "error"]

    def write(rows):
        path = tmp_path / "t.csv"
        with open(path, "w", newline="") as f:
            w = csv.DictWriter(f, cols)
            w.writeheader()
            for i, r in enumerate(rows):
                w.writerow({"case_id": f"{i:016x}", **r})
        return path

    good = {**row("sidewinding", "a", 0.2, 3.0), "error": ""}
    rows = fronts.load_table(write([good, {**good, "speed": "", "error": "boom"}]))
    assert rows[0]["speed"] == 0.2 and rows[0]["c_yo"] == 0.5 and rows[0]["gait"] == "sidewinding"
    assert math.isnan(rows[1]["speed"]) and rows[1]["error"] == "boom"
    with pytest.raises(TableError, match="line 3: c_xo and c_yo must be numbers"):
        fronts.load_table(write([good, {**good, "c_yo": "lots"}]))
    with pytest.raises(TableError, match="line 2: c_xo and c_yo must be numbers"):
        fronts.load_table(write([{**good, "c_xo": "x"}]))
    path = tmp_path / "short.csv"
    path.write_text("case_id,gait,env\n0,sidewinding,a\n")
    with pytest.raises(TableError):
        fronts.load_table(path)  # the required columns are missing


def test_pareto_front_converts_and_reports():
    # unsigned input: negated as uint8, 0 would sort as the fastest / most efficient;
    # converted to float it does not
    u8 = np.uint8
    assert pareto_front(np.array([0, 1, 2], u8), np.array([3, 2, 1], u8)).tolist() == [0, 1, 2]
    assert pareto_front(np.array([1, 1], u8), np.array([0, 2], u8)).tolist() == [1]
    empty = pareto_front(np.array([np.nan]), np.array([1.0]))
    assert empty.size == 0 and empty.dtype.kind == "i"  # usable as an index
    assert np.zeros(3)[empty].size == 0
    with pytest.raises(ValueError, match="speed and efficiency differ in length: 2 != 1"):
        pareto_front([1.0, 2.0], [1.0])


def test_efficiency_gain_one_point_and_empty_fronts():
    one = (np.array([1.0]), np.array([2.0]))
    two = (np.array([0.5, 2.0]), np.array([8.0, 1.0]))  # log-log slope -1.5: 2 sqrt 2 at 1
    g = efficiency_gain(one, two)
    assert g["n"] == 1 and g["median"] == pytest.approx(math.sqrt(2.0))
    g = efficiency_gain(two, one)
    assert g["n"] == 1 and g["median"] == pytest.approx(1 / math.sqrt(2.0))
    none = efficiency_gain((np.array([]), np.array([])), two)
    assert set(none) == {"median", "min", "max", "n", "lo", "hi"} and none["n"] == 0
    assert all(math.isnan(v) for k, v in none.items() if k != "n")
    assert efficiency_gain(two, (np.array([]), np.array([])))["n"] == 0


def test_efficiency_gain_step_interpolation_by_hand():
    # step: e(v) = e_i of the first front point at or above v
    lo = (np.array([1.0, 3.0, 10.0]), np.array([10.0, 5.0, 1.0]))
    hi = (np.array([1.0, 10.0]), np.array([20.0, 2.0]))  # at 3: 2 (log-log it would be 6.67)
    g = efficiency_gain(lo, hi, interp="step")
    assert (g["median"], g["min"], g["max"]) == pytest.approx((2.0, 0.4, 2.0))  # 2, 0.4, 2
    lo = (np.array([1.0, 10.0]), np.array([10.0, 1.0]))  # at 3: 1 (log-log 3.33)
    hi = (np.array([1.0, 3.0, 10.0]), np.array([20.0, 6.0, 2.0]))
    g = efficiency_gain(lo, hi, interp="step")
    assert (g["median"], g["min"], g["max"]) == pytest.approx((2.0, 2.0, 6.0))  # 2, 6, 2

"""The two readings' section of docs/results.md (reading_report.py) from hand-made analyses."""

import math

from snake_study import reading_report as rr


def _analysis(switches: dict[str, float], sw_low: dict[str, float]) -> dict:
    """The shape of fronts.analyse's output that the section reads: per env, the LU-SW
    crossing's switch speeds and the SW front's speeds."""
    return {"envs": {e: {"crossings": {"LU-SW": {"switches": [v, 10 * v]}},
                         "fronts": {"SW": {"speed": [sw_low[e], 1.0]}}}
                     for e, v in switches.items()}}


JOINT = _analysis({"a": 0.035, "c": 0.041, "e": 0.045, "g": 0.09},
                  {"a": 0.001, "c": 0.001, "e": 0.001, "g": 0.001})
MOTOR = _analysis({"a": 0.0109, "c": 0.0102, "e": 0.0168, "g": 0.0819},
                  {"a": 0.0109, "c": 0.001, "e": 0.001, "g": 0.001})


def test_has_energy_terms():
    assert rr.has_energy_terms([{"E_yaw_work": 1.0}, {"E_yaw_work": math.nan}])
    assert not rr.has_energy_terms([{"E_yaw_work": math.nan}, {"speed": 1.0}])


def test_lowest_switch():
    assert rr.lowest_switch(JOINT, "a") == 0.035
    assert rr.lowest_switch(JOINT, "b") is None  # no crossing there
    assert rr.lowest_switch({"envs": {"a": {"crossings": {"LU-SW": {"switches": []}}}}},
                            "a") is None


def test_critical_speed_lines_give_the_factor_to_the_papers_speed():
    lines = rr.critical_speed_lines({"joint": JOINT})
    assert lines[0] == "| env | paper [m/s] | joint |"
    assert lines[2] == "| (a) | 0.0065 | 0.035 (x5.4) |"  # 0.035 / 6.5e-3 = 5.38
    assert lines[5] == "| (g) | 0.05 | 0.09 (x1.8) |"
    assert "none (-)" in rr.critical_speed_lines({"x": {"envs": {}}})[2]


def test_section_counts_claims_and_flags_a_switch_at_the_sampled_edge():
    claims = [{"id": "A", "verdict": "holds", "verdict_motor": "holds"},
              {"id": "B", "verdict": "holds", "verdict_motor": "fails"},
              {"id": "C", "verdict": "fails", "verdict_motor": "holds"}]
    rows = [{"omega": w} for w in (0.5, 2.0, 10.0, 40.0)]
    text = "\n".join(rr.reading_section(JOINT, MOTOR, claims, rows, None, {}))
    assert "2 of 3 under `joint`, 2 of 3 under `motor`" in text
    assert "change with the reading: B, C." in text
    assert "25.0 % of the omega samples" in text  # one of four below 1 rad/s
    # (a): the motor switch 0.0109 is the slowest SW point sampled, so it is only a bound
    assert "sampled sidewinding front in (a) with the paper's sampling" in text
    # within a factor 2 of the paper: motor (a) 1.7x, (c) 0.93x, (e) 1.1x, (g) 1.6x; joint (g)
    assert "4 of 4 environments under `motor`" in text and "1 under `joint` ((g))" in text

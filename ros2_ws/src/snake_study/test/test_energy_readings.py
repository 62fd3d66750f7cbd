"""Readings of the energy model applied to a table, worked by hand."""

import math

import pytest
from snake_study.energy_readings import scale_pitch_energy
from snake_study.where_we_differ import _largest_shift


def test_scale_pitch_energy_by_hand():
    row = {"speed": 0.1, "t_end": 2.0, "E_yaw": 3.0, "E_pitch": 1.0, "E_total": 4.0,
           "efficiency": 0.05, "gait": "sidewinding"}
    half = scale_pitch_energy([row], 0.5)[0]
    assert half["E_total"] == pytest.approx(3.5)
    assert half["efficiency"] == pytest.approx(0.2 / 3.5)
    assert scale_pitch_energy([row], 0.0)[0]["efficiency"] == pytest.approx(0.2 / 3.0)
    assert scale_pitch_energy([row], 1.0)[0]["efficiency"] == pytest.approx(0.05)
    bad = {"speed": "x", "gait": "sidewinding"}
    assert scale_pitch_energy([bad], 0.5) == [bad]


def test_largest_shift():
    def an(v):
        return {"envs": {"a": {"crossings": {"LU-SW": {"switches": v}}}}}

    assert _largest_shift(an([0.02]), an([0.04]), "LU-SW") == pytest.approx(2.0)
    assert _largest_shift(an([0.04]), an([0.02]), "LU-SW") == pytest.approx(2.0)
    assert _largest_shift(an([]), an([0.02]), "LU-SW") == 1.0
    assert math.isfinite(_largest_shift(an([0.03, 0.1]), an([0.03]), "LU-SW"))


def test_motor_reading_from_a_joint_table_equals_rerunning_with_motor(tmp_path):
    """The report's motor reading (from the separate columns of a joint sweep) is what a sweep
    run with --energy-reading motor writes, number for number."""
    from snake_study import sweep as sw
    from snake_study.energy_readings import under_reading
    from snake_study.fronts import load_table
    samples = sw.sample_cases(2, seed=5, omega_range=(0.5, 20.0), alpha_range=(0.3, 1.2))
    tables = {}
    for reading in ("joint", "motor"):
        cases = sw.plan(["sidewinding", "sinus_lifting", "lateral_undulation"], ["a", "h"],
                        samples, periods=1.0, energy_reading=reading)
        sw.run_sweep(cases, tmp_path / f"{reading}.csv", workers=1, progress=False)
        tables[reading] = load_table(tmp_path / f"{reading}.csv")
    key = ("gait", "env", "omega", "alpha")
    reread = {tuple(r[k] for k in key): r for r in under_reading(tables["joint"], "motor")}
    assert len(reread) == len(tables["motor"]) == 12
    changed = 0
    for m in tables["motor"]:
        r = reread[tuple(m[k] for k in key)]
        assert m["energy_reading"] == r["energy_reading"] == "motor"
        for col in ("E_total", "E_yaw", "E_pitch", "E_yaw_work", "E_yaw_heat", "E_pitch_heat",
                    "efficiency", "speed", "E_pitch_ratio"):
            assert r[col] == m[col] or (math.isnan(r[col]) and math.isnan(m[col])), col
        joint = next(j for j in tables["joint"] if tuple(j[k] for k in key) == tuple(
            m[k] for k in key))
        changed += m["efficiency"] > joint["efficiency"]
    assert changed == 12  # less heat, more distance per joule, in every row

"""Readings of the energy model applied to a table, worked by hand."""

import math

import pytest
from snake_gait_controller.energy_readings import scale_pitch_energy
from snake_gait_controller.where_we_differ import _largest_shift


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

"""The figures of a finished simulation (result.py) from a hand-made final state."""

import json
import math

import numpy as np
import pytest
from snake_model.energy import R_PITCH, R_YAW
from snake_model.engine.case import Case
from snake_model.engine.result import center_of_mass_of_state, make_result

CASE = Case("sidewinding", 1.0, 5.0, 0.1, 0.5)  # the check case; n = 16, l = 1/32


def _state(x_h, work=0.2, heat=0.01, pitch=0.05, theta_1=0.0):
    n = CASE.links
    q = np.zeros(n + 2)
    q[0], q[2] = x_h, theta_1
    k = n - 1
    return np.concatenate((q, np.zeros(n + 2), np.full(k, work), np.full(k, heat),
                           np.full(k, pitch)))


def test_center_of_mass_of_a_straight_body():
    # eq 5: link i's centre is x_h + l (2 i - 1) along theta; their mean is x_h + n l
    n, l = CASE.links, CASE.robot.l
    np.testing.assert_allclose(center_of_mass_of_state(_state(0.2), CASE.robot),
                               [0.2 + n * l, 0.0], atol=1e-15)
    np.testing.assert_allclose(center_of_mass_of_state(_state(0.0, theta_1=math.pi / 2),
                                                       CASE.robot), [0.0, n * l], atol=1e-15)


def test_figures_of_a_hand_made_run():
    start = center_of_mass_of_state(_state(0.0), CASE.robot)
    r = make_result(CASE, _state(0.3), start, steps=100, infeasible=0, series={})
    k = CASE.links - 1
    assert r.status == "ok"
    assert r.figures.distance == pytest.approx(0.3)
    assert r.speed == pytest.approx(0.3 / (2.1 * 2 * math.pi / 5.0))
    assert r.E_yaw == pytest.approx(k * (0.2 + 0.01))  # joint reading: work + heat
    assert r.E_pitch == pytest.approx(k * 0.05)
    assert r.E_total == pytest.approx(k * 0.26)
    assert r.efficiency == pytest.approx(0.3 / (k * 0.26))
    np.testing.assert_allclose(r.e_yaw, 0.21)
    s = r.summary()
    assert s["status"] == "ok" and s["steps"] == 100 and s["k_phi"] == 1.0
    assert s["t_end"] == pytest.approx(CASE.t_end)
    json.dumps(s, allow_nan=False)


def test_motor_reading_divides_the_heat_by_the_gear_ratio_squared():
    case = Case("sidewinding", 1.0, 5.0, 0.1, 0.5, energy_reading="motor")
    start = center_of_mass_of_state(_state(0.0), case.robot)
    r = make_result(case, _state(0.3), start, steps=1, infeasible=0, series={})
    k = case.links - 1
    assert r.E_yaw == pytest.approx(k * (0.2 + 0.01 / R_YAW**2))
    assert r.E_pitch == pytest.approx(k * 0.05 / R_PITCH**2)


def test_status_says_when_a_run_is_not_clean():
    start = center_of_mass_of_state(_state(0.0), CASE.robot)
    assert make_result(CASE, _state(0.3), start, 10, 3, {}).status == "infeasible"
    assert make_result(CASE, _state(math.nan), start, 10, 0, {}).status == "non-finite"
    assert make_result(CASE, _state(0.3, work=math.inf), start, 10, 0, {}).status == \
        "non-finite"

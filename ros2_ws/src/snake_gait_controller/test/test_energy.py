"""DC-motor energy model (eq 41) worked by hand."""

import numpy as np
import pytest
from snake_gait_controller.energy import energy_efficiency, motor_power, pitch_power, yaw_power


def test_motor_power_by_hand():
    # tau = 2 N m, omega = 3 rad/s, gamma = 100, r = 10: 6 W mechanical + 100/100*4 = 4 W heat
    assert motor_power(np.array([2.0]), np.array([3.0]), 100.0, 10.0)[0] == pytest.approx(10.0)
    # negative work is not given back: only heat remains
    assert motor_power(np.array([2.0]), np.array([-3.0]), 100.0, 10.0)[0] == pytest.approx(4.0)


def test_paper_motor_constants():
    assert yaw_power(np.array([1.0]), np.array([0.0]))[0] == pytest.approx(4.6e4 / 76**2)
    assert pitch_power(np.array([1.0]))[0] == pytest.approx(8.1e2 / 51**2)


def test_efficiency():
    assert energy_efficiency(2.0, 4.0) == 0.5
    assert np.isnan(energy_efficiency(1.0, 0.0))

"""The energy ledger (energy.py) against hand-worked numbers: eq 41's two terms, the two
readings' divisors (r_yaw^2 = 5,776 for yaw, r_pitch^2 = 2,601 for pitch), eq 42's total, the
pitch share and eq 56, and the accumulator's quadratures on samples worked by hand."""

import math

import numpy as np
import pytest
from snake_model import energy as en
from snake_model.energy import EnergyAccumulator, EnergyFigures, JointEnergies, RunFigures

CY = 4.6e4 / 76.0**2  # gamma_yaw / r_yaw^2, sec V.C
CP = 8.1e2 / 51.0**2  # gamma_pitch / r_pitch^2


def test_paper_constants_and_divisors():
    assert (en.GAMMA_YAW, en.R_YAW, en.GAMMA_PITCH, en.R_PITCH) == (4.6e4, 76.0, 8.1e2, 51.0)
    assert en.heat_divisor("joint", 76.0) == 1.0
    assert en.heat_divisor("motor", 76.0) == 5776.0
    assert en.heat_divisor("motor", 51.0) == 2601.0
    assert en.READINGS == ("joint", "motor") and en.DEFAULT_READING == "joint"
    with pytest.raises(ValueError, match="energy_reading must be one of joint, motor; got 'x'"):
        en.heat_divisor("x", 76.0)
    assert en.check_reading("motor") == "motor"


def test_eq41_terms_by_hand():
    tau, omega = np.array([2.0, -2.0, 3.0, 0.0]), np.array([0.5, 0.5, -1.0, 4.0])
    # tau omega = 1, -1, -3, 0: negative work is not stored
    assert en.mechanical_power(tau, omega).tolist() == [1.0, 0.0, 0.0, 0.0]
    assert en.heat_power(np.array([2.0]), 4.6e4, 76.0)[0] == pytest.approx(4 * CY, rel=1e-15)
    assert en.yaw_heat_power(np.array([-2.0]))[0] == pytest.approx(4 * CY, rel=1e-15)
    assert en.yaw_power(tau, omega).tolist() == pytest.approx(
        [1 + 4 * CY, 4 * CY, 9 * CY, 0.0], rel=1e-15)
    assert en.motor_power(np.array([3.0]), np.array([2.0]), 8.0, 2.0)[0] == 6.0 + 8.0 / 4 * 9
    assert en.pitch_power(np.array([3.0]))[0] == pytest.approx(9 * CP, rel=1e-15)


def test_efficiency_eq56():
    assert en.energy_efficiency(3.0, 2.0) == 1.5
    assert en.energy_efficiency(1.0, 0.5) == 2.0  # under a joule is energy too
    assert math.isnan(en.energy_efficiency(3.0, 0.0))
    assert math.isnan(en.energy_efficiency(3.0, -1.0))


def test_figures_under_both_readings_by_hand():
    # joint heats chosen as r^2 times small numbers, so the motor reading gives 3 and 4
    f = EnergyFigures(2.0, 5776.0 * 3.0, 2601.0 * 4.0, "motor")
    assert (f.E_yaw_work, f.E_yaw_heat, f.E_pitch_heat) == (2.0, 3.0, 4.0)
    assert (f.E_yaw, f.E_pitch, f.E_total) == (5.0, 4.0, 9.0)  # eq 42
    assert f.E_pitch_ratio == pytest.approx(4.0 / 9.0, rel=1e-15)  # of E_total, not of E_yaw
    j = f.under("joint")
    assert j.reading == "joint" and j.E_yaw_heat == 17328.0 and j.E_pitch_heat == 10404.0
    assert j.E_total == 2.0 + 17328.0 + 10404.0
    assert j.E_pitch_ratio == pytest.approx(10404.0 / 27734.0, rel=1e-15)
    assert EnergyFigures(1.0, 0.0, 0.0).reading == "joint"
    with pytest.raises(ValueError):
        EnergyFigures(1.0, 0.0, 0.0, "shaft")
    with pytest.raises(ValueError):
        f.under("shaft")
    assert math.isnan(EnergyFigures(0.0, 0.0, 0.0).E_pitch_ratio)


def test_columns_round_trip_under_the_motor_reading():
    f = EnergyFigures(2.0, 5776.0 * 3.0, 2601.0 * 4.0, "motor")
    cols = f.columns()
    assert cols == {"energy_reading": "motor", "E_total": 9.0, "E_yaw": 5.0, "E_pitch": 4.0,
                    "E_pitch_ratio": pytest.approx(4 / 9), "E_yaw_work": 2.0, "E_yaw_heat": 3.0,
                    "E_pitch_heat": 4.0}
    back = EnergyFigures.from_columns(cols)
    assert back == f
    row = {k: str(v) for k, v in cols.items()}  # a table row: strings
    assert EnergyFigures.from_columns(row) == f
    row["energy_reading"] = ""  # an old table without the column: the joint reading
    joint = EnergyFigures.from_columns(row)
    assert joint.reading == "joint" and joint.yaw_heat_joint == 3.0
    with pytest.raises(ValueError):
        EnergyFigures.from_columns({**row, "energy_reading": "shaft"})


def test_per_joint_readings_divide_each_motor_by_its_own_ratio():
    j = JointEnergies(np.array([1.0, 2.0]), np.array([5776.0, 11552.0]),
                      np.array([2601.0, 5202.0]))
    e_yaw, e_pitch = j.per_joint("motor")
    assert e_yaw.tolist() == [2.0, 4.0] and e_pitch.tolist() == [1.0, 2.0]
    e_yaw, e_pitch = j.per_joint()
    assert e_yaw.tolist() == [5777.0, 11554.0] and e_pitch.tolist() == [2601.0, 5202.0]
    f = j.figures("motor")
    assert (f.E_yaw_work, f.yaw_heat_joint, f.pitch_heat_joint) == (3.0, 17328.0, 7803.0)
    assert f.reading == "motor" and j.figures().reading == "joint"


def test_accumulator_quadratures_by_hand():
    acc = EnergyAccumulator(2)
    # samples at t = 0, 1, 3; joint 0: tau 1, 2, 0 at phi_dot 1; joint 1: nothing but pitch
    for t, tau, th in ((0.0, 1.0, 1.0), (1.0, 2.0, 2.0), (3.0, 0.0, 3.0)):
        acc.add(t, np.array([tau, 0.0]), np.array([1.0, 0.0]), np.array([0.0, th]))
    led = acc.ledger()
    # trapezoid: (1 + 2)/2 * 1 + (2 + 0)/2 * 2 = 3.5; heat: (1 + 4)/2 + (4 + 0)/2 * 2 = 6.5
    assert led.yaw_work.tolist() == [3.5, 0.0]
    assert led.yaw_heat == pytest.approx([6.5 * CY, 0.0], rel=1e-15)
    # pitch held from each sample to the next: 1^2 * 1 + 2^2 * 2 = 9 (the last one not yet)
    assert led.pitch_heat == pytest.approx([0.0, 9.0 * CP], rel=1e-15)
    assert acc.samples == 3 and acc.t == 3.0
    led.yaw_work[0] = 99.0  # a copy
    assert acc.ledger().yaw_work[0] == 3.5
    with pytest.raises(ValueError, match="must increase"):
        acc.add(3.0, np.zeros(2), np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError):
        acc.add(2.0, np.zeros(2), np.zeros(2), np.zeros(2))
    assert acc.samples == 3


def test_run_figures_eq56():
    f = EnergyFigures(2.0, 5776.0 * 3.0, 2601.0 * 4.0, "motor")
    r = RunFigures(distance=1.8, duration=4.0, energy=f)
    assert r.speed == 0.45 and r.efficiency == pytest.approx(0.2, rel=1e-15)
    assert r.columns() == {"speed": 0.45, "efficiency": pytest.approx(0.2), **f.columns(),
                           "distance": 1.8}
    assert math.isnan(RunFigures(1.0, 0.0, f).speed)

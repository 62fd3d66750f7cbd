"""DC-motor energy model (eq 41) worked by hand."""

import numpy as np
import pytest
from snake_model.energy import energy_efficiency, motor_power, pitch_power, yaw_power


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


# --- the ledger and its two readings ---

from snake_model.energy import (  # noqa: E402
    R_PITCH,
    R_YAW,
    EnergyAccumulator,
    EnergyFigures,
    check_reading,
)
from snake_model.engine.simulation import Case, simulate  # noqa: E402

CHECK = dict(gait="sidewinding", alpha=1.0, omega=5.0, c_xo=0.1, c_yo=0.5)


def test_motor_reading_divides_each_heat_by_r_squared_exactly():
    joint = simulate(Case(**CHECK)).figures.energy
    motor = simulate(Case(**CHECK, energy_reading="motor")).figures.energy
    assert joint.E_yaw_heat > 0 and joint.E_pitch_heat > 0
    assert motor.E_yaw_heat == joint.E_yaw_heat / R_YAW**2
    assert motor.E_pitch_heat == joint.E_pitch_heat / R_PITCH**2
    assert motor.E_yaw_work == joint.E_yaw_work > 0  # the mechanical term is unchanged
    assert motor.E_total == motor.E_yaw_work + motor.E_yaw_heat + motor.E_pitch_heat


def test_joint_reading_keeps_the_figures():
    """The default reading is the one every figure was made with: E_yaw = work + heat."""
    r = simulate(Case(**CHECK))
    e = r.figures.energy
    assert e.reading == "joint" and e.E_yaw == e.E_yaw_work + e.E_yaw_heat
    assert r.E_yaw == pytest.approx(3.707, abs=5e-4) and r.E_pitch == pytest.approx(2.113,
                                                                                    abs=5e-4)


def test_lateral_undulation_pitch_energy_zero_under_both_readings():
    for reading in ("joint", "motor"):
        r = simulate(Case("lateral_undulation", 0.5, 0.5, 0.1, 0.3, energy_reading=reading))
        assert r.E_pitch == 0.0 and r.E_yaw > 0.0


def test_unknown_reading_refused():
    with pytest.raises(ValueError, match="energy_reading must be one of joint, motor"):
        check_reading("shaft")
    with pytest.raises(ValueError, match="energy_reading"):
        Case(**CHECK, energy_reading="Motor")


def test_columns_round_trip_under_each_reading():
    e = EnergyFigures(1.5, 2.0 * R_YAW**2, 3.0 * R_PITCH**2, "motor")
    back = EnergyFigures.from_columns(e.columns())
    assert back.reading == "motor" and back.E_total == pytest.approx(e.E_total, rel=1e-15)
    assert e.under("joint").E_yaw_heat == 2.0 * R_YAW**2


def test_accumulator_by_hand():
    """Trapezoid for the yaw terms, the pitch heat of a sample held to the next one."""
    acc = EnergyAccumulator(1)
    acc.add(0.0, np.array([1.0]), np.array([2.0]), np.array([1.0]))
    acc.add(0.5, np.array([3.0]), np.array([2.0]), np.array([0.0]))
    led = acc.ledger()
    assert led.yaw_work[0] == pytest.approx(0.5 * (2.0 + 6.0) * 0.5)
    assert led.yaw_heat[0] == pytest.approx(0.5 * (1.0 + 9.0) * 0.5 * 4.6e4 / 76**2)
    assert led.pitch_heat[0] == pytest.approx(1.0 * 0.5 * 8.1e2 / 51**2)
    with pytest.raises(ValueError, match="increase"):
        acc.add(0.5, np.array([0.0]), np.array([0.0]), np.array([0.0]))


def test_moving_pitch_joints_add_their_work() -> None:
    """A pitch torque of 2 N m on joints turning at +0.5 and -0.5 rad/s for 1 s: the first
    does 1 J of work (eq 41's max(tau omega, 0)), the second none; E_pitch and E_total gain
    exactly that, and a run whose pitch joints never move is the planar ledger."""
    from snake_model.energy import EnergyAccumulator, EnergyFigures, PitchWorkEnergy
    acc, still = EnergyAccumulator(2), EnergyAccumulator(2)
    tau, rate, hat = np.zeros(2), np.zeros(2), np.full(2, 2.0)
    for t in np.linspace(0.0, 1.0, 11):
        acc.add(float(t), tau, rate, hat, np.array([0.5, -0.5]))
        still.add(float(t), tau, rate, hat, np.zeros(2))
    moving, planar = acc.ledger(), still.ledger()
    np.testing.assert_allclose(moving.pitch_work, [1.0, 0.0], rtol=1e-12)
    assert planar.pitch_work is None
    f, f0 = moving.figures(), planar.figures()
    assert isinstance(f, PitchWorkEnergy) and isinstance(f0, EnergyFigures)
    assert f.E_pitch == pytest.approx(f0.E_pitch + 1.0, rel=1e-12)
    assert f.E_total == pytest.approx(f0.E_total + 1.0, rel=1e-12)
    assert f.under("motor").E_pitch == pytest.approx(f0.under("motor").E_pitch + 1.0)
    e_yaw, e_pitch = moving.per_joint()
    np.testing.assert_allclose(e_pitch - planar.per_joint()[1], [1.0, 0.0], rtol=1e-12)

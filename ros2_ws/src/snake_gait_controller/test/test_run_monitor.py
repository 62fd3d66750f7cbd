"""RunMonitor, the energy monitor's logic without rclpy: the end of a run, the ledger under
each reading, gait segments in the summary, bad samples refused."""

import math

import numpy as np
import pytest
from snake_gait_controller.run_monitor import GaitSegment, RunMonitor
from snake_model.energy import R_PITCH, R_YAW

NS = 1_000_000_000


def feed(mon: RunMonitor, steps: int, dt: float = 0.01) -> None:
    k = mon.links - 1
    for i in range(steps):
        stamp = round(i * dt * NS)
        mon.on_cm(stamp, 0.001 * i, 0.0)
        mon.on_joint_state(stamp, np.full(k, 0.2), np.full(k, 1.0), np.full(k, 0.1))


def test_run_ends_after_periods_of_the_first_gait():
    mon = RunMonitor(4, periods=1.0)
    mon.on_targets(GaitSegment(0, "sidewinding", 1.0, 2 * math.pi, 2.0, 1.0))  # period 1 s
    feed(mon, 150)
    assert mon.ended and mon.end_stamp == NS
    s = mon.summary(complete=True)
    assert s["t_end"] == pytest.approx(1.0) and s["steps"] == 100
    assert s["distance"] == pytest.approx(0.1) and s["complete"] is True


def test_gait_change_is_listed_with_its_step():
    """The labels say what the run started with; each run-time change follows, from its step."""
    mon = RunMonitor(4)
    mon.on_targets(GaitSegment(0, "sidewinding", 1.0, 5.0, 2.0, 1.0))
    mon.on_targets(GaitSegment(1, "sidewinding", 1.0, 5.0, 2.0, 1.0))  # same gait: no change
    assert "changes" not in mon.summary(complete=False)
    mon.on_targets(GaitSegment(300, "sinus_lifting", 0.7, 2.0, 2.0, 0.92))
    mon.on_targets(GaitSegment(200, "lateral_undulation", 0.7, 2.0, 2.0, 1.0))  # stale step
    s = mon.summary(complete=False)
    assert s["gait"] == "sidewinding" and s["alpha"] == 1.0
    assert s["changes"] == [{"step": 300, "gait": "sinus_lifting", "alpha": 0.7, "omega": 2.0,
                             "T": 2.0, "k_phi": 0.92}]


def test_motor_reading_divides_the_heats():
    joint, motor = RunMonitor(4, "joint"), RunMonitor(4, "motor")
    for mon in (joint, motor):
        feed(mon, 20)
    a, b = joint.figures().energy, motor.figures().energy
    assert b.E_yaw_heat == a.E_yaw_heat / R_YAW**2 and b.E_pitch == a.E_pitch / R_PITCH**2
    assert b.E_yaw_work == a.E_yaw_work > 0


def test_bad_samples_are_refused_without_changing_the_ledger():
    mon = RunMonitor(4)
    feed(mon, 3)
    before = mon.figures().energy
    with pytest.raises(ValueError, match="increase"):
        mon.on_joint_state(0, np.ones(3), np.ones(3), np.ones(3))
    with pytest.raises(ValueError, match="non-finite"):
        mon.on_cm(5 * NS, math.nan, 0.0)
    assert mon.figures().energy == before


def test_unknown_reading_refused():
    with pytest.raises(ValueError, match="energy_reading"):
        RunMonitor(4, "shaft")


def test_run_length_and_reading_cannot_change_at_run_time():
    """A run-time change of duration or periods was accepted and had no effect: they are
    read-only now (rclpy refuses the set), like the energy reading."""
    from snake_gait_controller.monitor_interface import monitor_params
    params = {p.name: p for p in monitor_params()}
    assert all(params[k].read_only for k in ("duration", "periods", "energy_reading"))
    assert params["energy_reading"].choices == ("joint", "motor")


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

anything = st.floats(allow_nan=True, allow_infinity=True)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(events=st.lists(st.tuples(st.sampled_from(["joint", "cm", "targets", "forces"]),
                                 st.integers(-10**12, 10**12), anything, anything),
                       max_size=30))
def test_fuzz_monitor_inputs(events):
    """Random stamps, NaN, inf and huge values: only ValueError is raised, and a run whose
    figures are not finite is never marked complete."""
    mon = RunMonitor(4, periods=1.0)
    for kind, stamp, a, b in events:
        try:
            if kind == "joint":
                mon.on_joint_state(abs(stamp), np.full(3, a), np.full(3, b), np.full(3, a))
            elif kind == "cm":
                mon.on_cm(stamp, a, b)
            elif kind == "targets":
                mon.on_targets(GaitSegment(stamp % 1000, "sidewinding", a, b, 2.0, 1.0))
            else:
                mon.on_normal_forces(bool(stamp % 2), a, b)
        except ValueError:
            pass
    s = mon.summary(complete=mon.ended)
    if s["complete"]:  # never with a non-finite figure
        assert all(math.isfinite(s[k]) for k in ("E_total", "E_yaw", "E_pitch", "distance",
                                                 "speed"))


def test_a_foreign_sample_stamped_at_t_end_neither_ends_nor_fakes_the_run():
    """One joint state and one CM sample stamped t_end (the CM 100 m away),
    sent after t = 0.5 s of a 1 s run, are off the step grid: refused, the run goes on to its
    real end with the real CM, and the summary says it is not clean."""
    mon = RunMonitor(4, periods=1.0, control_period=0.01)
    mon.on_targets(GaitSegment(0, "sidewinding", 1.0, 2 * math.pi, 2.0, 1.0))
    feed(mon, 50)
    with pytest.raises(ValueError, match="step grid"):
        mon.on_cm(NS, 100.0, 0.0)
    with pytest.raises(ValueError, match="step grid"):
        mon.on_joint_state(NS, np.full(3, 0.2), np.full(3, 1.0), np.full(3, 0.1))
    assert not mon.ended
    for i in range(50, 101):
        stamp = round(i * 0.01 * NS)
        mon.on_cm(stamp, 0.001 * i, 0.0)
        mon.on_joint_state(stamp, np.full(3, 0.2), np.full(3, 1.0), np.full(3, 0.1))
    assert mon.ended
    s = mon.summary(complete=True)
    assert s["distance"] == pytest.approx(0.1) and s["complete"] is True
    assert s["clean"] is False and any("off the step grid" in f for f in s["faults"])


def test_cm_samples_at_the_view_rate_are_on_the_grid_and_end_at_t_end():
    """The CM goes out every m-th step (the simulator's view rate) and at the closing state:
    the run ends clean on the exact end CM; a CM sample between the views is a fault."""
    def run(extra: int | None = None) -> dict:
        mon = RunMonitor(4, duration=0.995, control_period=0.01)  # the last step 5 ms long
        for i in range(101):
            stamp = round(min(i * 0.01, 0.995) * NS)
            if i % 4 == 0 or i == 100:
                mon.on_cm(stamp, 0.001 * i, 0.0)
            if extra == i:
                with pytest.raises(ValueError, match="step grid"):
                    mon.on_cm(stamp, 0.001 * i, 0.0)
            mon.on_joint_state(stamp, np.full(3, 0.2), np.full(3, 1.0), np.full(3, 0.1))
        assert mon.ended
        return mon.summary(complete=True)
    s = run()
    assert s["clean"] is True and s["cm_end"] == [pytest.approx(0.1), 0.0]
    assert s["distance"] == pytest.approx(0.1)
    s = run(extra=50)  # sample 13 of the view grid would be step 52
    assert s["clean"] is False and any("off the step grid" in f for f in s["faults"])
    # a free run steps on past its end: its closing state, the first step at or past t_end
    # (step 63 of a 0.625 s run), need not be on the views' grid
    mon = RunMonitor(4, duration=0.625, control_period=0.01, mode="free_run")
    for i in range(70):
        stamp = round(i * 0.01 * NS)
        if i % 4 == 0 or i == 63:
            mon.on_cm(stamp, 0.001 * i, 0.0)
        mon.on_joint_state(stamp, np.full(3, 0.2), np.full(3, 1.0), np.full(3, 0.1))
    s = mon.summary(complete=mon.ended)
    assert mon.ended and s["clean"] is True and s["cm_end"] == [pytest.approx(0.063), 0.0]


def test_conflicting_commands_seen_by_the_monitor_make_the_run_not_clean():
    """A second, different mask for a step (a hostile one published ahead
    of the gait's) is a fault in the summary, whoever took which."""
    mon = RunMonitor(4, duration=0.02, control_period=0.01)
    assert mon.on_command("gait/yaw_targets", 5, b"\x01\x01\x01\x01") is None
    assert mon.on_command("gait/yaw_targets", 5, b"\x01\x00\x01\x01") is not None
    feed(mon, 3)
    s = mon.summary(complete=True)
    assert s["clean"] is False and "conflicting gait/yaw_targets" in s["faults"][0]


def test_infeasible_steps_are_a_result_and_other_fallback_a_fault():
    mon = RunMonitor(4, duration=0.03, control_period=0.01)
    mon.on_torques(1, solved=False)
    for k in range(4):
        mon.on_normal_forces(k == 1, 0.1, 0.5, step=k)
        mon.on_normal_forces(k == 1, 0.1, 0.5, step=k)  # a step counts once
    feed(mon, 4)
    s = mon.summary(complete=True)
    assert (s["status"], s["infeasible_steps"], s["fallback_steps"]) == ("infeasible", 1, 0)
    assert s["clean"] is True
    mon.on_normal_forces(True, 0.1, 0.5, step=2)  # torques missing: a fault in lockstep
    assert mon.summary(complete=True)["clean"] is False

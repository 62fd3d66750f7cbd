"""The simulator's stepping without ROS: lockstep handshake, fallback, conflicts, closing target."""

import numpy as np
import pytest
from snake_model.engine.control_step import Physics
from snake_model.physics.robot import Robot
from snake_ros_common.commands import Target, Torques
from snake_sim.stepping import CONFLICT_EXIT, Stepper
from test_commands import pitch_torques, yaw_targets

N = 16


class Out:
    def __init__(self) -> None:
        self.states, self.clocks, self.statuses, self.closing = [], [], [], []

    def publish(self, k, t, y, tau, contact, step_contact, last=False, **kw) -> None:
        self.states.append((k, t, step_contact.fallback))
        if last:
            self.closing.append((k, t))

    def publish_clock(self, t) -> None:
        self.clocks.append(t)

    def status(self, level, message, k, t) -> None:
        self.statuses.append((level, message))


class Log:
    def __init__(self) -> None:
        self.lines = []

    def info(self, m, **kw) -> None:
        self.lines.append(('info', m))

    def warning(self, m, **kw) -> None:
        self.lines.append(('warn', m))

    def error(self, m, **kw) -> None:
        self.lines.append(('error', m))


VALUES = dict(max_ahead=1000, torque_timeout=3600.0, command_timeout=2.0, mode='lockstep',
              control_period=0.01, force_residual_tol=1e-6)


def stepper(**values) -> tuple[Stepper, Out, Log]:
    robot = Robot(n=N)
    out, log = Out(), Log()
    s = Stepper(Physics(robot, 0.1, 0.5, 400.0, 40.0, 0.01), {**VALUES, **values}, out, log,
                {})
    s.torque_seen = True  # a torque node was there and is gone (torque_source: False)
    return s, out, log


def give_target(s: Stepper, msg) -> None:
    target = s.accept('/gait/yaw_targets', lambda: Target(msg, N), s.cmd.targets)
    if target is not None:
        s.on_target(target)
    s.advance()


def give_torques(s: Stepper, msg) -> None:
    s.accept('/torque/pitch_torques', lambda: Torques(msg, s.physics.robot, 1e-6),
             s.cmd.torques)
    s.advance()


def test_a_step_waits_for_both_targets_and_its_torques() -> None:
    s, out, _ = stepper()
    give_target(s, yaw_targets(0))
    give_torques(s, pitch_torques(yaw_targets(0)))
    assert s.k == 0 and not out.states  # target 1 missing
    give_target(s, yaw_targets(1))
    assert s.k == 1 and out.states == [(0, 0.0, False)]
    assert s.t == pytest.approx(0.01)
    give_target(s, yaw_targets(2))
    assert s.k == 1 and s.cmd.missing(1) == ['PitchTorques 1 from /torque']


def test_missing_torques_fall_back_once_then_recover() -> None:
    s, out, log = stepper(torque_timeout=0.0, command_timeout=0.0)
    for k in range(3):
        give_target(s, yaw_targets(k))
    assert s.k == 2 and [st[2] for st in out.states] == [True, True]
    assert [lv for lv, _ in out.statuses].count('warn') == 1
    give_torques(s, pitch_torques(yaw_targets(2)))
    give_target(s, yaw_targets(3))
    assert out.states[-1] == (2, pytest.approx(0.02), False)
    assert out.statuses[-1] == ('ok', 'recovered: valid pitch torques')


def test_torques_for_another_shape_are_not_used() -> None:
    s, out, _ = stepper(torque_timeout=0.0, command_timeout=0.0)
    give_target(s, yaw_targets(0))
    other = pitch_torques(yaw_targets(5))  # step 5's shape, sent as step 0
    other.step = 0
    give_torques(s, other)
    assert 0 in s.cmd.torques
    give_target(s, yaw_targets(1))
    assert out.states[0][2] is True
    assert 'for another shape' in out.statuses[-1][1]


def test_torques_for_another_mask_are_not_used() -> None:
    """PitchTorques in equilibrium for the step's shape but another mask than the one the
    YawTargets carry: the step falls back, it does not take the torque node's mask."""
    s, out, _ = stepper(torque_timeout=0.0, command_timeout=0.0)
    target = yaw_targets(0)
    target.grounded = [True] * (N - 1) + [False]
    give_target(s, target)
    give_torques(s, pitch_torques(yaw_targets(0)))  # solved for every link grounded
    assert 0 in s.cmd.torques
    give_target(s, yaw_targets(1))
    assert out.states[0][2] is True
    assert 'for another mask' in out.statuses[-1][1]


def test_conflicting_targets_are_refused_and_mark_the_run() -> None:
    s, out, log = stepper()
    give_target(s, yaw_targets(0))
    hostile = yaw_targets(0)
    hostile.phi = (np.asarray(hostile.phi) + 0.05).tolist()
    give_target(s, hostile)
    assert s.exit_code == CONFLICT_EXIT
    assert out.statuses[-1][0] == 'error' and 'conflicting' in out.statuses[-1][1]
    assert np.array_equal(s.cmd.targets.get(0).ref[0], yaw_targets(0).phi)


def test_malformed_and_far_commands_are_dropped_with_a_warning() -> None:
    s, _, log = stepper(max_ahead=10)
    bad = yaw_targets(0)
    bad.dt = -1.0
    give_target(s, bad)
    give_target(s, yaw_targets(50))
    assert s.y is None and len(s.cmd.targets) == 0
    warned = [m for lv, m in log.lines if lv == 'warn']
    assert warned[0].startswith('dropped /gait/yaw_targets: dt:')
    assert 'max_ahead is 10' in warned[1]


def test_the_closing_target_ends_the_run_at_its_time() -> None:
    s, out, _ = stepper(torque_timeout=0.0, command_timeout=0.0)
    give_target(s, yaw_targets(0))
    last = yaw_targets(1, dt=0.0, last=True)
    give_target(s, last)
    assert s.finished and out.states[-1][:2] == (1, 0.01)
    assert out.statuses[-1][1].startswith('finished at t=0.010000 s after 1 steps')


def test_lockstep_waits_for_a_torque_node_in_the_graph_whatever_the_timeout() -> None:
    s, out, _ = stepper(torque_timeout=0.0, command_timeout=0.0)
    s.torque_source = lambda: True  # a torque node is there: slow, not gone
    for k in range(3):
        give_target(s, yaw_targets(k))
    assert s.k == 0 and not out.states
    bad = pitch_torques(yaw_targets(0))
    bad.p = [-1.0] * N  # malformed torques for step 0: that step may fall back
    s.accept('/torque/pitch_torques', lambda: Torques(bad, s.physics.robot, 1e-6),
             s.cmd.torques, 0)
    s.advance()
    assert s.k == 1 and out.states == [(0, 0.0, True)]
    give_torques(s, pitch_torques(yaw_targets(1)))
    assert s.k == 2 and out.states[-1][2] is False


def test_lockstep_waits_for_a_torque_node_not_yet_discovered() -> None:
    s, out, _ = stepper(torque_timeout=0.0, command_timeout=0.0)
    s.torque_seen = False  # none discovered yet
    give_target(s, yaw_targets(0))
    give_target(s, yaw_targets(1))
    assert s.k == 0 and s.waiting().endswith('for: PitchTorques 0 from /torque')
    s.torque_source = lambda: True
    s.advance()
    assert s.k == 0 and s.torque_seen
    s.torque_source = lambda: False  # it was there and is gone: torque_timeout
    s.advance()
    assert s.k == 1 and out.states[0][2] is True


def test_a_free_run_publishes_its_closing_state_once_at_the_closing_target() -> None:
    """Free-run steps on past its end; the first state at or past the closing target's time is
    the run's end (the monitor's last sample), so it goes out as the closing state (on every
    view), once."""
    s, out, _ = stepper(mode='free_run', torque_timeout=0.0)
    for msg in [*(yaw_targets(k) for k in range(3)), yaw_targets(3, dt=0.0, last=True)]:
        s.on_target(s.accept('/gait/yaw_targets', lambda m=msg: Target(m, N), s.cmd.targets))
    for _ in range(6):
        s.tick()
    assert [k for k, _t, _f in out.states] == list(range(6))
    assert out.closing == [(3, pytest.approx(0.03))]

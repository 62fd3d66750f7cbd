"""The simulator node in this process (rclpy, a private domain): its parameter table, run-time
changes reaching the physics, the stepper and the free-run timer, a lockstep step that goes out
once its commands are in (malformed ones dropped before), /sim/reset, and a bad start-up
parameter. The graph around it is tests/' business."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _node_harness import Harness, check_table, counting, private_domain, run_main
from sensor_msgs.msg import JointState
from snake_model.physics.environments import ENVIRONMENTS
from snake_model.physics.robot import Robot
from snake_model.physics.statics import EquilibriumSolver
from snake_msgs.msg import NormalForces, PitchTorques, YawTargets
from snake_ros_common.message_fields import set_stamp
from snake_ros_common.qos import COMMAND_QOS, STATE_QOS
from snake_sim import simulator_node
from snake_sim.simulator_node import SimulatorNode
from snake_sim.simulator_params import simulator_params
from std_srvs.srv import Trigger

pytestmark = [pytest.mark.ros, pytest.mark.ros_in_process]
R = Robot()  # the node's default robot (16 links)
DT, ALPHA, OMEGA = 0.01, 0.6, 5.0
STATE = ('/clock', '/sim/joint_states', '/sim/normal_forces', '/sim/base_odom', '/sim/cm_odom',
         '/sim/markers')


@pytest.fixture(scope='module', autouse=True)
def domain():
    with private_domain() as d:
        yield d


def _shape(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A travelling wave of joint angles and its exact rates at time t."""
    s = OMEGA * t + 0.8 * np.arange(R.n - 1)
    return ALPHA * np.sin(s), ALPHA * OMEGA * np.cos(s), -ALPHA * OMEGA ** 2 * np.sin(s)


def targets(step: int) -> YawTargets:
    t = step * DT
    phi, phi_dot, phi_ddot = _shape(t)
    m = YawTargets(step=step, gait='lateral_undulation', alpha=ALPHA, omega=OMEGA, t_shape=2.0,
                   k_phi=0.0, phase=OMEGA * t, time=t, dt=DT, phi=phi.tolist(),
                   phi_dot=phi_dot.tolist(), phi_ddot=phi_ddot.tolist(),
                   phi_hold=_shape(t + 0.5 * DT)[0].tolist(), grounded=[True] * R.n)
    set_stamp(m.header.stamp, t)
    return m


def torques(y: YawTargets) -> PitchTorques:
    """The equilibrium of the held shape, every link grounded (as the torque node answers)."""
    grounded = np.asarray(y.grounded, dtype=bool)
    eq = EquilibriumSolver(R.n, R.m, R.l, R.g).solve(np.asarray(y.phi_hold), grounded)
    assert eq.solved
    out = PitchTorques(step=y.step, status=PitchTorques.STATUS_SOLVED, phi=y.phi_hold,
                       grounded=grounded.tolist(), tau_hat=eq.tau_hat.tolist(),
                       n_roll=eq.n_roll.tolist(), f=eq.f.tolist(), p=eq.p.tolist())
    out.header.stamp = y.header.stamp
    return out


def test_declares_its_parameter_table() -> None:
    with Harness(SimulatorNode) as h:
        check_table(h.node, simulator_params())


def test_run_time_changes_reach_the_physics_and_the_stepper() -> None:
    with Harness(SimulatorNode) as h:
        p = h.node.physics
        assert all(r.successful for r in h.set(env='c'))
        assert (p.c_xo, p.c_yo) == ENVIRONMENTS['c']
        assert all(r.successful for r in h.set(env='', c_xo=0.25, c_yo=0.75, k_p=100.0,
                                               k_d=10.0, integration_step=0.005))
        assert (p.c_xo, p.c_yo, p.k_p, p.k_d, p.h_max) == (0.25, 0.75, 100.0, 10.0, 0.005)
        (res,) = h.set(c_yo=-1.0)  # refused: nothing changes
        assert not res.successful and 'c_yo' in res.reason and p.c_yo == 0.75



def test_a_run_time_max_ahead_bounds_the_next_commands() -> None:
    with Harness(counting(SimulatorNode, 'on_targets')) as h:
        yaw = h.publisher('/gait/yaw_targets', YawTargets, COMMAND_QOS)
        assert all(r.successful for r in h.set(max_ahead=5))
        yaw.publish(targets(6))  # 6 steps ahead of step 0: dropped
        yaw.publish(targets(5))
        h.spin_for_calls('on_targets', 2)
        assert sorted(h.node.sim.cmd.targets.by_step) == [5]


def test_the_free_run_timer_follows_the_real_time_factor() -> None:
    with Harness(SimulatorNode, {'mode': 'free_run'}) as h:
        (tick,) = [t for t in h.node.timers if abs(t.timer_period_ns - DT * 1e9) <= 1]
        assert all(r.successful for r in h.set(real_time_factor=4.0))
        assert abs(tick.timer_period_ns - DT / 4.0 * 1e9) <= 1
        (res,) = h.set(real_time_factor=0.0)  # refused: the tick stays
        assert not res.successful and abs(tick.timer_period_ns - DT / 4.0 * 1e9) <= 1


def _bad_targets() -> list[YawTargets]:
    nan, stamp, far, short = targets(0), targets(0), targets(2000), targets(1)
    nan.phi[2] = math.nan
    stamp.header.stamp.sec = 1  # not the step's time
    short.phi_hold = short.phi_hold[:-1]
    return [nan, stamp, far, short]  # far: 2000 steps ahead, over max_ahead (1000)


def _bad_torques() -> list[PitchTorques]:
    short, heavy = torques(targets(0)), torques(targets(0))
    short.p = short.p[:-1]
    heavy.p = [2.0 * v for v in heavy.p]  # not in equilibrium with its tau_hat
    return [short, heavy]


def test_malformed_commands_are_dropped_and_a_step_goes_out_once_its_commands_are_in() -> None:
    node = counting(SimulatorNode, 'on_targets', 'on_torques')
    with Harness(node, {'torque_timeout': 3600.0}) as h:
        sim = h.node.sim
        nfs = h.listen('/sim/normal_forces', NormalForces, STATE_QOS)
        jss = h.listen('/sim/joint_states', JointState, STATE_QOS)
        assert not h.call(Trigger, '/sim/reset', Trigger.Request()).success  # no targets yet
        yaw = h.publisher('/gait/yaw_targets', YawTargets, COMMAND_QOS)
        pitch = h.publisher('/torque/pitch_torques', PitchTorques, COMMAND_QOS)
        for m in _bad_targets():
            yaw.publish(m)
        h.spin_for_calls('on_targets', 4)
        assert sim.y is None and len(sim.cmd.targets) == 0
        assert all(h.node.publish_counts[t] == 0 for t in STATE), h.node.publish_counts
        y0, y1 = targets(0), targets(1)
        yaw.publish(y0)
        yaw.publish(y1)
        h.spin_for_calls('on_targets', 6)
        assert sim.y is not None and sorted(sim.cmd.targets.by_step) == [0, 1]
        for m in _bad_torques():
            pitch.publish(m)
        h.spin_for_calls('on_torques', 2)
        assert sim.k == 0 and len(sim.cmd.torques) == 0 and not nfs and not jss
        pt = torques(y0)
        pitch.publish(pt)
        h.spin_until(lambda: nfs and jss, 'the state of step 0')
        (nf,), (js,) = nfs, jss
        assert nf.step == 0 and not nf.fallback and nf.header.stamp == y0.header.stamp
        assert np.array_equal(nf.p, pt.p) and list(nf.grounded) == list(pt.grounded)
        assert (nf.c_xo, nf.c_yo) == (0.1, 0.5)
        assert np.array_equal(np.asarray(js.position)[:R.n - 1], y0.phi)  # the initial state
        assert sim.k == 1
        # the harness's peer ('test_peer') published both inputs: foreign to the topic table
        #, the run is not clean, and /sim/status says so
        h.spin_until(lambda: sim.exit_code == 3, 'the foreign publisher seen')
        res = h.call(Trigger, '/sim/reset', Trigger.Request())
        assert res.success and 'step 1' in res.message


def test_bad_start_parameter_is_one_line_and_exit_2(capfd) -> None:
    assert run_main(simulator_node.main, {'integration_step': 0.0}) == 2
    err = capfd.readouterr().err
    lines = [ln for ln in err.splitlines() if 'integration_step' in ln]
    assert len(lines) == 1 and lines[0].startswith('error: ') and '[1e-05, 1]' in lines[0], err
    assert 'Traceback' not in err


def test_subscribes_to_what_the_topic_table_says() -> None:
    """The table's subscribers (bench/bench_graph.py counts the deliveries by it)."""
    from snake_ros_common.topics import TOPICS, resolve
    with Harness(SimulatorNode) as h:
        got = {s.topic_name for s in h.node.subscriptions}
    assert got == {resolve(t.name) for t in TOPICS.values() if 'simulator' in t.subscribers}

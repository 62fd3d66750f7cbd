"""The energy monitor node in this process (rclpy, a private domain): its parameter table, the
EnergyState of each joint state (malformed ones dropped), gait changes counted only from valid
YawTargets, the end of a run of given duration (summary and bag), the drain after a signal, and
bad start-up parameters. The graph around it is tests/' business."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from _gait_messages import generator, step_message
from _graph_tools import read_bag
from _node_harness import Harness, check_table, counting, private_domain, run_main
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from snake_gait_controller import energy_monitor_node
from snake_gait_controller.energy_monitor_node import EnergyMonitorNode
from snake_gait_controller.monitor_interface import ENERGY_TOPIC, RELIABLE, TOPICS, monitor_params
from snake_msgs.msg import EnergyState, NormalForces
from snake_ros_common.message_fields import set_stamp

pytestmark = [pytest.mark.ros, pytest.mark.ros_in_process]
N, DT = 4, 0.01
CALLBACKS = ('on_joint_states', 'on_cm', 'on_targets', 'on_forces')


@pytest.fixture(scope='module', autouse=True)
def domain():
    with private_domain() as d:
        yield d


def joint_state(k: int) -> JointState:
    """Sample k: yaw torques and rates that do work, pitch torques (effort = tau, tau_hat)."""
    j = np.arange(1, N)
    m = JointState(effort=[*(0.1 * j * (k + 1)), *(0.05 * j)],
                   velocity=[*(0.2 * j), *np.zeros(N - 1)], position=[0.0] * (2 * N - 2))
    set_stamp(m.header.stamp, k * DT)
    return m


def cm(k: int, x: float) -> Odometry:
    m = Odometry()
    set_stamp(m.header.stamp, k * DT)
    m.pose.pose.position.x = x
    return m


def _publishers(h: Harness) -> dict:
    return {t: h.publisher(t, TOPICS[t[1:]][0], TOPICS[t[1:]][2]) for t in
            ('/sim/joint_states', '/sim/cm_odom', '/gait/yaw_targets', '/sim/normal_forces')}


def test_declares_its_parameter_table() -> None:
    with Harness(EnergyMonitorNode) as h:
        check_table(h.node, monitor_params())


def test_each_joint_state_gives_an_energy_state_and_the_run_ends(tmp_path) -> None:
    bag = tmp_path / 'bag'
    params = {'links': N, 'duration': 2 * DT, 'drain_time': 0.0, 'bag_path': str(bag)}
    with Harness(counting(EnergyMonitorNode, *CALLBACKS), params) as h:
        node = h.node
        out = h.listen(ENERGY_TOPIC, EnergyState, RELIABLE)
        pub = _publishers(h)
        gen = generator(links=N, alpha=0.4)
        changed = generator(links=N, alpha=0.4, gait='sinus_lifting')
        changed.next()  # from step 1 on
        y0, y1, y2 = (step_message(g.next()) for g in (gen, changed, changed))
        y1.phi[0] = math.nan  # a gait change in a malformed message: not a change
        for y in (y0, y1, y2):
            pub['/gait/yaw_targets'].publish(y)
        pub['/sim/normal_forces'].publish(NormalForces(step=0, c_xo=0.2, c_yo=0.7))
        short, nan = joint_state(0), joint_state(0)
        short.effort = short.effort[:-1]
        nan.velocity[1] = math.nan
        for m in (short, nan, joint_state(0), joint_state(1), joint_state(1)):
            pub['/sim/joint_states'].publish(m)  # the second sample 1: time not increasing
        h.spin_for_calls('on_joint_states', 5)
        h.spin_until(lambda: len(out) == 2, 'two EnergyStates')
        h.spin_for_calls('on_targets', 3)
        assert [s.step for s in node.run.segments] == [0, 2]  # y1 dropped, y2 a change
        assert node.run.energy.samples == 2 and node.publish_counts == {'/energy/state': 2}
        assert [(e.step, e.header.stamp) for e in out] == [
            (0, joint_state(0).header.stamp), (1, joint_state(1).header.stamp)]
        assert 0.0 < out[1].e_total == node.run.figures().energy.E_total
        bad_cm = cm(0, math.nan)
        for m in (bad_cm, cm(0, 0.0), cm(1, 0.001), cm(2, 0.003)):
            pub['/sim/cm_odom'].publish(m)
        pub['/sim/joint_states'].publish(joint_state(2))  # t = duration: the run ends
        h.spin_until(lambda: node.stop_requested, 'the end of the run')
        assert sorted(node.run.cm) == [0, 10_000_000, 20_000_000] and len(out) == 3
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert summary['complete'] and summary['steps'] == 2 and summary['bag'] == str(bag)
    assert summary['E_total'] == out[-1].e_total and summary['distance'] == 0.003
    assert (summary['c_xo'], summary['c_yo']) == (0.2, 0.7)
    assert [c['step'] for c in summary['changes']] == [2]
    msgs, counts = read_bag(bag)  # every message as it came, and the EnergyStates
    assert counts['/sim/joint_states'] == 6 and counts['/energy/state'] == 3
    assert counts['/gait/yaw_targets'] == 3 and counts['/sim/cm_odom'] == 4


def test_a_signal_drains_for_the_drain_time_as_set_at_run_time(tmp_path) -> None:
    params = {'links': N, 'summary_path': str(tmp_path / 's.json')}
    with Harness(EnergyMonitorNode, params) as h:
        assert all(r.successful for r in h.set(drain_time=1.5))
        h.node._on_signal(2, None)  # what SIGINT does, without a signal
        assert h.node.interrupted and h.node.stop_requested and h.node.drain_on_stop == 1.5
        h.node.close()
    assert json.loads((tmp_path / 's.json').read_text())['complete'] is False


@pytest.mark.parametrize('name,value,allowed', [
    ('periods', -1.0, '[0, 1e+06]'), ('energy_reading', 'shaft', "'joint'")])
def test_bad_start_parameter_is_one_line_and_exit_2(name, value, allowed, capfd) -> None:
    assert run_main(energy_monitor_node.main, {name: value}) == 2
    err = capfd.readouterr().err
    lines = [ln for ln in err.splitlines() if name in ln]
    assert len(lines) == 1 and lines[0].startswith('error: ') and allowed in lines[0], err
    assert 'Traceback' not in err


def test_an_existing_bag_path_is_one_line_and_exit_2(tmp_path, capfd) -> None:
    (tmp_path / 'bag').mkdir()
    assert run_main(energy_monitor_node.main, {'bag_path': str(tmp_path / 'bag')}) == 2
    err = capfd.readouterr().err
    lines = [ln for ln in err.splitlines() if 'bag_path' in ln]
    assert len(lines) == 1 and lines[0].startswith("error: parameter 'bag_path'"), err
    assert 'Traceback' not in err

"""The torque node in this process (rclpy, a private domain): its parameter table, the answer to a
YawTargets (shape and mask), malformed and conflicting commands, the wait_for gate and a
bad start-up parameter. The graph around it is tests/' business."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _gait_messages import generator, step_message
from _node_harness import Harness, check_table, counting, private_domain, run_main
from snake_gait_controller import torque_node
from snake_gait_controller.torque_node import TorqueNode
from snake_model.physics.robot import Robot
from snake_msgs.msg import PitchTorques, YawTargets
from snake_ros_common.parameters import counts_param, robot_params
from snake_ros_common.qos import COMMAND_QOS

pytestmark = [pytest.mark.ros, pytest.mark.ros_in_process]
OUT = '/torque/pitch_torques'


@pytest.fixture(scope='module', autouse=True)
def domain():
    with private_domain() as d:
        yield d


def _wired(h: Harness):
    """(answers, yaw publisher) of a harness around the torque node."""
    out = h.listen(OUT, PitchTorques, COMMAND_QOS)
    return out, h.publisher('/gait/yaw_targets', YawTargets, COMMAND_QOS)


def test_declares_its_parameter_table() -> None:
    with Harness(TorqueNode) as h:
        check_table(h.node, [*robot_params(), counts_param()], extra=('wait_for',))
        d = h.node.describe_parameter('wait_for')
        assert 'torque/pitch_torques' in d.description and not d.read_only
        assert h.value('wait_for') == ''


def test_a_step_is_answered_with_the_weight_carried() -> None:
    gen = generator(gait='sinus_lifting')
    s0 = gen.next()
    y = m = step_message(s0)  # the mask travels in the targets
    with Harness(TorqueNode, peer='gait') as h:  # the gait's name: the topics' own publisher
        out, yaw = _wired(h)
        yaw.publish(y)
        h.spin_until(lambda: out, 'PitchTorques 0')
        (pt,) = out
        r = Robot()
        assert pt.step == 0 and pt.status == PitchTorques.STATUS_SOLVED and pt.reason == ''
        assert pt.header.stamp == y.header.stamp
        assert np.array_equal(pt.phi, s0.phi_hold) and list(pt.grounded) == list(m.grounded)
        p = np.asarray(pt.p)
        assert not all(m.grounded)  # sinus lifting lifts links: p = 0 there
        assert np.all(p[~np.asarray(m.grounded)] == 0.0) and np.all(p >= -1e-9)
        assert math.isclose(p.sum(), r.n * r.m * r.g, rel_tol=1e-9)  # eq 35: the weight
        assert len(pt.tau_hat) == len(pt.n_roll) == len(pt.f) == r.n - 1
        assert h.node.publish_counts == {OUT: 1} and h.node.exit_code == 0


def _malformed(y: YawTargets) -> list:
    bad = [YawTargets(**{f: getattr(y, f) for f in y.get_fields_and_field_types()})
           for _ in range(4)]
    bad[0].phi_hold[3] = math.nan
    bad[1].phi = bad[1].phi[:-1]  # n - 2 angles
    bad[2].gait = 'crawling'
    bad[3].grounded = list(y.grounded)[:-1]  # n - 1 mask values
    return bad


def test_malformed_commands_are_dropped_and_a_later_valid_one_answered() -> None:
    y = step_message(generator().next())
    bad_y = _malformed(y)
    with Harness(counting(TorqueNode, 'on_targets'), peer='gait') as h:
        out, yaw = _wired(h)
        for msg in bad_y:
            yaw.publish(msg)
        h.spin_for_calls('on_targets', len(bad_y))
        node = h.node
        assert not out and node.publish_counts == {OUT: 0}
        assert len(node.targets) == 0 and not node.solved_steps
        yaw.publish(y)
        h.spin_until(lambda: out, 'PitchTorques 0 after the malformed ones')
        assert [pt.step for pt in out] == [0] and out[0].status == PitchTorques.STATUS_SOLVED
        assert node.exit_code == 0  # had a malformed one been kept, these would conflict


@pytest.mark.parametrize('other', ['shape', 'mask'])
def test_a_second_different_command_for_a_step_is_refused(other) -> None:
    y = step_message(generator().next())
    if other == 'shape':
        y2 = step_message(generator(alpha=1.2).next())  # step 0 of another shape
    else:  # the same targets with another mask
        y2 = step_message(generator().next())
        y2.grounded = [not g for g in y.grounded]
    with Harness(counting(TorqueNode, 'on_targets'), peer='gait') as h:
        out, yaw = _wired(h)
        yaw.publish(y)
        h.spin_until(lambda: out, 'PitchTorques 0')
        yaw.publish(y)  # an identical repeat: ignored, not a conflict
        h.spin_for_calls('on_targets', 2)
        assert h.node.exit_code == 0
        yaw.publish(y2)
        h.spin_for_calls('on_targets', 3)
        assert h.node.exit_code == 3 and len(out) == 1
        assert np.array_equal(h.node.targets.get(0).phi_hold, y.phi_hold)  # the first kept
        assert np.array_equal(h.node.targets.get(0).grounded, y.grounded)


def _stored_not_answered(h: Harness, y: YawTargets) -> None:
    h.publisher('/gait/yaw_targets', YawTargets, COMMAND_QOS).publish(y)
    h.spin_until(lambda: 0 in h.node.targets, 'the step stored')
    h.spin_for_calls('try_start', h.node.calls['try_start'] + 2)  # the gate looked again
    assert not h.node.ready and h.node.publish_counts == {OUT: 0}


def test_a_step_waits_for_the_wait_for_nodes() -> None:
    y = step_message(generator().next())
    node = counting(TorqueNode, 'try_start')
    with Harness(node, {'wait_for': 'simulator'}, peer='simulator') as h:
        _stored_not_answered(h, y)
        out = h.listen(OUT, PitchTorques, COMMAND_QOS)  # 'simulator' subscribes now
        h.spin_until(lambda: out, 'PitchTorques 0 once the simulator subscribed')
        assert h.node.ready and [pt.step for pt in out] == [0]
    with Harness(node, {'wait_for': 'simulator'}) as h:  # no simulator: a run-time change
        _stored_not_answered(h, y)
        out = h.listen(OUT, PitchTorques, COMMAND_QOS)
        (res,) = h.set(wait_for='test_peer')
        assert res.successful
        h.spin_until(lambda: out, 'PitchTorques 0 once wait_for names the peer')
        assert [pt.step for pt in out] == [0]


def test_bad_start_parameter_is_one_line_and_exit_2(capfd) -> None:
    assert run_main(torque_node.main, {'mass': 0.0}) == 2
    err = capfd.readouterr().err
    lines = [ln for ln in err.splitlines() if 'mass' in ln]
    assert len(lines) == 1 and lines[0].startswith('error: ') and '(0, 1000]' in lines[0], err
    assert 'Traceback' not in err


def test_a_mask_that_grounds_no_link_is_answered_infeasible() -> None:
    """No grounded link is a step with no equilibrium, answered
    STATUS_INFEASIBLE (the simulator marks the step infeasible), never silence (a hang)."""
    y = step_message(generator().next())
    y.grounded = [False] * len(y.grounded)
    with Harness(TorqueNode, peer='gait') as h:
        out, yaw = _wired(h)
        yaw.publish(y)
        h.spin_until(lambda: out, 'PitchTorques 0')
        (pt,) = out
        assert pt.status == PitchTorques.STATUS_INFEASIBLE and pt.reason == 'no link grounded'
        assert not pt.p and not pt.tau_hat and h.node.exit_code == 0


def test_a_publisher_other_than_the_gait_makes_the_node_exit_3() -> None:
    """Only the gait may publish the commands; any other node on the topic
    (here the harness's peer, 'test_peer') is a fault, whatever it sends."""
    y = step_message(generator().next())
    with Harness(TorqueNode) as h:
        out, yaw = _wired(h)
        yaw.publish(y)
        h.spin_until(lambda: h.node.exit_code == 3, 'the foreign publisher seen')


def test_subscribes_to_what_the_topic_table_says() -> None:
    """The table's subscribers (bench/bench_graph.py counts the deliveries by it)."""
    from snake_ros_common.topics import TOPICS, resolve
    with Harness(TorqueNode) as h:
        got = {s.topic_name for s in h.node.subscriptions}
    assert got == {resolve(t.name) for t in TOPICS.values() if 'torque' in t.subscribers}

"""The gait node in this process (rclpy, a private domain): its parameter table, the messages of
each step (the generator's, field by field), the wait_for gate, the pacing on
/clock (a simulator past the published steps is caught up with), run-time changes (refused across
parameters, or taken from the next unpublished step on) and a bad start-up parameter."""

from __future__ import annotations

import pytest
from _gait_messages import gait_values, generator, step_message
from _node_harness import Harness, check_table, counting, private_domain, run_main
from builtin_interfaces.msg import Time
from rosgraph_msgs.msg import Clock
from snake_gait_controller import gait_node
from snake_gait_controller.gait_node import PROGRESS_QOS, GaitNode
from snake_gait_controller.gait_params import gait_params
from snake_msgs.msg import YawTargets
from snake_ros_common.qos import COMMAND_QOS

pytestmark = [pytest.mark.ros, pytest.mark.ros_in_process]
LOOKAHEAD = 2
FREE = {'wait_for': '', 'lookahead': LOOKAHEAD}  # starts at once


@pytest.fixture(scope='module', autouse=True)
def domain():
    with private_domain() as d:
        yield d


def _listen(h: Harness) -> list:
    return h.listen('/gait/yaw_targets', YawTargets, COMMAND_QOS)


def _wait_steps(h: Harness, yts: list, count: int) -> None:
    h.spin_until(lambda: len(yts) >= count, f'{count} steps')


def at_step(k: int, dt: float = 0.01) -> Clock:
    """The simulator's /clock as it takes up step k (t_k = k dt, the default period)."""
    ns = round(k * dt * 1e9)
    return Clock(clock=Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000))


def test_declares_its_parameter_table() -> None:
    with Harness(GaitNode, FREE) as h:
        check_table(h.node, gait_params())


def test_each_step_is_the_generator_step_and_paced_by_the_simulator() -> None:
    gen = generator(**FREE)
    with Harness(counting(GaitNode, 'on_progress'), FREE) as h:
        yts = _listen(h)
        _wait_steps(h, yts, LOOKAHEAD + 1)  # steps 0..lookahead at once
        expected = [step_message(gen.next()) for _ in range(LOOKAHEAD + 2)]
        assert yts == expected[:LOOKAHEAD + 1]  # the mask of each step with its targets
        progress = h.publisher('/clock', Clock, PROGRESS_QOS)
        assert h.node.progress == -1 and h.node.publish_counts == {
            '/gait/yaw_targets': LOOKAHEAD + 1}
        progress.publish(at_step(0))  # the simulator took up step 0: one more goes out
        _wait_steps(h, yts, LOOKAHEAD + 2)
        h.spin_for_calls('on_progress', 1)
        assert h.node.progress == 0
        assert yts[-1] == expected[-1] and len(yts) == LOOKAHEAD + 2


def test_a_simulator_past_the_published_steps_is_caught_up_with() -> None:
    """A simulator that took another publisher's targets gets past what the gait published:
    the gait publishes up to that step plus its lookahead, so the run cannot stall waiting
    for the next step (the foreign publisher is a fault of its own)."""
    with Harness(counting(GaitNode, 'on_progress'), FREE) as h:
        yts = _listen(h)
        _wait_steps(h, yts, LOOKAHEAD + 1)
        progress = h.publisher('/clock', Clock, PROGRESS_QOS)
        progress.publish(at_step(LOOKAHEAD + 3))  # past the published steps 0..lookahead
        _wait_steps(h, yts, 2 * LOOKAHEAD + 5)
        assert h.node.progress == LOOKAHEAD + 3
        assert [y.step for y in yts] == list(range(2 * LOOKAHEAD + 5))


def test_a_clock_far_ahead_is_one_bounded_burst() -> None:
    """A foreign /clock 10^6 s ahead (an endless run: no closing step bounds it): the gait
    publishes at most CATCH_UP steps (and its lookahead) past what went out, once; the
    simulator's next clock (its real step) asks for nothing more."""
    from snake_gait_controller.gait_node import CATCH_UP
    with Harness(counting(GaitNode, 'on_progress'), FREE) as h:
        yts = _listen(h)
        _wait_steps(h, yts, LOOKAHEAD + 1)
        progress = h.publisher('/clock', Clock, PROGRESS_QOS)
        bad = Clock()
        bad.clock.sec = 10**6
        progress.publish(bad)
        h.spin_for_calls('on_progress', 1)
        burst = h.node.publish_counts['/gait/yaw_targets']  # counted as published, in order
        # the last step: progress (the published LOOKAHEAD + 1, then CATCH_UP) + LOOKAHEAD + 1
        assert CATCH_UP < burst <= (LOOKAHEAD + 1) + CATCH_UP + LOOKAHEAD + 1 + 1
        progress.publish(at_step(1))  # the simulator's own clock
        h.spin_for_calls('on_progress', 2)
        assert h.node.progress == 1
        assert h.node.publish_counts['/gait/yaw_targets'] == burst
        _wait_steps(h, yts, burst)
        assert [y.step for y in yts[:burst]] == list(range(burst))


def test_a_batch_goes_out_once_due() -> None:
    params = {**FREE, 'publish_batch': 2}
    with Harness(counting(GaitNode, 'on_progress'), params) as h:
        yts = _listen(h)
        _wait_steps(h, yts, LOOKAHEAD + 1)
        progress = h.publisher('/clock', Clock, PROGRESS_QOS)
        progress.publish(at_step(0))  # step 3 due: one, less than the batch
        h.spin_for_calls('on_progress', 1)
        assert len(yts) == LOOKAHEAD + 1
        progress.publish(at_step(1))  # steps 3 and 4 due: out together
        _wait_steps(h, yts, LOOKAHEAD + 3)
        assert [y.step for y in yts] == list(range(LOOKAHEAD + 3))


def test_run_time_changes_count_from_the_next_unpublished_step() -> None:
    gen = generator(**FREE)
    with Harness(GaitNode, FREE) as h:
        yts = _listen(h)
        _wait_steps(h, yts, LOOKAHEAD + 1)
        # T 4 makes links/(4T) = 1: alpha 1.0 breaks the cross-parameter bound
        (res,) = h.set(T=4.0)
        assert not res.successful and "'alpha'" in res.reason and '(0, 1)' in res.reason
        assert h.value('T') == 2.0 and h.node.values['T'] == 2.0
        assert all(r.successful for r in h.set(omega=3.0, gait='sinus_lifting', lookahead=4))
        for _ in range(LOOKAHEAD + 1):
            gen.next()
        gen.update(gait_values(**FREE, omega=3.0, gait='sinus_lifting'))
        expected = [step_message(gen.next()) for _ in range(4)]
        progress = h.publisher('/clock', Clock, PROGRESS_QOS)
        progress.publish(at_step(0))  # lookahead 4 now: steps 3..5 go out
        _wait_steps(h, yts, 6)
        assert [y.step for y in yts] == list(range(6))
        assert {y.omega for y in yts[:3]} == {5.0} and {y.t_shape for y in yts} == {2.0}
        assert yts[3:] == expected[:3]
        assert {y.gait for y in yts[3:]} == {'sinus_lifting'}


def test_the_first_step_waits_for_the_wait_for_nodes() -> None:
    node = counting(GaitNode, 'try_start')
    with Harness(node, {'wait_for': 'simulator,torque'}, peer='torque') as h:
        yts = _listen(h)  # the torque node is there, the simulator is not
        h.spin_for_calls('try_start', h.node.calls['try_start'] + 2)
        assert not h.node.started and not yts
        (res,) = h.set(wait_for='torque')
        assert res.successful
        _wait_steps(h, yts, 1)
        assert h.node.started and yts[0].step == 0


def test_bad_start_parameter_is_one_line_and_exit_2(capfd) -> None:
    # each value in its own range; together past alpha < links/(4T) = 16/(4*4)
    assert run_main(gait_node.main, {'T': 4.0}) == 2
    err = capfd.readouterr().err
    lines = [ln for ln in err.splitlines() if 'alpha' in ln]
    assert len(lines) == 1 and lines[0].startswith('error: ') and '(0, 1)' in lines[0], err
    assert 'Traceback' not in err


def test_subscribes_to_what_the_topic_table_says() -> None:
    """The table's subscribers (bench/bench_graph.py counts the deliveries by it)."""
    from snake_ros_common.topics import TOPICS, resolve
    with Harness(GaitNode, FREE) as h:
        got = {s.topic_name for s in h.node.subscriptions}
    assert got == {resolve(t.name) for t in TOPICS.values() if 'gait' in t.subscribers}

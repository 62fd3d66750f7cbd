"""The node runner's pieces that need no graph: publish counts and the executor choice."""

import json

from snake_ros_common.discovery import node_names
from snake_ros_common.node_runner import CountedPublisher, use_events_executor, write_counts


class _Pub:
    topic_name = '/x'

    def __init__(self) -> None:
        self.sent = []

    def publish(self, msg) -> None:
        self.sent.append(msg)

    def get_subscription_count(self) -> int:
        return 3


def test_counted_publisher_counts_and_delegates(tmp_path) -> None:
    counts: dict[str, int] = {}
    pub = CountedPublisher(_Pub(), counts)
    assert counts == {'/x': 0}
    pub.publish(1)
    pub.publish(2)
    assert counts == {'/x': 2} and pub.get_subscription_count() == 3
    path = tmp_path / 'sub' / 'n.counts.json'
    write_counts(path, {'/b': 1, '/a': 2})
    assert json.loads(path.read_text()) == {'/a': 2, '/b': 1}
    assert not path.with_name('n.counts.json.tmp').exists()


def test_executor_choice(monkeypatch) -> None:
    class N:
        events_executor_safe = True
    monkeypatch.delenv('SNAKE_EXECUTOR', raising=False)
    assert use_events_executor(N()) and not use_events_executor(object())
    monkeypatch.setenv('SNAKE_EXECUTOR', 'single')
    assert not use_events_executor(N())
    monkeypatch.setenv('SNAKE_EXECUTOR', 'events')
    assert use_events_executor(object())


def test_node_names() -> None:
    assert node_names(' simulator, torque,,') == ['simulator', 'torque']
    assert node_names('') == []


def test_rclpy_init_errors_are_one_line_and_exit_2(capfd) -> None:
    """A node started by hand with '-p x:=' (or a read-only HOME) printed
    rclpy.init's RCLError traceback: run_node called it outside its error handling."""
    from rclpy.signals import uninstall_signal_handlers
    from snake_gait_controller import torque_node
    try:
        assert torque_node.main(['torque', '--ros-args', '-p', 'x:=']) == 2
    finally:
        uninstall_signal_handlers()
    err = capfd.readouterr().err
    assert 'Traceback' not in err and 'error: cannot start ROS 2 (rclpy.init):' in err, err

"""The main() of every node: init, build, spin, clean up; publish counts written on the way out.

One implementation of the Jazzy ``main()`` idiom (ros2/demos talker.py) for the four nodes:
KeyboardInterrupt and ExternalShutdownException end the spin quietly, a ParameterError while
building the node is one error line and exit code 2.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import time
from pathlib import Path

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

from snake_ros_common.parameters import ParameterError


class CountedPublisher:
    """An rclpy Publisher that counts what it publishes into ``counts[topic]``.

    Everything but ``publish`` goes to the wrapped publisher (get_subscription_count, ...).
    """

    __slots__ = ('_pub', '_counts', '_topic', '_publish')

    def __init__(self, publisher, counts: dict[str, int], topic: str | None = None) -> None:
        self._pub, self._counts = publisher, counts
        self._topic = topic or publisher.topic_name
        self._publish = publisher.publish
        counts.setdefault(self._topic, 0)

    def publish(self, msg) -> None:
        self._publish(msg)
        self._counts[self._topic] += 1

    def __getattr__(self, name):
        return getattr(self._pub, name)


def counted_publisher(node, msg_type, topic: str, qos) -> CountedPublisher:
    """node.create_publisher(...) whose publishes are counted in ``node.publish_counts``."""
    counts = node.__dict__.setdefault('publish_counts', {})
    pub = node.create_publisher(msg_type, topic, qos)
    return CountedPublisher(pub, counts, pub.topic_name)  # counted by fully qualified name


def write_counts(path: str | os.PathLike, counts: dict[str, int]) -> None:
    """{"/topic": count, ...} as one JSON object, written atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + '.tmp')
    tmp.write_text(json.dumps(dict(sorted(counts.items()))) + '\n')
    tmp.replace(path)


def _write_node_counts(node) -> None:
    counts = getattr(node, 'publish_counts', None)
    if counts is None:
        return
    try:
        path = node.get_parameter('counts_path').value if node.has_parameter(
            'counts_path') else ''
    except Exception:  # noqa: BLE001 - a node half torn down: no counts
        return
    if path:
        try:
            write_counts(path, counts)
        except OSError as exc:
            node.get_logger().warning(f'counts_path {path}: {exc}')


def topic_loggers(node, topics) -> dict:
    """One logger per topic under the node's logger name: rclpy's ``throttle_duration_sec``
    holds repeats back per logger object and call site, so a flood of bad messages on one
    topic never hides the first warning about another."""
    name = node.get_logger().name
    return {topic: rclpy.logging.get_logger(name) for topic in topics}


def use_events_executor(node) -> bool:
    """The executor choice of run_node: SNAKE_EXECUTOR=events|single forces one; otherwise
    (auto) the rclpy EventsExecutor for nodes that declare ``events_executor_safe`` (no
    sim-time timers: the EventsExecutor was seen to fire those at the wrong rate), the
    SingleThreadedExecutor for the others."""
    choice = os.environ.get('SNAKE_EXECUTOR', 'auto')
    if choice == 'events':
        return True
    if choice == 'single':
        return False
    return bool(getattr(node, 'events_executor_safe', False))


def run_node(node_factory, args=None) -> int:
    """Jazzy main(): init, build the node, spin an executor, clean up.

    The executor is the EventsExecutor where the node allows it (see use_events_executor),
    else a SingleThreadedExecutor. A ParameterError while building the node is printed as one
    line and gives exit code 2. The node may set ``node.exit_code`` and ``node.stop_requested``
    (raise SystemExit is avoided inside callbacks); returns the node's exit code (default 0).
    A node that sets ``node.interrupted`` (its own signal handler) is spun ``node.drain_on_stop``
    seconds more, to take the messages delivered before the signal (a recorder keeps them).
    On the way out (end of run, SIGINT, SIGTERM) the publish counts go to ``counts_path``.
    """
    try:
        rclpy.init(args=args)
    except Exception as exc:  # noqa: BLE001 - RCLError etc.: bad --ros-args, no log folder
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        sys.stderr.write(f'error: cannot start ROS 2 (rclpy.init): {first}\n')
        return 2
    node = None
    stop = {'signal': None}

    def on_signal(signum, frame) -> None:
        # a flag instead of KeyboardInterrupt: the EventsExecutor would print the traceback
        # of the callback it interrupts; the spin loop below ends within 0.1 s
        stop['signal'] = signum

    for sig in (signal.SIGINT, signal.SIGTERM):  # a node may install its own after this
        signal.signal(sig, on_signal)
    cpu0, thread0 = time.process_time(), time.thread_time()
    code = 0
    executor_name = '-'
    try:
        node = node_factory()
        cpu0, thread0 = time.process_time(), time.thread_time()
        if use_events_executor(node):
            from rclpy.experimental import EventsExecutor
            executor = EventsExecutor()
            executor_name = 'events'
        else:
            executor = SingleThreadedExecutor()
            executor_name = 'single-threaded'
        executor.add_node(node)
        profile_dir = os.environ.get('SNAKE_PROFILE_DIR')  # cProfile of the spin loop
        profiler = None
        if profile_dir:
            import cProfile
            profiler = cProfile.Profile()
            profiler.enable()
        try:
            while (rclpy.ok() and stop['signal'] is None
                   and not getattr(node, 'stop_requested', False)):
                executor.spin_once(timeout_sec=0.1)
            if getattr(node, 'interrupted', False):  # take what was delivered before the signal
                deadline = time.monotonic() + getattr(node, 'drain_on_stop', 0.0)
                while rclpy.ok() and time.monotonic() < deadline:
                    executor.spin_once(timeout_sec=0.01)
        finally:
            if profiler is not None:
                profiler.disable()
                profiler.dump_stats(os.path.join(profile_dir, f'{node.get_name()}.prof'))
        code = getattr(node, 'exit_code', 0)
    except ParameterError as exc:
        sys.stderr.write(f'error: {exc}\n')
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        code = getattr(node, 'exit_code', 0) if node is not None else 0
    finally:
        if node is not None:
            cpu, thread = time.process_time(), time.thread_time()
            node.get_logger().info(f'exit {code}: cpu {cpu:.3f} s, {cpu - cpu0:.3f} s spinning '
                                   f'({thread - thread0:.3f} s in the main thread, the rest in '
                                   f'the DDS threads; {executor_name} executor)')
            closer = getattr(node, 'close', None)
            if closer is not None:
                closer()
            _write_node_counts(node)
            node.destroy_node()
        rclpy.try_shutdown()
    return code

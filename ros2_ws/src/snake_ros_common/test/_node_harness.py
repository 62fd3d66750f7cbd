"""In-process harness of the node tests beside each node (test_*_node.py).

The node under test and a peer node (the test's publishers, subscribers and clients) live in one
process on rclpy's default context, in a private ROS domain (LOCALHOST discovery), spun by one
SingleThreadedExecutor; every wait is a bounded spin until a condition holds. No launcher, no
other process: what the topic-level tests in tests/ cover is left to them.

Nothing here asserts but the table check (check_table), which every node test shares.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
from collections import Counter, defaultdict
from collections.abc import Callable, Iterator
from typing import Any

LIMIT = 30.0  # [s] generous bound of every wait (discovery on a loaded machine)
RCLPY_PARAMS = {'use_sim_time', 'start_type_description_service'}  # rclpy's own (Jazzy)
_ENV = ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_LOCALHOST_ONLY')


@contextlib.contextmanager
def private_domain() -> Iterator[int]:
    """A ROS_DOMAIN_ID of its own (tests/_graph_tools.reserve_domain), set in the environment
    with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST while held (also for a node's main())."""
    from _graph_tools import reserve_domain

    saved = {k: os.environ.get(k) for k in _ENV}
    with reserve_domain() as d:
        os.environ.update(ROS_DOMAIN_ID=str(d), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        os.environ.pop('ROS_LOCALHOST_ONLY', None)
        try:
            yield d
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v


def ros_args(params: dict[str, Any]) -> list[str]:
    """['--ros-args', '-p', 'name:=value', ...]: strings YAML-quoted, floats with a point."""
    out = ['--ros-args']
    for name, v in params.items():
        if isinstance(v, str):
            text = "'" + v.replace("'", "''") + "'"
        elif isinstance(v, bool):
            text = str(v).lower()
        else:
            text = repr(v)
        out += ['-p', f'{name}:={text}']
    return out


@contextlib.contextmanager
def kept_signal_handlers() -> Iterator[None]:
    """SIGINT/SIGTERM handlers as they were, after a node or run_node installed its own."""
    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in saved.items():
            signal.signal(s, h)


def counting(cls: type, *methods: str) -> type:
    """A subclass of node class ``cls`` whose ``calls[name]`` counts the calls of each of
    ``methods`` (its subscription callbacks: how many messages were delivered to it)."""
    def wrap(name: str) -> Callable:
        base = getattr(cls, name)

        def method(self, *args):
            self.calls[name] += 1
            return base(self, *args)
        return method

    def init(self) -> None:
        self.calls = Counter()
        cls.__init__(self)

    return type(f'Counting{cls.__name__}', (cls,), {'__init__': init,
                                                    **{m: wrap(m) for m in methods}})


def run_main(main: Callable, params: dict[str, Any]) -> int:
    """A node's ``main()`` in this process with ``params`` as --ros-args overrides."""
    from rclpy.signals import uninstall_signal_handlers

    with kept_signal_handlers():
        try:
            return main(ros_args(params))
        finally:  # run_node's rclpy.init installed rclpy's handlers; try_shutdown leaves them
            uninstall_signal_handlers()


class Harness:
    """The node of ``factory()`` and a peer node ``peer`` on one executor (default context)."""

    def __init__(self, factory: Callable, params: dict[str, Any] | None = None,
                 peer: str = 'test_peer') -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions

        self._signals = kept_signal_handlers()
        self._signals.__enter__()
        rclpy.init(args=ros_args(params or {}), domain_id=int(os.environ['ROS_DOMAIN_ID']),
                   signal_handler_options=SignalHandlerOptions.NO)
        self.node = self.peer = None
        self.received: dict[str, list] = defaultdict(list)
        try:
            self.node = factory()
            self.peer = rclpy.create_node(peer)
            self.executor = SingleThreadedExecutor()
            self.executor.add_node(self.node)
            self.executor.add_node(self.peer)
        except BaseException:
            self.close()
            raise

    def spin_until(self, cond: Callable[[], Any], what: str, limit: float = LIMIT) -> Any:
        """Spin until cond() is truthy (returned); AssertionError after ``limit`` s."""
        import time

        deadline = time.monotonic() + limit
        while not (got := cond()):
            if time.monotonic() > deadline:
                raise AssertionError(f'timed out after {limit:g} s waiting for {what}')
            self.executor.spin_once(timeout_sec=0.02)
        return got

    def spin_for_calls(self, name: str, count: int) -> None:
        """Spin until the node's callback ``name`` ran ``count`` times (see counting)."""
        self.spin_until(lambda: self.node.calls[name] >= count, f'{count} calls of {name}')

    def listen(self, topic: str, msg_type, qos) -> list:
        """The peer subscribes to ``topic``; returns the list its messages go to; waits until
        the node's publisher matched it."""
        self.peer.create_subscription(msg_type, topic, self.received[topic].append, qos)
        self.spin_until(lambda: self.peer.count_publishers(topic) > 0
                        and self.node.count_subscribers(topic) > 0, f'a publisher of {topic}')
        return self.received[topic]

    def publisher(self, topic: str, msg_type, qos):
        """A peer publisher of ``topic``, returned once the node's subscription matched it."""
        pub = self.peer.create_publisher(msg_type, topic, qos)
        self.spin_until(lambda: pub.get_subscription_count() > 0
                        and self.node.count_publishers(topic) > 0, f'a subscriber of {topic}')
        return pub

    def call(self, srv_type, name: str, request):
        client = self.peer.create_client(srv_type, name)
        self.spin_until(client.service_is_ready, f'service {name}')
        future = client.call_async(request)
        self.spin_until(future.done, f'the answer of {name}')
        return future.result()

    def set(self, **values) -> list:
        """node.set_parameters(values): one SetParametersResult per parameter."""
        from rclpy.parameter import Parameter

        return self.node.set_parameters([Parameter(k, value=v) for k, v in values.items()])

    def value(self, name: str):
        return self.node.get_parameter(name).value

    def close(self) -> None:
        import rclpy

        executor = getattr(self, 'executor', None)
        if executor is not None:
            executor.shutdown(timeout_sec=1.0)
        for n in (self.peer, self.node):
            if n is not None:
                n.destroy_node()
        rclpy.try_shutdown()
        self._signals.__exit__(None, None, None)

    def __enter__(self) -> Harness:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def check_table(node, table: list, extra: tuple = ()) -> None:
    """The node declares exactly ``table`` (plus rclpy's own and ``extra`` names), each with
    its description and allowed values, its range in the descriptor (FloatingPointRange /
    IntegerRange where both ends are given), read-only where the table says; a read-only one
    is refused at run time, an out-of-range or unknown-choice value of a writable one too,
    and neither changes the value."""
    from rcl_interfaces.msg import ParameterType
    from rclpy.parameter import Parameter

    declared = set(node.list_parameters([], 0).names)  # depth 0: every name
    want = {p.name for p in table} | set(extra)
    assert want <= declared and declared - want <= RCLPY_PARAMS, (
        sorted(declared - want - RCLPY_PARAMS), sorted(want - declared))
    for p in table:
        d = node.describe_parameter(p.name)
        assert d.description.startswith(p.description) and p.allowed() in d.description, \
            (p.name, d.description)
        assert d.read_only == p.read_only, p.name
        kind = type(p.default)
        assert d.type == {bool: ParameterType.PARAMETER_BOOL, int: ParameterType.PARAMETER_INTEGER,
                          float: ParameterType.PARAMETER_DOUBLE,
                          str: ParameterType.PARAMETER_STRING}[kind], p.name
        bounded = p.lo is not None and p.hi is not None
        fr = [(r.from_value, r.to_value) for r in d.floating_point_range]
        ir = [(r.from_value, r.to_value, r.step) for r in d.integer_range]
        assert fr == ([(p.lo, p.hi)] if bounded and kind is float else []), (p.name, fr)
        assert ir == ([(p.lo, p.hi, 1)] if bounded and kind is int else []), (p.name, ir)
        before = node.get_parameter(p.name).value
        bad = []
        if p.read_only:
            bad.append(not before if kind is bool else
                       before + 1 if kind in (int, float) else before + 'x')
        elif p.choices:
            bad.append('no such choice')
        elif kind in (int, float):
            if p.hi is not None:
                bad.append(kind(p.hi * 2 + 1))
            if p.lo is not None:
                bad.append(kind(p.lo - 1))
            if kind is float:
                bad.append(math.nan)
        for value in bad:
            (res,) = node.set_parameters([Parameter(p.name, value=value)])
            assert not res.successful and p.name in res.reason, (p.name, value, res.reason)
            assert node.get_parameter(p.name).value == before, (p.name, value)

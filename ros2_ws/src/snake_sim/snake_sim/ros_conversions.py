"""numpy <-> ROS message arrays, validation of incoming arrays, and small helpers the nodes share.

No rclpy import here: message fields are plain Python objects (float64[] is ``array.array('d')``,
bool[] a list), so this module is testable without a ROS graph.

Validation raises :class:`InvalidFieldError` whose ``str`` names the field and says what is wrong;
the nodes catch it, drop the message and log a throttled warning (see :class:`Throttle`).
"""

from __future__ import annotations

import array
import math
import os
import struct
import time

import numpy as np


class InvalidFieldError(ValueError):
    """A message field with the wrong length or non-finite values."""

    def __init__(self, field: str, reason: str) -> None:
        super().__init__(f"{field}: {reason}")
        self.field = field


def float_array(values, length: int | None, field: str) -> np.ndarray:
    """Finite float64 array of ``length`` items (None: any) from a message field."""
    try:
        if isinstance(values, array.array) and values.typecode == 'd':
            arr = np.frombuffer(values, dtype=float).copy() if len(values) else np.empty(0)
        else:
            arr = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise InvalidFieldError(field, f"not numbers ({exc})") from None
    if length is not None and arr.size != length:
        raise InvalidFieldError(field, f"expected {length} values, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise InvalidFieldError(field, f"non-finite value {arr[bad]!r} at index {bad}")
    return arr


def bool_array(values, length: int | None, field: str) -> np.ndarray:
    """bool array of ``length`` items from a message field."""
    arr = np.asarray(list(values), dtype=bool).reshape(-1)
    if length is not None and arr.size != length:
        raise InvalidFieldError(field, f"expected {length} values, got {arr.size}")
    return arr


def finite_scalar(value: float, field: str) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise InvalidFieldError(field, f"non-finite value {value!r}")
    return value


def to_float_seq(arr) -> array.array:
    """A float64[] message value from a numpy array (fast path: one memory copy)."""
    out = array.array('d')
    out.frombytes(np.ascontiguousarray(arr, dtype=float).tobytes())
    return out


def to_bool_list(arr) -> list[bool]:
    return [bool(v) for v in arr]


def seconds_to_ns(t: float) -> int:
    return int(round(t * 1e9))


def stamp_fields(t: float) -> tuple[int, int]:
    """(sec, nanosec) of a non-negative time in seconds, rounded to the nanosecond."""
    ns = seconds_to_ns(t)
    return ns // 1_000_000_000, ns % 1_000_000_000


def set_stamp(stamp, t: float) -> None:
    """Write time t [s] into a builtin_interfaces/Time in place."""
    stamp.sec, stamp.nanosec = stamp_fields(t)


def stamp_seconds(stamp) -> float:
    return stamp.sec + 1e-9 * stamp.nanosec


def yaw_quaternion(theta: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation by theta about z."""
    return 0.0, 0.0, math.sin(0.5 * theta), math.cos(0.5 * theta)


# --- reading fields straight from CDR (raw subscriptions), without a full deserialization ---

_CDR_HEADER = 4  # encapsulation header: representation id and options


def _cdr_string_end(data, pos: int) -> int:
    """Offset (from the start of the CDR body) just past a string starting at pos."""
    pos = (pos + 3) & ~3
    (length,) = struct.unpack_from('<I', data, _CDR_HEADER + pos)
    return pos + 4 + length


def cdr_little_endian(data) -> bool:
    return len(data) >= _CDR_HEADER and data[1] in (0x01, 0x03)  # CDR_LE / PL_CDR_LE


def odometry_stamp_position(data) -> tuple[int, float, float]:
    """(header stamp in ns, pose.pose.position.x, .y) of a serialized nav_msgs/Odometry."""
    if not cdr_little_endian(data):
        raise ValueError('not little-endian CDR')
    sec, nsec = struct.unpack_from('<iI', data, _CDR_HEADER)
    pos = _cdr_string_end(data, 8)  # header.frame_id
    pos = _cdr_string_end(data, pos)  # child_frame_id
    pos = (pos + 7) & ~7  # pose.pose.position: float64 x, y, z
    x, y = struct.unpack_from('<dd', data, _CDR_HEADER + pos)
    return sec * 1_000_000_000 + nsec, x, y


def normal_forces_info(data, n: int) -> tuple[bool, float, float]:
    """(fallback, c_xo, c_yo) of a serialized snake_msgs/NormalForces."""
    if not cdr_little_endian(data):
        raise ValueError('not little-endian CDR')
    pos = _cdr_string_end(data, 8)  # header.frame_id
    pos = ((pos + 7) & ~7) + 8  # uint64 step
    (count,) = struct.unpack_from('<I', data, _CDR_HEADER + pos)  # float64[] p
    pos += 4
    if count:
        pos = ((pos + 7) & ~7) + 8 * count
    pos = (pos + 3) & ~3
    (count,) = struct.unpack_from('<I', data, _CDR_HEADER + pos)  # bool[] grounded
    pos += 4 + count
    (fallback,) = struct.unpack_from('<?', data, _CDR_HEADER + pos)
    pos = (pos + 1 + 7) & ~7
    c_xo, c_yo = struct.unpack_from('<dd', data, _CDR_HEADER + pos)
    return bool(fallback), c_xo, c_yo


class Throttle:
    """Say something at most once per ``period`` wall seconds per key; counts what it held back."""

    def __init__(self, period: float = 2.0) -> None:
        self.period = period
        self._last: dict[str, float] = {}
        self._held: dict[str, int] = {}

    def ready(self, key: str) -> tuple[bool, int]:
        """(may say it now, how many were held back since the last time)."""
        now = time.monotonic()
        last = self._last.get(key)
        if last is None or now - last >= self.period:
            self._last[key] = now
            return True, self._held.pop(key, 0)
        self._held[key] = self._held.get(key, 0) + 1
        return False, 0


def joint_names(n: int) -> list[str]:
    """JointState names of /sim/joint_states: yaw_1..yaw_{n-1}, pitch_1..pitch_{n-1}."""
    return [f'yaw_{i}' for i in range(1, n)] + [f'pitch_{i}' for i in range(1, n)]


# --- parameters: one table per node, declared with ranges, checked at start-up and on set ---


class ParameterError(ValueError):
    """An invalid parameter value; the message names the parameter and its allowed values."""


class Param:
    """One node parameter: default, description and allowed values.

    ``lo``/``hi`` bound numbers (closed unless ``lo_open``/``hi_open``), ``choices`` strings.
    The closed range goes into the ParameterDescriptor (FloatingPointRange / IntegerRange), so
    tools show it; open ends and choices are enforced by :meth:`check`.
    """

    def __init__(self, name: str, default, description: str, lo=None, hi=None,
                 lo_open: bool = False, hi_open: bool = False, choices: tuple = (),
                 read_only: bool = False) -> None:
        self.name, self.default, self.description = name, default, description
        self.lo, self.hi, self.lo_open, self.hi_open = lo, hi, lo_open, hi_open
        self.choices, self.read_only = tuple(choices), read_only

    def allowed(self) -> str:
        if self.choices:
            return 'one of ' + ', '.join(repr(c) for c in self.choices)
        if self.lo is None and self.hi is None:
            return f'a {type(self.default).__name__}'
        left = '(' if self.lo_open else '['
        right = ')' if self.hi_open else ']'
        lo = '-inf' if self.lo is None else f'{self.lo:g}'
        hi = 'inf' if self.hi is None else f'{self.hi:g}'
        return f'in {left}{lo}, {hi}{right}'

    def check(self, value) -> None:
        """Raise ParameterError unless value is allowed."""
        want = type(self.default)
        if want is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, want) or (want is int and isinstance(value, bool)):
            raise ParameterError(
                f"parameter '{self.name}' must be a {want.__name__} {self.allowed()}; "
                f"got {value!r}")
        if self.choices and value not in self.choices:
            raise ParameterError(f"parameter '{self.name}' must be {self.allowed()}; "
                                 f"got {value!r}")
        if want in (int, float):
            bad = (not math.isfinite(value)
                   or (self.lo is not None and (value < self.lo
                                                or (self.lo_open and value == self.lo)))
                   or (self.hi is not None and (value > self.hi
                                                or (self.hi_open and value == self.hi))))
            if bad:
                raise ParameterError(f"parameter '{self.name}' must be {self.allowed()}; "
                                     f"got {value!r}")

    def descriptor(self):
        from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
        text = f'{self.description} ({self.allowed()})'
        d = ParameterDescriptor(description=text, read_only=self.read_only)
        if isinstance(self.default, float) and self.lo is not None and self.hi is not None:
            d.floating_point_range = [FloatingPointRange(
                from_value=float(self.lo), to_value=float(self.hi), step=0.0)]
        elif (isinstance(self.default, int) and not isinstance(self.default, bool)
              and self.lo is not None and self.hi is not None):
            d.integer_range = [IntegerRange(from_value=int(self.lo), to_value=int(self.hi),
                                            step=1)]
        return d


def declare_parameters(node, params: list[Param], cross_check=None) -> dict:
    """Declare ``params`` on ``node``; return {name: value}.

    Raises ParameterError (naming the parameter and its range) on an invalid override; then
    installs an on-set-parameters callback that refuses invalid run-time values with the same
    message. ``cross_check(values) -> None`` may raise ParameterError for relations between
    parameters (e.g. alpha < links/(4T)); it sees the values as they would be after the set.
    """
    from rcl_interfaces.msg import SetParametersResult
    from rclpy.exceptions import ParameterException

    table = {p.name: p for p in params}
    values = {}
    for p in params:
        try:
            values[p.name] = node.declare_parameter(p.name, p.default, p.descriptor()).value
        except ParameterException as exc:  # out of the descriptor's range, wrong type
            raise ParameterError(f"parameter '{p.name}' must be a {type(p.default).__name__} "
                                 f"{p.allowed()} ({exc})") from None
        table[p.name].check(values[p.name])
    if cross_check is not None:
        cross_check(dict(values))

    def on_set(changes):
        candidate = dict(values)
        try:
            for change in changes:
                spec = table.get(change.name)
                if spec is None:
                    continue
                spec.check(change.value)
                candidate[change.name] = (float(change.value)
                                          if isinstance(spec.default, float) else change.value)
            if cross_check is not None:
                cross_check(candidate)
        except ParameterError as exc:
            node.get_logger().warning(f'refused: {exc}')
            return SetParametersResult(successful=False, reason=str(exc))
        values.update(candidate)
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)
    return values


# --- publish counts (every node; written as JSON on shutdown when counts_path is set) ---

COUNTS_PARAM_DOC = ("JSON file written on shutdown (also on SIGINT/SIGTERM) with the number of "
                    "messages this node published per topic; '': none")


def counts_param() -> Param:
    """The ``counts_path`` parameter every node declares."""
    return Param('counts_path', '', COUNTS_PARAM_DOC, read_only=True)


def robot_params() -> list[Param]:
    """links, mass and half_length: the robot of Table I, declared alike by every node."""
    from snake_sim.robot import N_LINKS_RANGE, Robot

    lo, hi = N_LINKS_RANGE
    r = Robot()
    return [
        Param('links', r.n, 'number of links n', lo, hi, read_only=True),
        Param('mass', r.m, 'link mass m [kg]', 0.0, 1e3, lo_open=True, read_only=True),
        Param('half_length', r.l, 'half link length l [m]', 0.0, 10.0, lo_open=True,
              read_only=True),
    ]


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
    return CountedPublisher(node.create_publisher(msg_type, topic, qos), counts, topic)


def write_counts(path: str | os.PathLike, counts: dict[str, int]) -> None:
    """{"/topic": count, ...} as one JSON object, written atomically."""
    import json
    from pathlib import Path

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
    On the way out (end of run, SIGINT, SIGTERM) the publish counts go to ``counts_path``.
    """
    import signal
    import sys

    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    rclpy.init(args=args)
    node = None
    stop = {'signal': None}

    def on_signal(signum, frame) -> None:
        # a flag instead of KeyboardInterrupt: the EventsExecutor would print the traceback
        # of the callback it interrupts; the spin loop below ends within 0.1 s
        stop['signal'] = signum

    for sig in (signal.SIGINT, signal.SIGTERM):  # a node may install its own after this
        signal.signal(sig, on_signal)
    cpu0 = time.process_time()
    code = 0
    executor_name = '-'
    try:
        node = node_factory()
        cpu0 = time.process_time()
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
            cpu = time.process_time()
            node.get_logger().info(f'exit {code}: cpu {cpu:.3f} s, {cpu - cpu0:.3f} s spinning '
                                   f'({executor_name} executor)')
            closer = getattr(node, 'close', None)
            if closer is not None:
                closer()
            _write_node_counts(node)
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def missing_subscribers(node, publishers: dict, names: list[str]) -> list[str]:
    """'node on /topic' for each named node not yet subscribed and matched to each publisher.

    ``publishers``: {topic: rclpy Publisher}. A node counts when the graph lists its
    subscription and the publisher's matched-subscription count covers every graph subscriber
    (the DDS endpoints matched, so reliable messages published from now on reach it).
    """
    missing = []
    for topic, pub in publishers.items():
        infos = node.get_subscriptions_info_by_topic(topic)
        present = {i.node_name for i in infos}
        matched = pub.get_subscription_count() >= len(infos)
        for name in names:
            if name not in present or not matched:
                missing.append(f'{name} on {topic}')
    return missing


def node_names(text: str) -> list[str]:
    """'a, b' -> ['a', 'b']."""
    return [t.strip() for t in text.split(',') if t.strip()]

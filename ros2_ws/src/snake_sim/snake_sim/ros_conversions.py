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


def run_node(node_factory, args=None) -> int:
    """Jazzy main(): init, build the node, spin a SingleThreadedExecutor, clean up.

    A ParameterError while building the node is printed as one line and gives exit code 2.
    The node may set ``node.exit_code`` and call ``node.request_stop()`` (raise SystemExit is
    avoided inside callbacks); returns the node's exit code (default 0).
    """
    import sys

    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    rclpy.init(args=args)
    node = None
    cpu0 = time.process_time()
    code = 0
    try:
        node = node_factory()
        cpu0 = time.process_time()
        if os.environ.get('SNAKE_EXECUTOR') == 'events':  # opt-in, for benchmarks only
            from rclpy.experimental import EventsExecutor
            executor = EventsExecutor()
        else:
            executor = SingleThreadedExecutor()
        executor.add_node(node)
        profile_dir = os.environ.get('SNAKE_PROFILE_DIR')  # cProfile of the spin loop
        profiler = None
        if profile_dir:
            import cProfile
            profiler = cProfile.Profile()
            profiler.enable()
        try:
            while rclpy.ok() and not getattr(node, 'stop_requested', False):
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
            node.get_logger().info(f'exit {code}: cpu {cpu:.3f} s, {cpu - cpu0:.3f} s spinning')
            closer = getattr(node, 'close', None)
            if closer is not None:
                closer()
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

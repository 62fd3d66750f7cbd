"""Message fields <-> numpy: arrays in and out, their validation, and time stamps.

No rclpy import here: message fields are plain Python objects (float64[] is ``array.array('d')``,
bool[] a list), so this module is testable without a ROS graph. Validation raises
:class:`InvalidFieldError`, whose ``str`` names the field and says what is wrong; the nodes
catch it, drop the message and log a throttled warning.
"""

from __future__ import annotations

import array
import math

import numpy as np
from snake_model import description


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
        raise InvalidFieldError(field, f"non-finite value {float(arr[bad])!r} at index {bad}")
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


def joint_names(n: int) -> list[str]:
    """JointState names of /sim/joint_states and joint_states: the URDF's joints,
    yaw_1..yaw_{n-1}, pitch_1..pitch_{n-1} (snake_model.description)."""
    return description.joint_names(n)

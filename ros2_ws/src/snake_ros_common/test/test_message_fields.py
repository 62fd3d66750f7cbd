"""Message fields <-> numpy: validation of lengths and finiteness, stamps."""

import array
import math

import numpy as np
import pytest
from snake_ros_common.message_fields import (
    InvalidFieldError,
    bool_array,
    finite_scalar,
    float_array,
    joint_names,
    set_stamp,
    stamp_fields,
    stamp_seconds,
    to_bool_list,
    to_float_seq,
    yaw_quaternion,
)


def test_float_array_round_trip_through_a_float64_sequence() -> None:
    x = np.array([0.1, -2.5, 3.0])
    seq = to_float_seq(x)
    assert isinstance(seq, array.array) and seq.typecode == 'd'
    assert np.array_equal(float_array(seq, 3, 'phi'), x)
    assert np.array_equal(float_array([1, 2], None, 'p'), [1.0, 2.0])


@pytest.mark.parametrize('values, length, why', [
    ([0.0, 1.0], 3, 'expected 3 values, got 2'),
    ([0.0, math.nan, 1.0], 3, 'non-finite value nan at index 1'),
    (array.array('d', [math.inf]), 1, 'non-finite value inf at index 0'),
    (['a'], 1, 'not numbers'),
])
def test_float_array_names_the_field_and_the_fault(values, length, why) -> None:
    with pytest.raises(InvalidFieldError, match=why) as err:
        float_array(values, length, 'phi')
    assert err.value.field == 'phi' and str(err.value).startswith('phi: ')


def test_bool_array_and_scalars() -> None:
    assert to_bool_list(bool_array([True, False], 2, 'grounded')) == [True, False]
    with pytest.raises(InvalidFieldError, match='grounded: expected 3 values, got 2'):
        bool_array([True, False], 3, 'grounded')
    assert finite_scalar(2, 'dt') == 2.0
    with pytest.raises(InvalidFieldError, match='time: non-finite'):
        finite_scalar(math.nan, 'time')


class _Stamp:
    sec = nanosec = 0


@pytest.mark.parametrize('t, sec, nsec', [(0.0, 0, 0), (1.5, 1, 500_000_000),
                                          (2.9999999996, 3, 0), (0.01, 0, 10_000_000)])
def test_stamps_round_to_the_nanosecond(t, sec, nsec) -> None:
    assert stamp_fields(t) == (sec, nsec)
    s = _Stamp()
    set_stamp(s, t)
    assert (s.sec, s.nanosec) == (sec, nsec)
    assert stamp_seconds(s) == pytest.approx(t, abs=1e-9)


def test_yaw_quaternion_is_a_unit_rotation_about_z() -> None:
    x, y, z, w = yaw_quaternion(math.pi / 2)
    assert (x, y) == (0.0, 0.0)
    assert math.isclose(z * z + w * w, 1.0)
    assert math.isclose(2 * math.atan2(z, w), math.pi / 2)


def test_joint_names() -> None:
    assert joint_names(3) == ['yaw_1', 'yaw_2', 'pitch_1', 'pitch_2']

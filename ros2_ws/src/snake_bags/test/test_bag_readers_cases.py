"""bag_analysis' readers on hand-made messages (what rosbags deserializes, as plain objects):
the stamp, the sample held at a time, the mask in effect, the joint order, the settings, the
friction law, the fault list and the number parsing, each worked out by hand."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace as M

import numpy as np
import pytest
from snake_bags.bag_analysis import (
    _as_float,
    _faults,
    _held,
    _joint_index,
    _law,
    _masks,
    _settings,
    _stamp,
)
from snake_bags.recorder import SETTINGS_KEY


def stamped(t: float, **fields) -> M:
    sec = int(math.floor(t))
    return M(header=M(stamp=M(sec=sec, nanosec=int(round((t - sec) * 1e9)))), **fields)


def test_stamp_is_seconds_plus_nanoseconds():
    assert _stamp(M(header=M(stamp=M(sec=3, nanosec=250_000_000)))) == 3.25
    assert _stamp(M(header=M(stamp=M(sec=0, nanosec=1)))) == 1e-9
    assert _stamp(M(header=M(stamp=M(sec=12, nanosec=0)))) == 12.0


def test_held_sample_is_the_latest_at_or_before():
    src = np.array([1.0, 2.0, 3.0])
    t = np.array([0.5, 1.0, 1.5, 2.0, 3.0 - 1e-10, 3.0 - 1e-8, 3.0, 4.0])
    # before the first: the first; within 1e-9 below a stamp: that stamp's sample
    assert _held(src, t).tolist() == [0, 0, 0, 1, 2, 1, 2, 2]
    assert _held(np.array([5.0]), np.array([0.0, 5.0, 9.0])).tolist() == [0, 0, 0]
    assert _held(np.empty(0), np.array([1.0, 2.0])).tolist() == [0, 0]
    # exactly 1e-9 below a stamp still counts as at it
    assert _held(np.array([0.5, 1.0 + 1e-9]), np.array([1.0])).tolist() == [1]


def test_mask_in_effect_at_each_stamp():
    n = 3
    t = np.array([0.0, 0.5, 1.0, 1.7, 2.5])
    out = {
        # out of order in the bag; a message of another length is ignored
        "yaw_targets": [stamped(1.0, grounded=[False, True, True]),
                           stamped(0.0, grounded=[True, True, False]),
                           stamped(0.5, grounded=[True, True, True, True]),
                           stamped(2.0, grounded=[True, False, True])],
        "normal_forces": [stamped(0.0, grounded=[False, False, False])],
        "pitch_torques": [],
    }
    got = _masks(out, t, n)
    assert got.dtype == bool and got.shape == (5, 3)
    assert got.astype(int).tolist() == [[1, 1, 0], [1, 1, 0], [0, 1, 1], [0, 1, 1], [1, 0, 1]]
    # no YawTargets mask of the right length: the NormalForces', then the PitchTorques'
    out["yaw_targets"] = [stamped(0.0, grounded=[True])]
    assert _masks(out, t, n).astype(int).tolist() == [[0, 0, 0]] * 5
    out["normal_forces"] = []
    out["pitch_torques"] = [stamped(0.0, grounded=[True, False, False]),
                            stamped(1.5, grounded=[False, False, True])]
    assert _masks(out, t, n).astype(int).tolist() == [[1, 0, 0]] * 3 + [[0, 0, 1]] * 2
    # none at all: every link grounded
    # a mask recorded as 0/1 integers reads as booleans
    out["pitch_torques"] = [stamped(0.0, grounded=np.array([1, 0, 2], dtype=np.uint8))]
    as_int = _masks(out, t, n)
    assert as_int.dtype == bool and as_int.tolist() == [[True, False, True]] * 5
    empty = _masks({"yaw_targets": [], "normal_forces": [], "pitch_torques": []}, t, n)
    assert empty.dtype == bool and empty.shape == (5, 3) and empty.all()


def test_joint_index_orders_by_number():
    names = ["pitch_2", "yaw_10", "yaw_2", "yaw_1", "pitch_1", "yaw_x", "myyaw_3", "yaw_3b"]
    assert _joint_index(names, "yaw") == [3, 2, 1]  # yaw_1, yaw_2, yaw_10
    assert _joint_index(names, "pitch") == [4, 0]
    assert _joint_index(names, "roll") == []


def test_settings_from_the_metadata_else_the_last_message():
    msgs = [M(data='{"a": 1}'), M(data='{"c": 3}'), M(data='{"b": 2}')]
    custom = [None, {}, {"other": "{}"}, {SETTINGS_KEY: "not json"}, {SETTINGS_KEY: "[1, 2]"},
              {SETTINGS_KEY: '{"complete": true}'}, {SETTINGS_KEY: '{"late": 1}'}]
    assert _settings(custom, msgs) == {"complete": True}  # the first object; wins over msgs
    assert _settings([None, {}], msgs) == {"b": 2}  # the last message (a recovered bag)
    assert _settings([], [M(data="{oops"), M(data="[3]")]) == {}
    assert _settings([], []) == {}
    assert _settings([{SETTINGS_KEY: json.dumps({"x": 0.5})}], []) == {"x": 0.5}


def test_friction_law():
    nf = [M(friction="stribeck"), M(friction="coulomb")]
    assert _law({"normal_forces": nf}, {"friction": "viscous_x"}) == "viscous_x"  # settings first
    assert _law({"normal_forces": nf}, {}) == "stribeck"  # the first NormalForces
    assert _law({"normal_forces": [M(friction=""), M(friction="coulomb")]}, {}) == "viscous"
    assert _law({"normal_forces": [M()]}, {}) == "viscous"  # a message from before the field
    assert _law({"normal_forces": []}, {}) == "viscous"
    assert _law({"normal_forces": []}, {"friction": ""}) == "viscous"


def test_faults_are_errors_only_in_first_seen_order():
    status = [M(level=2, message="b"), M(level=1, message="warn"), M(level=b"\x02", message="a"),
              M(level=2, message="b"), M(level=b"\x00", message="ok"), M(level=3, message="stale")]
    assert _faults(status) == ["b", "a"]
    assert _faults([]) == []


@pytest.mark.parametrize(("v", "want"), [("0.5", 0.5), (3, 3.0), (np.float32(0.25), 0.25),
                                         (None, None), ("x", None), ([1], None),
                                         (float("inf"), None), ("nan", None), (-2.0, -2.0)])
def test_as_float(v, want):
    assert _as_float(v) == want

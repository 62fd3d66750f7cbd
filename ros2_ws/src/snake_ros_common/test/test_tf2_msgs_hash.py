"""The workspace's message-only tf2_msgs is upstream's type: its RIHS01 hash (rosidl's type
description, share/tf2_msgs/msg/TFMessage.json) equals upstream's (ros2/geometry2 jazzy, as
`ros2 topic info -v /tf` shows it for robot_state_publisher) and rosbags' bundled Jazzy
definition's, and a TFMessage written with it decodes in rosbags' own typestore."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

UPSTREAM = 'RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087'


def _type_description() -> Path:
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        path = Path(prefix) / 'share' / 'tf2_msgs' / 'msg' / 'TFMessage.json'
        if prefix and path.is_file():
            return path
    pytest.skip('tf2_msgs not built: run scripts/setup.sh and source scripts/env.sh')


def test_tf2_msgs_type_hash_is_upstreams() -> None:
    data = json.loads(_type_description().read_text())
    hashes = {h['type_name']: h['hash_string'] for h in data['type_hashes']}
    assert hashes['tf2_msgs/msg/TFMessage'] == UPSTREAM
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_JAZZY)
    assert store.hash_rihs01('tf2_msgs/msg/TFMessage') == UPSTREAM
    # the nested types are the message wheels' own
    assert hashes['geometry_msgs/msg/TransformStamped'] == store.hash_rihs01(
        'geometry_msgs/msg/TransformStamped')


def test_a_tf_message_decodes_in_rosbags_typestore() -> None:
    _type_description()
    from geometry_msgs.msg import TransformStamped
    from rclpy.serialization import serialize_message
    from rosbags.typesys import Stores, get_typestore
    from tf2_msgs.msg import TFMessage

    ts = TransformStamped(child_frame_id='base_link')
    ts.header.frame_id, ts.header.stamp.sec = 'odom', 7
    ts.transform.translation.x, ts.transform.rotation.w = 1.5, 1.0
    raw = serialize_message(TFMessage(transforms=[ts]))
    msg = get_typestore(Stores.ROS2_JAZZY).deserialize_cdr(raw, 'tf2_msgs/msg/TFMessage')
    (t,) = msg.transforms
    assert (t.header.frame_id, t.child_frame_id, t.header.stamp.sec) == ('odom', 'base_link', 7)
    assert (t.transform.translation.x, t.transform.rotation.w) == (1.5, 1.0)

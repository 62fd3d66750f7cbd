"""The QoS of the graph's topics: every subscriber of the graph matches its publisher, the
commands queue holds the whole lookahead, and /clock is what rclpy's TimeSource asks for."""

import pytest
from rclpy.qos import (
    DurabilityPolicy,
    QoSCompatibility,
    QoSProfile,
    ReliabilityPolicy,
    qos_check_compatible,
)
from snake_ros_common import qos
from snake_ros_common.topics import resolve


def _compatible(pub: QoSProfile, sub: QoSProfile) -> bool:
    """Not an error (a WARNING only says that system_default liveliness cannot be checked)."""
    return qos_check_compatible(pub, sub)[0] != QoSCompatibility.ERROR


def test_commands_are_reliable_latched_and_hold_the_whole_lookahead():
    gait_params = pytest.importorskip("snake_gait_controller.gait_params")
    lookahead = next(p for p in gait_params.gait_params() if p.name == "lookahead")
    assert qos.COMMAND_QOS.depth >= lookahead.hi  # a late joiner still gets every step ahead
    assert qos.COMMAND_QOS.reliability == ReliabilityPolicy.RELIABLE
    assert qos.COMMAND_QOS.durability == DurabilityPolicy.TRANSIENT_LOCAL


def test_status_is_latched():
    assert qos.STATUS_QOS.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert qos.STATUS_QOS.reliability == ReliabilityPolicy.RELIABLE


def test_clock_matches_rclpy_time_source():
    # rclpy.time_source subscribes /clock with QoSProfile(depth=1, reliability=BEST_EFFORT)
    time_source = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
    assert qos.CLOCK_QOS.depth == 1
    assert _compatible(qos.CLOCK_QOS, time_source)


def test_clock_carries_the_gait_progress_reliably():
    # the lockstep gait paces on /clock: its reliable subscription must match the publisher
    assert qos.PROGRESS_QOS.reliability == ReliabilityPolicy.RELIABLE
    assert _compatible(qos.CLOCK_QOS, qos.PROGRESS_QOS)


def test_every_recorded_topic_matches_its_publisher():
    mi = pytest.importorskip("snake_gait_controller.monitor_interface")
    published = {"/clock": qos.CLOCK_QOS, "/sim/status": qos.STATUS_QOS,
                 **dict.fromkeys(("/gait/yaw_targets",
                                  "/torque/pitch_torques"), qos.COMMAND_QOS),
                 **dict.fromkeys(("/sim/joint_states", "/sim/normal_forces", "/sim/base_odom",
                                  "/sim/cm_odom", "/sim/markers", "/joint_states",
                                  "/sim/predicted_normal_forces"),
                                 qos.STATE_QOS),
                 "/tf": qos.TF_QOS,
                 **dict.fromkeys(("/robot_description", "/tf_static"), qos.LATCHED_QOS)}
    assert {resolve(t) for t in mi.TOPICS} == set(published)  # names resolved in the root ns
    for topic, (_, _, sub) in mi.TOPICS.items():
        assert _compatible(published[resolve(topic)], sub), topic


def test_a_mismatch_is_detected():
    # the check above can fail: a reliable subscriber of a best-effort publisher never matches
    assert not _compatible(qos.CLOCK_QOS, qos.COMMAND_QOS)


def test_latched_and_tf_as_robot_state_publisher_and_tf2_ros():
    # robot_state_publisher / StaticTransformBroadcaster: reliable, transient local, depth 1;
    # TransformBroadcaster: reliable, volatile, depth 100
    assert (qos.LATCHED_QOS.depth, qos.LATCHED_QOS.durability) == (
        1, DurabilityPolicy.TRANSIENT_LOCAL)
    assert qos.LATCHED_QOS.reliability == ReliabilityPolicy.RELIABLE
    assert (qos.TF_QOS.depth, qos.TF_QOS.durability) == (100, DurabilityPolicy.VOLATILE)
    assert qos.TF_QOS.reliability == ReliabilityPolicy.RELIABLE

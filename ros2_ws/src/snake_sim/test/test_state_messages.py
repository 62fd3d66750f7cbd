"""The simulator's state messages, filled for a fake node (no ROS graph)."""

import copy

import numpy as np
import pytest
from snake_model.engine.control_step import Physics
from snake_model.physics.robot import Robot
from snake_ros_common.topics import resolve
from snake_sim.lockstep import StepContact
from snake_sim.state_messages import StatePublisher

N = 6


class _Pub:
    def __init__(self, topic: str, msg_type) -> None:
        self.topic_name, self.msg_type, self.sent = topic, msg_type, []

    def publish(self, msg) -> None:
        if isinstance(msg, bytes):  # serialized once, published raw (as rclpy takes it)
            from rclpy.serialization import deserialize_message
            msg = deserialize_message(msg, self.msg_type)
        self.sent.append(copy.deepcopy(msg))  # the publisher fills one message in place


class _Node:
    def __init__(self) -> None:
        self.values = {'base_odom_period': 0.05, 'marker_period': 0.1, 'lift_height': 0.02,
                       'publish_tf': True, 'view_rate': 20.0}
        self.pubs: dict[str, _Pub] = {}

    def create_publisher(self, msg_type, topic, qos) -> _Pub:
        name = resolve(topic)  # as ROS resolves a relative name in the root namespace
        return self.pubs.setdefault(name, _Pub(name, msg_type))


def test_the_state_of_a_step_goes_out_as_documented() -> None:
    node = _Node()
    physics = Physics(Robot(n=N), 0.1, 0.5, 400.0, 40.0, 0.01)
    out = StatePublisher(node, physics)
    phi, rates = np.linspace(-0.2, 0.2, N - 1), np.linspace(0.1, 0.5, N - 1)
    y = physics.initial_state(0.3, phi, rates)
    grounded = np.array([True, False, True, True, False, True])
    p = np.where(grounded, 1.0, 0.0)
    step = StepContact(p, grounded, np.arange(N - 1, dtype=float), False)
    tau = -np.arange(N - 1, dtype=float)
    for k in range(3):
        out.publish(k, 0.03 * k, y, tau, physics.contact(p), step)
    nf = node.pubs['/sim/normal_forces'].sent
    assert [m.step for m in nf] == [0, 1, 2] and nf[-1].grounded == grounded.tolist()
    assert np.array_equal(nf[-1].p, physics.contact(p).p) and not nf[-1].fallback
    assert (nf[-1].c_xo, nf[-1].c_yo) == (0.1, 0.5)
    js = node.pubs['/sim/joint_states'].sent[-1]
    assert js.name[:2] == ['yaw_1', 'yaw_2'] and js.name[N - 1] == 'pitch_1'
    assert np.allclose(js.position, np.concatenate((phi, np.zeros(N - 1))))
    assert np.allclose(js.velocity, np.concatenate((rates, np.zeros(N - 1))))
    assert np.array_equal(js.effort, np.concatenate((tau, step.tau_hat)))
    assert (js.header.stamp.sec, js.header.stamp.nanosec) == (0, 60_000_000)
    cm = node.pubs['/sim/cm_odom'].sent[-1]
    assert (cm.pose.pose.position.x, cm.pose.pose.position.y) == pytest.approx(
        tuple(physics.cm(y)), abs=1e-15)
    assert len(node.pubs['/sim/base_odom'].sent) == 2  # at t = 0 and 0.06: every 0.05 s
    assert len(node.pubs['/sim/markers'].sent) == 1  # at t = 0 (then every 0.1 s)
    assert len(node.pubs['/clock'].sent) == 3
    # the views at 20 Hz: at t = 0 and 0.06 (the first step at least 0.05 s after t = 0)
    for topic in ('/sim/cm_odom', '/joint_states', '/tf'):
        assert len(node.pubs[topic].sent) == 2, topic
    assert node.pubs['/joint_states'].sent[-1] == js  # the same JointState
    out.publish(3, 0.07, y, tau, physics.contact(p), step, last=True)  # the closing state
    assert len(node.pubs['/sim/base_odom'].sent) == 3 and len(node.pubs['/sim/markers'].sent) == 2
    for topic in ('/sim/cm_odom', '/joint_states', '/tf'):  # the closing state: on every view
        assert len(node.pubs[topic].sent) == 3, topic
    assert len(node.pubs['/sim/joint_states'].sent) == 4  # every step
    out.status('error', 'conflicting', 2, 0.06)
    s = node.pubs['/sim/status'].sent[-1]
    assert s.message == 'conflicting' and s.values[0].value == '2'
    assert node.publish_counts['/sim/joint_states'] == 4


def test_markers_are_refilled_for_each_mask_and_pose() -> None:
    from snake_model.physics.kinematics import joint_positions, link_angles
    node = _Node()
    physics = Physics(Robot(n=N), 0.1, 0.5, 400.0, 40.0, 0.01)
    out = StatePublisher(node, physics)
    rng = np.random.default_rng(3)
    masks = ([True] * N, [True, False] * (N // 2), [False] * (N - 1) + [True])
    for i, grounded in enumerate(masks):
        grounded = np.array(grounded)
        y = physics.initial_state(0.3, rng.uniform(-1, 1, N - 1), np.zeros(N - 1))
        out.publish_markers(0.1 * i, y, physics.cm(y), grounded)
        body, lifted, sphere = node.pubs['/sim/markers'].sent[-1].markers
        angles = link_angles(y[2], y[3:N + 2])
        pts = np.asarray(joint_positions(y[0], y[1], angles, physics.robot.l))
        pts = pts if pts.shape[0] == N + 1 else pts.T
        for m, sel in ((body, grounded), (lifted, ~grounded)):
            want = [pts[j, :2] for i_ in np.flatnonzero(sel) for j in (i_, i_ + 1)]
            assert np.array_equal(np.reshape([(p.x, p.y) for p in m.points], (-1, 2)),
                                  np.reshape(want, (-1, 2)))
            assert m.header.stamp.nanosec == round(1e8 * i) % 10**9
        assert (sphere.pose.position.x, sphere.pose.position.y) == tuple(physics.cm(y))
        assert (body.id, lifted.id, sphere.id, body.type) == (0, 1, 2, body.LINE_LIST)


def test_robot_description_tf_and_joint_states() -> None:
    import xml.etree.ElementTree as ET

    from snake_model import description
    node = _Node()
    node.values['view_rate'] = 0.0  # the views at every step
    robot = Robot(n=N)
    physics = Physics(robot, 0.1, 0.5, 400.0, 40.0, 0.01)
    out = StatePublisher(node, physics)
    (urdf,) = node.pubs['/robot_description'].sent  # once, on construction
    assert urdf.data == description.urdf(robot) and ET.fromstring(urdf.data).tag == 'robot'
    (static,) = node.pubs['/tf_static'].sent
    assert [(t.header.frame_id, t.child_frame_id) for t in static.transforms] == \
        description.static_frames(N)
    phi = np.linspace(-0.3, 0.3, N - 1)
    y = physics.initial_state(0.3, phi, np.zeros(N - 1))
    grounded = np.array([True, False, True, True, False, True])
    step = StepContact(np.where(grounded, 1.0, 0.0), grounded, np.zeros(N - 1), False)
    for k in range(2):
        out.publish(k, 0.01 * k, y, np.zeros(N - 1), physics.contact(step.p), step)
    tf = node.pubs['/tf'].sent
    assert len(tf) == 2 and len(tf[-1].transforms) == N
    assert [(t.header.frame_id, t.child_frame_id) for t in tf[-1].transforms] == \
        description.dynamic_frames(N)
    assert {(t.header.stamp.sec, t.header.stamp.nanosec) for t in tf[-1].transforms} == {
        (0, 10_000_000)}
    poses = description.frame_poses(y[0], y[1], y[2], phi, description.link_heights(
        grounded, 0.02), robot.l)
    for t, (x, yy, z, yaw) in zip(tf[-1].transforms, poses, strict=True):
        tr, q = t.transform.translation, t.transform.rotation
        assert (tr.x, tr.y, tr.z) == pytest.approx((x, yy, z), abs=1e-15)
        assert 2 * np.arctan2(q.z, q.w) == pytest.approx(yaw, abs=1e-12)
    std, sim = node.pubs['/joint_states'].sent, node.pubs['/sim/joint_states'].sent
    assert std == sim and std[-1].name == description.joint_names(N)
    base = node.pubs['/sim/base_odom'].sent[-1]
    assert (base.header.frame_id, base.child_frame_id) == ('odom', 'base_link')


def test_publish_tf_false_leaves_the_joints_to_robot_state_publisher() -> None:
    node = _Node()
    node.values['publish_tf'] = False
    physics = Physics(Robot(n=N), 0.1, 0.5, 400.0, 40.0, 0.01)
    out = StatePublisher(node, physics)
    grounded = np.ones(N, dtype=bool)
    step = StepContact(np.ones(N), grounded, np.zeros(N - 1), False)
    y = physics.initial_state(0.3, np.zeros(N - 1), np.zeros(N - 1))
    out.publish(0, 0.0, y, np.zeros(N - 1), physics.contact(step.p), step)
    (static,) = node.pubs['/tf_static'].sent
    assert [(t.header.frame_id, t.child_frame_id) for t in static.transforms] == [
        ('base_link', 'link_1')]
    (tf,) = node.pubs['/tf'].sent
    assert [(t.header.frame_id, t.child_frame_id) for t in tf.transforms] == [
        ('odom', 'base_link')]

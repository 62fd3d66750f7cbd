"""The simulator's state topics: one publisher each, messages allocated once and filled in place.

At the start t_k of every control step: /clock (the gait's progress), /sim/normal_forces
(contact of step k) and /sim/joint_states (efforts of step k at t_k): what the energy monitor
needs at every step (engine:=mujoco: also /sim/predicted_normal_forces, the torque node's p
beside the measured ones). The views go out at ``view_rate`` Hz of sim time: the same
JointState on joint_states, the frames on tf (robot_messages.py: robot_description and
tf_static once) and /sim/cm_odom; /sim/base_odom every ``base_odom_period``, /sim/markers every
``marker_period`` sim seconds. Every view goes out at the run's first state (t_0, the first
step's start) and at its closing state, so a bag holds both ends; in between, at the first
t_k at least one period after the last one. /clock also at every RK4 sub-step; /sim/status on
change. Frames per REP 105: the odometry and markers in ``odom``, the base odometry's child
``base_link`` (snake_model.description). The views are off the lockstep path: each message
every step is one more publish and delivery per step (bench/bench_graph.py).
"""

from __future__ import annotations

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from snake_model.description import BASE_LINK, ODOM
from snake_model.engine.control_step import Physics
from snake_model.physics.kinematics import joint_positions, link_angles
from snake_msgs.msg import NormalForces
from snake_ros_common.message_fields import (
    joint_names,
    set_stamp,
    stamp_fields,
    to_bool_list,
    to_float_seq,
    yaw_quaternion,
)
from snake_ros_common.node_runner import counted_publisher
from snake_ros_common.qos import CLOCK_QOS, STATE_QOS, STATUS_QOS
from snake_ros_common.topics import (
    BASE_ODOM,
    CLOCK,
    CM_ODOM,
    JOINT_STATES,
    MARKERS,
    NORMAL_FORCES,
    PREDICTED_FORCES,
    ROBOT_JOINT_STATES,
    STATUS,
)
from visualization_msgs.msg import Marker, MarkerArray

from snake_sim.robot_messages import RobotPublisher


class StatePublisher:
    """Publishes the simulator's state topics for ``node`` (a robot of physics.robot.n links)."""

    def __init__(self, node, physics: Physics) -> None:
        self.node, self.physics, self.n = node, physics, physics.robot.n
        topics = ((CLOCK, ClockMsg, CLOCK_QOS), (JOINT_STATES, JointState, STATE_QOS),
                  (ROBOT_JOINT_STATES, JointState, STATE_QOS),
                  (NORMAL_FORCES, NormalForces, STATE_QOS),
                  (BASE_ODOM, Odometry, STATE_QOS), (CM_ODOM, Odometry, STATE_QOS),
                  (MARKERS, MarkerArray, STATE_QOS),
                  (STATUS, DiagnosticStatus, STATUS_QOS))
        self.pubs = {t: counted_publisher(node, cls, t, qos) for t, cls, qos in topics}
        v = node.values
        if v.get('engine', 'planar') != 'planar':  # measured p: the prediction goes beside
            self.pubs[PREDICTED_FORCES] = counted_publisher(node, NormalForces,
                                                            PREDICTED_FORCES, STATE_QOS)
        self.robot_out = RobotPublisher(node, physics.robot, v['lift_height'], v['publish_tf'])
        self.pubs.update(self.robot_out.pubs)
        self.js = JointState(name=joint_names(self.n))
        self.nf, self.clock = NormalForces(), ClockMsg()
        self.base, self.cmo = Odometry(), Odometry()
        for o, child in ((self.base, BASE_LINK), (self.cmo, 'cm')):
            o.header.frame_id, o.child_frame_id = ODOM, child
        self.next_marker_t = self.next_base_t = self.next_view_t = 0.0
        self.markers: MarkerArray | None = None  # built on first use, then refilled
        self._points: list[Point] = []

    LEVELS = {'ok': DiagnosticStatus.OK, 'warn': DiagnosticStatus.WARN,
              'error': DiagnosticStatus.ERROR}

    def status(self, level: str, message: str, k: int, t: float) -> None:
        """/sim/status at level 'ok', 'warn' or 'error', with the step and time."""
        s = DiagnosticStatus(level=self.LEVELS[level], name='simulator', message=message,
                             hardware_id='snake_sim')
        s.values = [KeyValue(key='step', value=str(k)), KeyValue(key='t', value=f'{t:.6f}')]
        self.pubs[STATUS].publish(s)

    def publish_clock(self, t: float) -> None:
        self.clock.clock.sec, self.clock.clock.nanosec = stamp_fields(t)
        self.pubs[CLOCK].publish(self.clock)

    def publish(self, k: int, t: float, y: np.ndarray, tau: np.ndarray, contact, step,
                last: bool = False, tau_pitch: np.ndarray | None = None) -> None:
        """State y at time t with the yaw torques tau and the contact ``step`` of step k
        (``step``: an object with p, grounded, tau_hat and fallback); ``last``: the run's
        closing state, which goes out on every topic. ``tau_pitch``: the pitch efforts
        (None: step.tau_hat). engine:=mujoco: contact.p is measured, and the torque node's
        prediction (step.p) goes out on /sim/predicted_normal_forces."""
        n2, v = self.n + 2, self.node.values
        cm = self.physics.cm(y)
        self.publish_clock(t)
        nf = self.nf
        set_stamp(nf.header.stamp, t)
        nf.step, nf.fallback, nf.c_xo, nf.c_yo = (k, step.fallback, self.physics.c_xo,
                                                  self.physics.c_yo)
        nf.friction = self.physics.friction
        nf.p, nf.grounded = to_float_seq(contact.p), to_bool_list(step.grounded)
        self.pubs[NORMAL_FORCES].publish(nf)
        if PREDICTED_FORCES in self.pubs:
            nf.p = to_float_seq(step.p)
            self.pubs[PREDICTED_FORCES].publish(nf)
        view = last or v['view_rate'] <= 0 or t >= self.next_view_t - 1e-9
        if view:
            self.next_view_t = t + (1.0 / v['view_rate'] if v['view_rate'] > 0 else 0.0)
        odoms = [(self.cmo, CM_ODOM, cm, self.physics.cm_velocity(y), None, 0.0)] if view else []
        if last or v['base_odom_period'] <= 0 or t >= self.next_base_t - 1e-9:
            self.next_base_t = t + v['base_odom_period']
            odoms.insert(0, (self.base, BASE_ODOM, y[:2], y[n2:n2 + 2], y[2],
                             y[n2 + 2]))
        for o, _, pos, vel, yaw, rate in odoms:
            set_stamp(o.header.stamp, t)
            o.pose.pose.position.x, o.pose.pose.position.y = float(pos[0]), float(pos[1])
            if yaw is not None:
                qo = o.pose.pose.orientation
                qo.x, qo.y, qo.z, qo.w = yaw_quaternion(float(yaw))
            o.twist.twist.linear.x, o.twist.twist.linear.y = float(vel[0]), float(vel[1])
            o.twist.twist.angular.z = float(rate)
        for o, topic, *_ in odoms:
            self.pubs[topic].publish(o)
        js = self.js
        set_stamp(js.header.stamp, t)
        pitch, pitch_rate = self.physics.pitch_joints(y)
        js.position = to_float_seq(np.concatenate((y[3:n2], pitch)))
        js.velocity = to_float_seq(np.concatenate((y[n2 + 3:2 * n2], pitch_rate)))
        js.effort = to_float_seq(np.concatenate(
            (tau, step.tau_hat if tau_pitch is None else tau_pitch)))
        raw = serialize_message(js)  # once, for both topics
        self.pubs[JOINT_STATES].publish(raw)
        if view:
            self.pubs[ROBOT_JOINT_STATES].publish(raw)
            self.robot_out.publish(t, y, step.grounded)
        if v['marker_period'] > 0 and (last or t >= self.next_marker_t - 1e-9):
            self.next_marker_t = t + v['marker_period']
            self.publish_markers(t, y, cm, step.grounded)

    def publish_markers(self, t: float, y: np.ndarray, cm: np.ndarray,
                        grounded: np.ndarray) -> None:
        """The body as two LINE_LISTs (grounded, lifted links) and the CM as a sphere: one
        MarkerArray, built once and refilled (its Point objects too, from a pool)."""
        n = self.n
        pts = joint_positions(y[0], y[1], link_angles(y[2], y[3:n + 2]), self.physics.robot.l)
        pts = np.asarray(pts)
        if pts.shape[0] != n + 1:
            pts = pts.T
        if self.markers is None:
            self.markers = self._new_markers()
            self._points = [Point() for _ in range(2 * n)]  # every link once, ends twice
        body, lifted, sphere = self.markers.markers
        used = 0
        for m, sel in ((body, grounded), (lifted, ~grounded)):
            idx = np.flatnonzero(sel)
            ends = pts[np.column_stack((idx, idx + 1)).reshape(-1), :2].tolist()
            chunk = self._points[used:used + len(ends)]
            for pt, (px, py) in zip(chunk, ends, strict=True):
                pt.x, pt.y = px, py
            m.points, used = chunk, used + len(ends)
        sphere.pose.position.x, sphere.pose.position.y = float(cm[0]), float(cm[1])
        for m in self.markers.markers:
            set_stamp(m.header.stamp, t)
        self.pubs[MARKERS].publish(self.markers)

    @staticmethod
    def _new_markers() -> MarkerArray:
        arr = MarkerArray()
        for mid, (width, rgb) in enumerate(((0.02, (0.1, 0.6, 0.1)), (0.008, (0.9, 0.4, 0.0)))):
            m = Marker(ns='body', id=mid, type=Marker.LINE_LIST, action=Marker.ADD)
            m.header.frame_id = ODOM
            m.scale.x = width
            m.color.r, m.color.g, m.color.b, m.color.a = (*rgb, 1.0)
            m.pose.orientation.w = 1.0
            arr.markers.append(m)
        c = Marker(ns='cm', id=2, type=Marker.SPHERE, action=Marker.ADD)
        c.header.frame_id = ODOM
        c.pose.orientation.w = 1.0
        c.scale.x = c.scale.y = c.scale.z = 0.03
        c.color.r, c.color.b, c.color.a = 0.2, 0.9, 1.0
        arr.markers.append(c)
        return arr

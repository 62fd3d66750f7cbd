"""Simulator node: integrates the planar snake over each control step and owns the time (/clock).

Step k (t_k to t_{k+1} = t_k + YawTargets.dt):
  * contact held over the step: normal forces recovered from PitchTorques k
    (normal_forces_from_pitch_torques) for the shape YawTargets k.phi_hold and the mask of
    GroundingMask k; if those torques are infeasible, late (torque_timeout; malformed ones are
    dropped on arrival with a warning) or for another shape, all links are grounded with
    p = m g each and zero pitch torques (fallback);
  * the joints track the quintic Hermite reference between targets k and k+1 (closed_loop with
    k_p, k_d on top of the feed-forward phi_ddot), RK4 sub-steps of at most integration_step.

Lockstep (default): step k is integrated once YawTargets k and k+1, GroundingMask k and
PitchTorques k are in (the handshake is on those reliable topics, never on /clock). Before it,
the state at t_k goes out: /clock, /sim/normal_forces (step k), /sim/base_odom, /sim/cm_odom,
/sim/joint_states (efforts of step k at t_k), every marker_period /sim/markers, and
/sim/status on change. A target with ``last`` set closes the run: the state at its time is
published and the simulator idles. Free-run: a wall timer steps at real_time_factor with the
latest commands (Taylor extrapolation of the latest target).

The reset service (std_srvs/Trigger, /sim/reset) puts the robot back to x_h = y_h = 0,
theta_1 = alpha, the joints as currently commanded, the base at rest; time keeps going.
"""

from __future__ import annotations

import math
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from snake_msgs.msg import GroundingMask, NormalForces, PitchTorques, YawTargets
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

from snake_sim.discovery import missing_subscribers, node_names
from snake_sim.dynamics import base_velocity_at_rest
from snake_sim.environments import ENVIRONMENTS
from snake_sim.integrator import rk4_step
from snake_sim.kinematics import center_of_mass, joint_positions, link_angles
from snake_sim.message_fields import (
    InvalidFieldError,
    bool_array,
    finite_scalar,
    float_array,
    joint_names,
    set_stamp,
    stamp_fields,
    to_bool_list,
    to_float_seq,
    yaw_quaternion,
)
from snake_sim.node_runner import counted_publisher, run_node
from snake_sim.parameters import (
    Param,
    ParameterError,
    counts_param,
    declare_parameters,
    robot_params,
)
from snake_sim.qos import CLOCK_QOS, COMMAND_QOS, STATE_QOS, STATUS_QOS
from snake_sim.reference import hermite5, taylor
from snake_sim.robot import Robot
from snake_sim.statics import normal_forces_from_pitch_torques
from snake_sim.tracking import Contact, closed_loop, max_stable_step

SHAPE_TOL = 1e-9  # PitchTorques.phi vs YawTargets.phi_hold [rad]
FALLBACK_WARN = 'pitch torques missing or invalid: lifted links dropped (all grounded)'


class Target:
    """A validated YawTargets message."""

    __slots__ = ('step', 't', 'dt', 'last', 'alpha', 'ref', 'phi_hold')

    def __init__(self, msg: YawTargets, n: int) -> None:
        k = n - 1
        self.step, self.last = int(msg.step), bool(msg.last)
        self.t = finite_scalar(msg.time, 'time')
        self.dt = finite_scalar(msg.dt, 'dt')
        self.alpha = finite_scalar(msg.alpha, 'alpha')
        if self.dt < 0.0 or (self.dt == 0.0 and not self.last):
            raise InvalidFieldError('dt', f'must be > 0 (0 only on the last target); got {self.dt}')
        self.ref = (float_array(msg.phi, k, 'phi'), float_array(msg.phi_dot, k, 'phi_dot'),
                    float_array(msg.phi_ddot, k, 'phi_ddot'))
        self.phi_hold = float_array(msg.phi_hold, k, 'phi_hold')


class Physics:
    """The integration of one control step (no ROS): thin shell over snake_sim."""

    def __init__(self, robot: Robot, c_xo: float, c_yo: float, k_p: float, k_d: float,
                 h_max: float) -> None:
        self.robot, self.c_xo, self.c_yo = robot, c_xo, c_yo
        self.k_p, self.k_d, self.h_max = k_p, k_d, h_max
        self.fallback_p = np.full(robot.n, robot.m * robot.g)

    def initial_state(self, alpha: float, phi: np.ndarray, phi_dot: np.ndarray) -> np.ndarray:
        """q = [0, 0, alpha, phi], base velocity at rest (paper sec V.A)."""
        q = np.concatenate(([0.0, 0.0, alpha], phi))
        return np.concatenate((q, base_velocity_at_rest(q, phi_dot, self.robot), phi_dot))

    def contact(self, p: np.ndarray) -> Contact:
        return Contact.from_normal_forces(p, self.c_xo, self.c_yo, self.robot.l)

    def torques(self, y: np.ndarray, ref, contact: Contact) -> tuple[np.ndarray, np.ndarray]:
        """dy/dt and the yaw torques at y for the reference ref."""
        return closed_loop(y, ref, contact, self.robot, self.k_p, self.k_d)

    def _substeps(self, dt: float, contact: Contact) -> tuple[int, float]:
        h = min(self.h_max, max_stable_step(contact, self.robot.m))
        n_sub = max(1, math.ceil(dt / h - 1e-9))
        return n_sub, dt / n_sub

    def integrate(self, y: np.ndarray, start, end, dt: float, contact: Contact,
                  on_substep=None, dy0: np.ndarray | None = None) -> np.ndarray:
        """y at the end of a step of length dt on the Hermite reference from start to end
        (end None: Taylor extrapolation of start). ``on_substep(s)`` is called after every RK4
        sub-step but the last, with s the time since the step's start; ``dy0`` is dy/dt at
        the start, if the caller has it."""
        robot, k_p, k_d = self.robot, self.k_p, self.k_d
        if end is None:
            def f(s, y):
                return closed_loop(y, taylor(start, s), contact, robot, k_p, k_d)[0]
        else:
            def f(s, y):
                return closed_loop(y, hermite5(start, end, dt, s), contact, robot, k_p, k_d)[0]
        n_sub, h = self._substeps(dt, contact)
        for i in range(n_sub):
            y = rk4_step(f, i * h, y, h, dy0 if i == 0 else None)
            if on_substep is not None and i + 1 < n_sub:
                on_substep((i + 1) * h)
        return y

    def cm(self, y: np.ndarray) -> np.ndarray:
        n = self.robot.n
        return center_of_mass(y[0], y[1], link_angles(y[2], y[3:n + 2]), self.robot.l)

    def cm_velocity(self, y: np.ndarray) -> np.ndarray:
        """d CM/dt (CM is smooth in q: central difference along q_dot)."""
        n2 = self.robot.n + 2
        q, qd = y[:n2], y[n2:2 * n2]
        eps = 1e-6 / max(1.0, float(np.max(np.abs(qd))))
        a = np.concatenate((q + eps * qd, qd))
        b = np.concatenate((q - eps * qd, qd))
        return (self.cm(a) - self.cm(b)) / (2 * eps)


def simulator_params() -> list[Param]:
    return [
        *robot_params(),
        Param('env', '', "friction preset a..h ('' : use c_xo, c_yo)",
              choices=('', *ENVIRONMENTS)),
        Param('c_xo', 0.1, 'tangential viscous friction coefficient [s/m]', 0.0, 100.0),
        Param('c_yo', 0.5, 'normal viscous friction coefficient [s/m]', 0.0, 100.0),
        Param('control_period', 0.01, 'control step (free-run) [s]', 0.0005, 1.0,
              read_only=True),
        Param('integration_step', 0.01, 'largest RK4 sub-step [s] (default: one sub-step per '
              'control step); /clock goes out at every sub-step', 1e-5, 1.0),
        Param('mode', 'lockstep', 'lockstep: wait for the commands of each step; free_run: '
              'wall timer at real_time_factor', choices=('lockstep', 'free_run'),
              read_only=True),
        Param('real_time_factor', 1.0, 'sim seconds per wall second (free-run)', 0.0, 1000.0,
              lo_open=True),
        Param('k_p', 400.0, 'joint tracking stiffness [1/s^2]', 0.0, 1e6),
        Param('k_d', 40.0, 'joint tracking damping [1/s]', 0.0, 1e4),
        Param('command_timeout', 2.0, 'wall seconds to wait (lockstep) before naming the '
              'missing node (repeated)', 0.01, 3600.0),
        Param('torque_timeout', 0.5, 'wall seconds without valid pitch torques before the '
              'fallback (all links grounded)', 0.0, 3600.0),
        Param('marker_period', 0.05, 'sim seconds between /sim/markers', 0.0, 60.0),
        Param('base_odom_period', 0.0, 'sim seconds between /sim/base_odom (0: every control '
              'step, like /sim/joint_states, /sim/normal_forces and /sim/cm_odom)', 0.0, 60.0),
        Param('max_ahead', 1000, 'commands (targets, masks, torques) for steps more than this '
              'many steps ahead of the simulator are dropped, with a throttled warning', 1,
              1_000_000),
        Param('wait_for', '', 'comma-separated nodes that must subscribe to every state topic '
              'before the state of step 0 goes out (e.g. energy_monitor)'),
        Param('force_residual_tol', 1e-6, 'largest equilibrium residual of received pitch '
              'torques [N]', 0.0, 1e3, lo_open=True),
        counts_param(),
    ]


class SimulatorNode(Node):
    """Planar snake simulator paced by the gait and torque nodes (lockstep) or a wall timer."""

    def __init__(self) -> None:
        super().__init__('simulator')
        v = declare_parameters(self, simulator_params())
        self.values = v
        self.robot = Robot(n=v['links'], m=v['mass'], l=v['half_length'])
        self.n = self.robot.n
        self.physics = Physics(self.robot, 0.0, 0.0, v['k_p'], v['k_d'], v['integration_step'])
        self._apply_env()
        self.add_post_set_parameters_callback(self._on_params_set)

        # wall timers only (no sim-time timer): the EventsExecutor is safe here
        self.events_executor_safe = True
        self.publish_counts: dict[str, int] = {}
        self.clock_pub = counted_publisher(self, ClockMsg, '/clock', CLOCK_QOS)
        self.js_pub = counted_publisher(self, JointState, '/sim/joint_states', STATE_QOS)
        self.nf_pub = counted_publisher(self, NormalForces, '/sim/normal_forces', STATE_QOS)
        self.base_pub = counted_publisher(self, Odometry, '/sim/base_odom', STATE_QOS)
        self.cm_pub = counted_publisher(self, Odometry, '/sim/cm_odom', STATE_QOS)
        self.marker_pub = counted_publisher(self, MarkerArray, '/sim/markers', STATE_QOS)
        self.status_pub = counted_publisher(self, DiagnosticStatus, '/sim/status', STATUS_QOS)
        self.create_subscription(YawTargets, '/gait/yaw_targets', self.on_targets, COMMAND_QOS)
        self.create_subscription(GroundingMask, '/gait/grounding_mask', self.on_mask,
                                 COMMAND_QOS)
        self.create_subscription(PitchTorques, '/torque/pitch_torques', self.on_torques,
                                 COMMAND_QOS)
        self.create_service(Trigger, '/sim/reset', self.on_reset)

        self.targets: dict[int, Target] = {}
        self.masks: dict[int, np.ndarray] = {}
        self.torques: dict[int, tuple | str] = {}  # (phi, grounded, tau_hat) or why not
        self.y: np.ndarray | None = None
        self.k = 0  # next step to integrate
        self.t = 0.0
        self.finished = False
        self.fallback = False
        self.latest_target: Target | None = None
        self.contact = self.physics.contact(self.physics.fallback_p)
        self.grounded = np.ones(self.n, dtype=bool)
        self.tau_hat = np.zeros(self.n - 1)
        self.next_marker_t = 0.0
        self.next_base_t = 0.0
        self.wait_since = time.monotonic()
        self.last_wait_log = self.wait_since
        self.steps_done = 0
        self.state_matched = False
        self.ready_k, self.ready_since = -1, self.wait_since
        self._init_messages()

        wall = Clock(clock_type=ClockType.STEADY_TIME)
        if v['mode'] == 'lockstep':
            self._watchdog = self.create_timer(0.02, self.on_watchdog, clock=wall)
        else:
            period = v['control_period'] / v['real_time_factor']
            self.create_timer(period, self.on_free_run_tick, clock=wall)
        self._status(DiagnosticStatus.OK, 'waiting for the first yaw targets')
        self.get_logger().info(
            f"simulator n={self.n} c_xo={self.physics.c_xo} c_yo={self.physics.c_yo} "
            f"mode={v['mode']} k_p={v['k_p']} k_d={v['k_d']} h={v['integration_step']}")

    # --- parameters ---
    def _apply_env(self) -> None:
        v = self.values
        c_xo, c_yo = ENVIRONMENTS[v['env']] if v['env'] else (v['c_xo'], v['c_yo'])
        p = self.physics
        p.c_xo, p.c_yo, p.k_p, p.k_d, p.h_max = (c_xo, c_yo, v['k_p'], v['k_d'],
                                                 v['integration_step'])

    def _on_params_set(self, params) -> None:
        self._apply_env()

    # --- messages out (allocated once) ---
    def _init_messages(self) -> None:
        n = self.n
        self.js = JointState()
        self.js.name = joint_names(n)
        self._zeros = np.zeros(n - 1)
        self.nf = NormalForces()
        self.base = Odometry()
        self.cmo = Odometry()
        for o, child in ((self.base, 'head'), (self.cmo, 'cm')):
            o.header.frame_id, o.child_frame_id = 'world', child
        self.clock_msg = ClockMsg()

    def _status(self, level: int, message: str) -> None:
        s = DiagnosticStatus(level=level, name='simulator', message=message,
                             hardware_id='snake_sim')
        s.values = [KeyValue(key='step', value=str(self.k if hasattr(self, 'k') else 0)),
                    KeyValue(key='t', value=f'{getattr(self, "t", 0.0):.6f}')]
        self.status_pub.publish(s)

    def publish_clock(self, t: float) -> None:
        msg = self.clock_msg
        msg.clock.sec, msg.clock.nanosec = stamp_fields(t)
        self.clock_pub.publish(msg)

    def publish_state(self, tau: np.ndarray) -> None:
        """State at self.t with the efforts and contact of step self.k."""
        y, n, t = self.y, self.n, self.t
        v = self.values
        cm = self.physics.cm(y)
        self.publish_clock(t)
        nf = self.nf
        set_stamp(nf.header.stamp, t)
        nf.step, nf.fallback, nf.c_xo, nf.c_yo = (self.k, self.fallback, self.physics.c_xo,
                                                  self.physics.c_yo)
        nf.p, nf.grounded = to_float_seq(self.contact.p), to_bool_list(self.grounded)
        self.nf_pub.publish(nf)
        n2 = n + 2
        base_due = v['base_odom_period'] <= 0 or t >= self.next_base_t - 1e-9
        odoms = [(self.cmo, self.cm_pub, cm, self.physics.cm_velocity(y), None, 0.0)]
        if base_due:
            self.next_base_t = t + v['base_odom_period']
            odoms.insert(0, (self.base, self.base_pub, y[:2], y[n2:n2 + 2], y[2], y[n2 + 2]))
        for o, _, pos, vel, yaw, rate in odoms:
            set_stamp(o.header.stamp, t)
            o.pose.pose.position.x, o.pose.pose.position.y = float(pos[0]), float(pos[1])
            if yaw is not None:
                qo = o.pose.pose.orientation
                qo.x, qo.y, qo.z, qo.w = yaw_quaternion(float(yaw))
            o.twist.twist.linear.x, o.twist.twist.linear.y = float(vel[0]), float(vel[1])
            o.twist.twist.angular.z = float(rate)
        for o, pub, *_ in odoms:
            pub.publish(o)
        js = self.js
        set_stamp(js.header.stamp, t)
        js.position = to_float_seq(np.concatenate((y[3:n2], self._zeros)))
        js.velocity = to_float_seq(np.concatenate((y[n2 + 3:2 * n2], self._zeros)))
        js.effort = to_float_seq(np.concatenate((tau, self.tau_hat)))
        self.js_pub.publish(js)
        if v['marker_period'] > 0 and t >= self.next_marker_t - 1e-9:
            self.next_marker_t = t + v['marker_period']
            self.publish_markers(cm)

    def publish_markers(self, cm: np.ndarray) -> None:
        y, n = self.y, self.n
        pts = joint_positions(y[0], y[1], link_angles(y[2], y[3:n + 2]), self.robot.l)
        pts = np.asarray(pts)
        if pts.shape[0] != n + 1:
            pts = pts.T
        arr = MarkerArray()
        for mid, (sel, width, rgb) in enumerate(((self.grounded, 0.02, (0.1, 0.6, 0.1)),
                                                 (~self.grounded, 0.008, (0.9, 0.4, 0.0)))):
            m = Marker(ns='body', id=mid, type=Marker.LINE_LIST, action=Marker.ADD)
            m.header.frame_id = 'world'
            set_stamp(m.header.stamp, self.t)
            m.scale.x = width
            m.color.r, m.color.g, m.color.b, m.color.a = (*rgb, 1.0)
            m.pose.orientation.w = 1.0
            ends = pts[np.column_stack((np.flatnonzero(sel), np.flatnonzero(sel) + 1))
                       .reshape(-1)].tolist()
            m.points = [Point(x=px, y=py) for px, py, *_ in ends]
            arr.markers.append(m)
        c = Marker(ns='cm', id=2, type=Marker.SPHERE, action=Marker.ADD)
        c.header.frame_id = 'world'
        set_stamp(c.header.stamp, self.t)
        c.pose.position.x, c.pose.position.y = float(cm[0]), float(cm[1])
        c.pose.orientation.w = 1.0
        c.scale.x = c.scale.y = c.scale.z = 0.03
        c.color.r, c.color.b, c.color.a = 0.2, 0.9, 1.0
        arr.markers.append(c)
        self.marker_pub.publish(arr)

    # --- messages in ---
    def _too_far(self, topic: str, step: int) -> bool:
        """True (with a throttled warning) for a command more than max_ahead steps ahead."""
        ahead = step - self.k
        if ahead <= self.values['max_ahead']:
            return False
        self.get_logger().warning(
            f'dropped {topic}: step: {step} is {ahead} steps ahead of the simulator (step '
            f"{self.k}); max_ahead is {self.values['max_ahead']}", throttle_duration_sec=2.0)
        return True

    def on_targets(self, msg: YawTargets) -> None:
        try:
            target = Target(msg, self.n)
        except InvalidFieldError as exc:
            self.get_logger().warning(f'dropped /gait/yaw_targets: {exc}',
                                      throttle_duration_sec=2.0)
            return
        if self._too_far('/gait/yaw_targets', target.step):
            return
        self.targets[target.step] = target
        if self.latest_target is None or target.step >= self.latest_target.step:
            self.latest_target = target
        if self.y is None and target.step == 0:
            self.y = self.physics.initial_state(target.alpha, target.ref[0], target.ref[1])
            self.t, self.k = target.t, 0
            self._status(DiagnosticStatus.OK, 'running')
        self.advance()

    def on_mask(self, msg: GroundingMask) -> None:
        if self._too_far('/gait/grounding_mask', int(msg.step)):
            return
        try:
            self.masks[int(msg.step)] = bool_array(msg.grounded, self.n, 'grounded')
        except InvalidFieldError as exc:
            self.get_logger().warning(f'dropped /gait/grounding_mask: {exc}',
                                      throttle_duration_sec=2.0)
            return
        self.advance()

    def on_torques(self, msg: PitchTorques) -> None:
        k = int(msg.step)
        if self._too_far('/torque/pitch_torques', k):
            return
        if msg.status == PitchTorques.STATUS_SOLVED:  # arrays checked on arrival
            n = self.n
            try:
                parsed = (float_array(msg.phi, n - 1, 'phi'),
                          bool_array(msg.grounded, n, 'grounded'),
                          float_array(msg.tau_hat, n - 1, 'tau_hat'))
            except InvalidFieldError as exc:
                # dropped: never replaces valid torques of the step; without valid ones the
                # step falls back after torque_timeout, as for missing torques
                self.get_logger().warning(f'dropped /torque/pitch_torques: {exc}',
                                          throttle_duration_sec=2.0)
                return
            self.torques[k] = parsed
        else:
            self.torques[k] = f'infeasible: {msg.reason}'
        self.advance()

    # --- contact of a step ---
    def _contact_from(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray] | str:
        """(p, grounded, tau_hat) from PitchTorques k, or why they cannot be used."""
        got = self.torques.get(k)
        if got is None:
            return 'missing'
        if isinstance(got, str):  # infeasible (malformed ones were dropped on arrival)
            return got
        phi, grounded, tau_hat = got
        target, mask = self.targets[k], self.masks.get(k)
        if np.max(np.abs(phi - target.phi_hold)) > SHAPE_TOL:
            return 'for another shape than YawTargets.phi_hold'
        if mask is not None and not np.array_equal(mask, grounded):
            return 'for another mask than GroundingMask'
        p, res = normal_forces_from_pitch_torques(phi, grounded, tau_hat, self.robot.m,
                                                  self.robot.l, self.robot.g)
        if not res < self.values['force_residual_tol']:
            return f'equilibrium residual {res:.3g} N'
        return p, grounded, tau_hat

    def _set_contact(self, k: int, allow_fallback: bool) -> bool:
        got = self._contact_from(k)
        if isinstance(got, str):
            if got == 'missing' and not allow_fallback:
                return False
            if not self.fallback:
                self.get_logger().warning(f'step {k}: {FALLBACK_WARN} ({got})')
                self._status(DiagnosticStatus.WARN, f'{FALLBACK_WARN} ({got})')
            self.fallback = True
            p, self.grounded = self.physics.fallback_p, np.ones(self.n, dtype=bool)
            self.tau_hat = np.zeros(self.n - 1)
        else:
            p, self.grounded, self.tau_hat = got
            if self.fallback:
                self.get_logger().info(f'step {k}: valid pitch torques again: recovered')
                self._status(DiagnosticStatus.OK, 'recovered: valid pitch torques')
            self.fallback = False
        self.contact = self.physics.contact(p)
        return True

    # --- lockstep ---
    def _subscribers_ready(self) -> bool:
        if self.state_matched:
            return True
        pubs = {'/clock': self.clock_pub, '/sim/joint_states': self.js_pub,
                '/sim/normal_forces': self.nf_pub, '/sim/base_odom': self.base_pub,
                '/sim/cm_odom': self.cm_pub, '/sim/markers': self.marker_pub,
                '/sim/status': self.status_pub}
        missing = missing_subscribers(self, pubs, node_names(self.values['wait_for']))
        if missing:
            if time.monotonic() - self.wait_since > 1.0:
                self.get_logger().warning(f"waiting for subscribers: {', '.join(missing)}",
                                          throttle_duration_sec=2.0)
            return False
        self.state_matched = True
        return True

    def advance(self) -> None:
        if self.values['mode'] != 'lockstep' or self.y is None or not self._subscribers_ready():
            return
        while not self.finished:
            k = self.k
            target = self.targets.get(k)
            if target is None:
                return
            if target.last:
                self._finish(target)
                return
            end = self.targets.get(k + 1)
            if end is None or k not in self.masks:
                return
            if self.ready_k != k:  # the torque timeout runs from here
                self.ready_k, self.ready_since = k, time.monotonic()
            waited = time.monotonic() - self.ready_since
            if not self._set_contact(k, waited >= self.values['torque_timeout']):
                return
            self.step(target, end)

    def step(self, target: Target, end: Target | None) -> None:
        k = self.k
        self.t = target.t
        dy0, tau = self.physics.torques(self.y, target.ref, self.contact)
        self.publish_state(tau)
        t0 = target.t
        self.y = self.physics.integrate(self.y, target.ref, end.ref if end else None,
                                        target.dt, self.contact,
                                        lambda s: self.publish_clock(t0 + s), dy0)
        self.k, self.t = k + 1, target.t + target.dt
        self.steps_done += 1
        self.wait_since = self.last_wait_log = time.monotonic()
        for d in (self.targets, self.masks, self.torques):
            d.pop(k - 1, None)

    def _finish(self, target: Target) -> None:
        """Publish the state at the closing target's time (contact of the last step)."""
        self.t = target.t
        _, tau = self.physics.torques(self.y, target.ref, self.contact)
        self.publish_state(tau)
        self.finished = True
        self._status(DiagnosticStatus.OK, f'finished at t={self.t:.6f} s after {self.k} steps')
        self.get_logger().info(f'run finished: t={self.t:.6f} s, {self.k} steps')

    def on_watchdog(self) -> None:
        if self.finished:
            self._watchdog.cancel()
            return
        if self.y is not None and self.k in self.targets:
            self.advance()  # the torque timeout may have expired
        now = time.monotonic()
        if now - self.last_wait_log < self.values['command_timeout']:
            return
        self.last_wait_log = now
        k = self.k
        missing = []
        if k not in self.targets:
            missing.append(f'YawTargets {k} from /gait')
        elif not self.targets[k].last and k + 1 not in self.targets:
            missing.append(f'YawTargets {k + 1} from /gait')
        if k not in self.masks:
            missing.append(f'GroundingMask {k} from /gait')
        if k not in self.torques:
            missing.append(f'PitchTorques {k} from /torque')
        self.get_logger().warning(
            f'step {k} waiting {now - self.wait_since:.1f} s for: {", ".join(missing)}')

    # --- free-run ---
    def _current_target(self) -> Target | None:
        """Free-run: the latest target at or before the sim time (the gait publishes lookahead
        steps ahead); the earliest one when all are ahead."""
        best = None
        for step, target in self.targets.items():
            if target.t <= self.t + 1e-12 and (best is None or step > best.step):
                best = target
        if best is None and self.targets:
            best = self.targets[min(self.targets)]
        return best or self.latest_target

    def on_free_run_tick(self) -> None:
        if self.y is None or self.latest_target is None or not self._subscribers_ready():
            return
        target = self._current_target()
        dt = self.values['control_period']
        age = self.t - target.t
        start = taylor(target.ref, age) if age > 0 else target.ref
        k = target.step
        self._set_contact(k, True)
        dy0, tau = self.physics.torques(self.y, start, self.contact)
        self.publish_state(tau)
        t0 = self.t
        self.y = self.physics.integrate(self.y, start, None, dt, self.contact,
                                        lambda s: self.publish_clock(t0 + s), dy0)
        self.t += dt
        self.k += 1
        for d in (self.targets, self.masks, self.torques):
            for old in [s for s in d if s < k - 50]:
                del d[old]

    # --- reset ---
    def on_reset(self, request, response):
        target = self.latest_target
        if self.y is None or target is None:
            response.success, response.message = False, 'no yaw targets received yet'
            return response
        n2 = self.n + 2
        phi, phi_dot = self.y[3:n2].copy(), self.y[n2 + 3:].copy()
        self.y = self.physics.initial_state(target.alpha, phi, phi_dot)
        response.success = True
        response.message = f'reset at t={self.t:.6f} s (step {self.k})'
        self.get_logger().info(response.message)
        return response


def main(args=None) -> int:
    return run_node(SimulatorNode, args)


if __name__ == '__main__':
    raise SystemExit(main())


__all__ = ['SimulatorNode', 'Physics', 'Target', 'ParameterError', 'main']

"""Energy monitor: joint energies (paper eqs 41-42), locomotion figures (eq 56) and the run bag.

Energy, per joint, from the samples of /sim/joint_states (one per control step, at its start
t_k; effort = [yaw torques tau, pitch torques tau_hat], velocity = [yaw rates, 0]):
  * yaw: trapezoid of yaw_power(tau, phi_dot) between consecutive samples,
  * pitch: rectangle, pitch_power(tau_hat of sample k) over [t_k, t_{k+1}] (the simulator holds
    tau_hat over the step).
CM displacement from /sim/cm_odom. One EnergyState goes out per joint-state sample.

Every topic of the run is recorded to ``bag_path`` (rosbag2, MCAP or sqlite3) from raw
(serialized) subscriptions, written as received, stamped with the wall receive time.

End of run: at sim time ``duration`` (or ``periods`` gait periods, omega read from YawTargets)
the monitor waits ``drain_time`` wall seconds for the messages still in flight, writes
``summary_path`` (default: summary.json beside the bag) as one JSON line, closes the bag and
exits 0. SIGINT/SIGTERM: the bag is closed with every message received before the signal and a
summary with "complete": false is written.
"""

from __future__ import annotations

import json
import math
import signal
import time
from pathlib import Path

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from snake_msgs.msg import EnergyState, GroundingMask, NormalForces, PitchTorques, YawTargets
from snake_sim.commands import Target
from snake_sim.message_fields import InvalidFieldError, float_array, stamp_seconds, to_float_seq
from snake_sim.node_runner import counted_publisher, run_node, topic_loggers
from snake_sim.parameters import Param, ParameterError, counts_param, declare_parameters
from snake_sim.qos import COMMAND_QOS
from snake_sim.robot import N_LINKS_RANGE
from visualization_msgs.msg import MarkerArray

from snake_gait_controller.energy import energy_efficiency, pitch_power, yaw_power
from snake_gait_controller.grounding import GAITS
from snake_gait_controller.recorder import STORAGES, BagRecorder

# recording: deeper than the publishers' queues, so a slow write loses nothing;
# commands and status are transient-local (COMMAND_QOS), as published
RELIABLE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=500,
                      reliability=ReliabilityPolicy.RELIABLE)
BEST_EFFORT = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=500,
                         reliability=ReliabilityPolicy.BEST_EFFORT)

# topic -> (python type, ROS type name, QoS): everything the run publishes
TOPICS = {
    '/clock': (ClockMsg, 'rosgraph_msgs/msg/Clock', BEST_EFFORT),
    '/gait/yaw_targets': (YawTargets, 'snake_msgs/msg/YawTargets', COMMAND_QOS),
    '/gait/grounding_mask': (GroundingMask, 'snake_msgs/msg/GroundingMask', COMMAND_QOS),
    '/torque/pitch_torques': (PitchTorques, 'snake_msgs/msg/PitchTorques', COMMAND_QOS),
    '/sim/joint_states': (JointState, 'sensor_msgs/msg/JointState', RELIABLE),
    '/sim/normal_forces': (NormalForces, 'snake_msgs/msg/NormalForces', RELIABLE),
    '/sim/base_odom': (Odometry, 'nav_msgs/msg/Odometry', RELIABLE),
    '/sim/cm_odom': (Odometry, 'nav_msgs/msg/Odometry', RELIABLE),
    '/sim/markers': (MarkerArray, 'visualization_msgs/msg/MarkerArray', RELIABLE),
    '/sim/status': (DiagnosticStatus, 'diagnostic_msgs/msg/DiagnosticStatus', COMMAND_QOS),
}
ENERGY_TOPIC, ENERGY_TYPE = '/energy/state', 'snake_msgs/msg/EnergyState'


def monitor_params() -> list[Param]:
    lo, hi = N_LINKS_RANGE
    return [
        Param('links', 16, 'number of links n', lo, hi, read_only=True),
        Param('bag_path', '', "bag directory to create (must not exist); '': no bag",
              read_only=True),
        Param('storage', 'mcap', 'bag storage plugin', choices=tuple(STORAGES),
              read_only=True),
        Param('duration', 0.0, 'run length in sim seconds (0: use periods)', 0.0, 1e6),
        Param('periods', 0.0, 'run length in gait periods 2 pi/omega (0: endless)', 0.0, 1e6),
        Param('summary_path', '', "summary JSON file; '': summary.json beside the bag",
              read_only=True),
        Param('drain_time', 0.3, 'wall seconds to collect in-flight messages at the end',
              0.0, 60.0),
        counts_param(),
    ]


class EnergyMonitorNode(Node):
    """Integrates the joint energies, publishes /energy/state, records the bag."""

    def __init__(self) -> None:
        super().__init__('energy_monitor')
        v = declare_parameters(self, monitor_params())
        self.values = v
        self.n = v['links']
        self.bag = None
        if v['bag_path']:
            try:
                self.bag = BagRecorder(v['bag_path'], v['storage'])
            except (FileExistsError, FileNotFoundError, ValueError) as exc:
                raise ParameterError(f"parameter 'bag_path': {exc}") from None
        if v['summary_path']:
            self.summary_path = Path(v['summary_path'])
        elif v['bag_path']:
            self.summary_path = Path(v['bag_path']).resolve().parent / 'summary.json'
        else:
            self.summary_path = None
        self.events_executor_safe = True  # one wall (steady) timer, no sim-time timer
        self.publish_counts: dict[str, int] = {}
        self.pub = counted_publisher(self, EnergyState, ENERGY_TOPIC, RELIABLE)
        handlers = {'/sim/joint_states': self.on_joint_states, '/sim/cm_odom': self.on_cm,
                    '/gait/yaw_targets': self.on_targets,
                    '/sim/normal_forces': self.on_normal_forces}
        for topic, (cls, type_name, qos) in TOPICS.items():
            handler = handlers.get(topic)
            self.create_subscription(cls, topic, self._recorder(topic, type_name, handler),
                                     qos, raw=True)
        k = self.n - 1
        self.e_yaw, self.e_pitch = np.zeros(k), np.zeros(k)
        self.prev = None  # (t, yaw power, pitch power) of the last sample
        self.samples = 0
        self.cm: dict[int, tuple[float, float]] = {}
        self.cm_start = None
        self.cm_latest = None
        self.info: dict = {}
        self.fallback_steps = 0
        self.t_last = None
        self.t_end_reached = None  # stamp (ns) of the sample at t_end
        self.finishing = False
        self.stop_requested = False
        self.exit_code = 0
        self.wall_first = self.wall_last = None
        self.msg = EnergyState()
        self.t_end = v['duration'] if v['duration'] > 0 else None
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._on_signal)
        self.get_logger().info(
            f"energy monitor: bag={v['bag_path'] or '-'} ({v['storage']}), "
            f"duration={v['duration']} periods={v['periods']}")

    # --- recording ---
    def _recorder(self, topic: str, type_name: str, handler):
        bag = self.bag

        def callback(data: bytes) -> None:
            if bag is not None:
                bag.write(topic, type_name, data, time.time_ns())
            if handler is not None:
                handler(data)
        return callback

    def _drop(self, topic: str, exc: Exception) -> None:
        if not hasattr(self, '_drop_logs'):  # one throttled logger per topic
            self._drop_logs = topic_loggers(self, TOPICS)
        self._drop_logs[topic].warning(f'dropped {topic}: {exc}', throttle_duration_sec=2.0)

    # --- inputs ---
    def on_targets(self, data: bytes) -> None:
        msg = deserialize_message(data, YawTargets)
        labels = {'gait': msg.gait, 'alpha': msg.alpha, 'omega': msg.omega,
                  'T': msg.t_shape, 'k_phi': msg.k_phi}
        if 'gait' in self.info:  # a run-time change: listed in the summary as 'changes'
            last = self.info['changes'][-1] if 'changes' in self.info else self.info
            if msg.step > last.get('step', 0) and any(last[k] != v for k, v in labels.items()):
                try:  # only valid targets count (checked here only: changes are rare)
                    Target(msg, self.n, GAITS)
                except InvalidFieldError:
                    return
                self.info.setdefault('changes', []).append({'step': int(msg.step), **labels})
            return
        if msg.step != 0 or not math.isfinite(msg.omega) or msg.omega <= 0:
            return
        self.info.update(labels)
        if self.t_end is None and self.values['periods'] > 0:
            self.t_end = self.values['periods'] * 2.0 * math.pi / msg.omega
        self._check_end()

    def on_normal_forces(self, data: bytes) -> None:
        msg = deserialize_message(data, NormalForces)
        fallback, c_xo, c_yo = msg.fallback, msg.c_xo, msg.c_yo
        self.info.setdefault('c_xo', c_xo)
        self.info.setdefault('c_yo', c_yo)
        self.fallback_steps += bool(fallback)

    def on_cm(self, data: bytes) -> None:
        msg = deserialize_message(data, Odometry)
        p, st = msg.pose.pose.position, msg.header.stamp
        ns, x, y = st.sec * 1_000_000_000 + st.nanosec, p.x, p.y
        if not (math.isfinite(x) and math.isfinite(y)):
            self._drop('/sim/cm_odom', InvalidFieldError('pose.position', 'non-finite'))
            return
        self.cm_latest = (x, y)
        if self.cm_start is None:
            self.cm_start = self.cm_latest
        self.cm[ns] = self.cm_latest
        self._check_end()

    def on_joint_states(self, data: bytes) -> None:
        if self.t_end_reached is not None:
            return
        msg = deserialize_message(data, JointState)
        k = self.n - 1
        try:
            effort = float_array(msg.effort, 2 * k, 'effort')
            velocity = float_array(msg.velocity, 2 * k, 'velocity')
        except InvalidFieldError as exc:
            self._drop('/sim/joint_states', exc)
            return
        t = stamp_seconds(msg.header.stamp)
        if self.prev is not None and not t > self.prev[0]:
            self._drop('/sim/joint_states', InvalidFieldError('header.stamp', 'not increasing'))
            return
        p_yaw = yaw_power(effort[:k], velocity[:k])
        p_pitch = pitch_power(effort[k:])
        if self.prev is not None:
            t0, y0, pp0 = self.prev
            h = t - t0
            self.e_yaw += 0.5 * (y0 + p_yaw) * h  # trapezoid
            self.e_pitch += pp0 * h  # rectangle: tau_hat held over the step
        else:
            self.wall_first = time.monotonic()
        self.prev = (t, p_yaw, p_pitch)
        self.samples += 1
        self.t_last = t
        self.wall_last = time.monotonic()
        self._publish_energy(msg.header.stamp, t)
        if self.t_end is not None and t >= self.t_end - 1e-9:
            self.t_end_reached = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            self._check_end()

    # --- outputs ---
    def _figures(self, cm_end) -> dict:
        E_yaw, E_pitch = float(self.e_yaw.sum()), float(self.e_pitch.sum())
        E_total = E_yaw + E_pitch
        t = self.t_last or 0.0
        d = (np.subtract(cm_end, self.cm_start) if cm_end is not None and self.cm_start
             is not None else np.zeros(2))
        dist = float(np.hypot(*d))
        return {'E_yaw': E_yaw, 'E_pitch': E_pitch, 'E_total': E_total, 'distance': dist,
                'displacement': [float(d[0]), float(d[1])],
                'speed': dist / t if t > 0 else float('nan'),
                'efficiency': energy_efficiency(dist, E_total)}

    def _publish_energy(self, stamp, t: float) -> None:
        f = self._figures(self.cm_latest)
        m = self.msg
        m.header.stamp = stamp
        m.step = max(self.samples - 1, 0)
        m.e_yaw, m.e_pitch = to_float_seq(self.e_yaw), to_float_seq(self.e_pitch)
        m.e_yaw_total, m.e_pitch_total, m.e_total = f['E_yaw'], f['E_pitch'], f['E_total']
        m.cm_displacement.x, m.cm_displacement.y = f['displacement']
        m.distance, m.speed, m.efficiency = f['distance'], f['speed'], f['efficiency']
        data = serialize_message(m)  # once: published as is and written to the bag
        self.pub.publish(data)
        if self.bag is not None:
            self.bag.write(ENERGY_TOPIC, ENERGY_TYPE, data, time.time_ns())

    def _check_end(self) -> None:
        if self.finishing or self.t_end_reached is None or self.t_end_reached not in self.cm:
            return
        self.finishing = True
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._drain = self.create_timer(max(self.values['drain_time'], 1e-3), self._finish,
                                        clock=wall)

    def _finish(self) -> None:
        self._drain.cancel()
        self.write_summary(complete=True)
        self.close()
        self.get_logger().info(f'run complete at t={self.t_last:.6f} s: {self.summary_path}')
        self.stop_requested = True

    def summary(self, complete: bool) -> dict:
        cm_end = self.cm.get(self.t_end_reached, self.cm_latest) if complete else self.cm_latest
        f = self._figures(cm_end)
        counts = dict(self.bag.counts) if self.bag is not None else {}
        return {
            **self.info, 'links': self.n, 'complete': complete,
            't_end': self.t_last, 'speed': f['speed'], 'efficiency': f['efficiency'],
            'E_total': f['E_total'], 'E_yaw': f['E_yaw'], 'E_pitch': f['E_pitch'],
            'E_pitch_ratio': f['E_pitch'] / f['E_total'] if f['E_total'] > 0 else float('nan'),
            'distance': f['distance'],
            'cm_start': list(self.cm_start) if self.cm_start else None,
            'cm_end': list(cm_end) if cm_end else None,
            'steps': max(self.samples - 1, 0), 'fallback_steps': self.fallback_steps,
            'e_yaw': self.e_yaw.tolist(), 'e_pitch': self.e_pitch.tolist(),
            'wall_time_steps': (self.wall_last - self.wall_first
                                if self.wall_first is not None else None),
            'bag': self.values['bag_path'] or None, 'storage': self.values['storage'],
            'counts': counts,
        }

    def write_summary(self, complete: bool) -> None:
        if self.summary_path is None:
            return
        text = json.dumps(self.summary(complete))
        tmp = self.summary_path.with_suffix('.json.tmp')
        tmp.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(text + '\n')
        tmp.replace(self.summary_path)

    def _on_signal(self, signum, frame) -> None:
        # only flags here: the bag is closed by close() outside the write in progress
        self.get_logger().info(f'signal {signum}: closing the bag')
        self.interrupted = True
        self.stop_requested = True

    def close(self) -> None:
        """Close the bag (idempotent); after a signal also write the partial summary."""
        if self.bag is not None and not self.bag.closed:
            if getattr(self, 'interrupted', False) and not self.finishing:
                self.write_summary(complete=False)
            self.bag.close()


def main(args=None) -> int:
    return run_node(EnergyMonitorNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

"""Energy monitor: feeds a run_monitor.RunMonitor (eqs 41-42, 56), publishes /energy/state per
joint state and records every topic, raw, with the run settings to ``bag_path``. At the end of
the run (``duration`` or ``periods``) it waits ``drain_time`` wall seconds, writes the summary
(default summary.json beside the bag), closes the bag and exits 0. SIGINT/SIGTERM close the bag
with "complete": false."""

from __future__ import annotations

import signal
import time
from pathlib import Path

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from snake_bags.recorder import BagRecorder
from snake_msgs.msg import EnergyState
from snake_ros_common.discovery import PublisherWatch
from snake_ros_common.message_fields import float_array
from snake_ros_common.node_runner import counted_publisher, run_node, topic_loggers
from snake_ros_common.parameters import ParameterError, declare_parameters
from snake_ros_common.topics import CM_ODOM, JOINT_STATES, NORMAL_FORCES, YAW_TARGETS
from snake_ros_common.topics import TOPICS as TABLE

from snake_gait_controller import monitor_interface as mi
from snake_gait_controller.run_monitor import RunMonitor, write_json


class EnergyMonitorNode(Node):
    """Feeds a RunMonitor, publishes /energy/state, records the bag."""
    def __init__(self) -> None:
        super().__init__('energy_monitor')
        v = self.values = declare_parameters(self, mi.monitor_params())
        self.run = RunMonitor(v['links'], v['energy_reading'], v['duration'], v['periods'],
                              v['control_period'], v['mode'])
        try:
            self.bag = (BagRecorder(v['bag_path'], v['storage'], namespace=self.get_namespace())
                        if v['bag_path'] else None)
        except (FileExistsError, FileNotFoundError, ValueError) as exc:
            raise ParameterError(f"parameter 'bag_path': {exc}") from None
        path = v['summary_path'] or (v['bag_path'] and
                                     str(Path(v['bag_path']).resolve().parent / 'summary.json'))
        self.summary_path = Path(path) if path else None
        self.wall, self.msg, self.logs = [None, None], EnergyState(), topic_loggers(self, mi.TOPICS)
        self.write_summary(complete=False)  # a run cut short, however, never reads as complete
        self.events_executor_safe = True  # one wall (steady) timer, no sim-time timer
        self.pub = counted_publisher(self, EnergyState, mi.ENERGY_TOPIC, mi.RELIABLE)
        handlers = {JOINT_STATES: self.on_joint_states, CM_ODOM: self.on_cm,
                    YAW_TARGETS: self.on_targets, NORMAL_FORCES: self.on_forces}
        subs = {topic: self.create_subscription(cls, topic, self._recorder(
            topic, name, handlers.get(topic)), qos, raw=True)
            for topic, (cls, name, qos) in mi.TOPICS.items()}
        self.watch = PublisherWatch(self, TABLE, lambda why: self.run.fault(why) and
                                    self.get_logger().error(why), subs)
        self.finishing = self.stop_requested = self.interrupted = False
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._on_signal)

    def _recorder(self, topic: str, type_name: str, handler):
        resolved = self.resolve_topic_name(topic)  # the bag keeps fully qualified names

        def callback(data: bytes) -> None:
            if self.bag is not None:
                self.bag.write(resolved, type_name, data, time.time_ns())
            try:
                msg = deserialize_message(data, mi.COMMANDS[topic]) if topic in mi.COMMANDS \
                    else None  # decoded once, for the ledger and the run
                if msg is not None and (why := mi.command_step(self.run, topic, data, msg)):
                    self.logs[topic].error(why, throttle_duration_sec=2.0)
                elif handler is not None:  # a conflicting command is never acted on
                    handler(data) if msg is None else handler(data, msg)
            except (ValueError, RuntimeError, TypeError) as exc:  # bad field, stamp, bytes
                self.logs[topic].warning(f'dropped {resolved}: {exc}', throttle_duration_sec=2.0)
        return callback

    def on_targets(self, data: bytes, msg=None) -> None:
        mi.feed(self.run, YAW_TARGETS, data, msg)
        self._check_end()

    def on_forces(self, data: bytes) -> None:
        mi.feed(self.run, NORMAL_FORCES, data)

    def on_cm(self, data: bytes) -> None:
        mi.feed(self.run, CM_ODOM, data)
        self._check_end()

    def on_joint_states(self, data: bytes) -> None:
        m = deserialize_message(data, JointState)
        k, st = self.run.links - 1, m.header.stamp
        effort = float_array(m.effort, 2 * k, 'effort')
        velocity = float_array(m.velocity, 2 * k, 'velocity')
        if not self.run.on_joint_state(st.sec * 1_000_000_000 + st.nanosec, effort[:k],
                                       velocity[:k], effort[k:], velocity[k:]):
            return
        self.wall = [self.wall[0] or time.monotonic(), time.monotonic()]
        raw = serialize_message(mi.fill_energy_state(self.msg, self.run, st))  # once: pub + bag
        self.pub.publish(raw)
        if self.bag is not None:
            self.bag.write(self.pub.topic_name, mi.ENERGY_TYPE, raw, time.time_ns())
        self._check_end()

    def _check_end(self) -> None:
        if not (self.finishing or self.interrupted) and self.run.ended:
            self.finishing = True
            self._drain = self.create_timer(max(self.values['drain_time'], 1e-3), self._finish,
                                            clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _finish(self) -> None:
        self._drain.cancel()
        self.watch.finish()
        self.write_summary(complete=True)
        self.close()
        self.get_logger().info(f'run complete at t={self.run.energy.t:.6f} s')
        self.stop_requested = True

    def write_summary(self, complete: bool) -> None:
        """Run settings into the bag, and the summary file."""
        if self.bag is not None and not self.bag.closed:
            params = {k: self.values[k] for k in ('duration', 'periods', 'storage',
                                                  'dds_guard')}
            self.bag.set_settings(time.time_ns(), **self.run.settings(complete, **params))
        if self.summary_path is not None:
            w = self.wall
            write_json(self.summary_path, self.run.summary(
                complete, wall_time_steps=w[1] - w[0] if w[0] is not None else None,
                bag=self.values['bag_path'] or None, storage=self.values['storage'],
                counts=dict(self.bag.counts) if self.bag is not None else {}))

    def _on_signal(self, signum, frame) -> None:  # flags only: close() closes the bag
        self.interrupted = self.stop_requested = True
        self.drain_on_stop = self.values['drain_time']  # run_node's drain: drain_time as set now

    def close(self) -> None:
        """Close the bag (idempotent); after a signal also write the partial summary."""
        if self.bag is not None and not self.bag.closed:
            if self.interrupted and not self.finishing:
                self.write_summary(complete=False)
            self.bag.close()


def main(args=None) -> int:
    return run_node(EnergyMonitorNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

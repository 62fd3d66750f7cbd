"""Torque node: the pitch torques that hold each commanded shape up (paper eqs 33-40).

For every control step k it takes YawTargets k, solves the minimum-norm vertical equilibrium
of the shape held over the step (YawTargets.phi_hold) with the step's mask (YawTargets.grounded;
one EquilibriumSolver, kept warm), and publishes PitchTorques k: STATUS_SOLVED with every
array, or STATUS_INFEASIBLE with empty arrays and the reason.

Every field of the input is validated (snake_ros_common.commands); a malformed message is dropped
with a throttled warning. A second, different command for a step is refused (the first is
kept): logged as an error, and the node's exit code is then 3.
"""

from __future__ import annotations

import time

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from snake_model.gait.grounding import GAITS
from snake_model.physics.robot import Robot
from snake_model.physics.statics import EquilibriumSolver
from snake_msgs.msg import PitchTorques, YawTargets
from snake_ros_common.commands import StepCommands, Target
from snake_ros_common.discovery import PublisherWatch, missing_subscribers, node_names
from snake_ros_common.message_fields import InvalidFieldError, set_stamp, to_bool_list, to_float_seq
from snake_ros_common.node_runner import counted_publisher, run_node
from snake_ros_common.parameters import Param, counts_param, declare_parameters, robot_params
from snake_ros_common.qos import COMMAND_QOS
from snake_ros_common.run_checks import CONFLICT_EXIT
from snake_ros_common.topics import PITCH_TORQUES, YAW_TARGETS

KEEP = 500  # unpaired steps kept at most


class TorqueNode(Node):
    """PitchTorques for the YawTargets of each step (its shape and its mask)."""

    def __init__(self) -> None:
        super().__init__('torque')
        v = self.values = declare_parameters(self, [*robot_params('torque'), counts_param(), Param(
            'wait_for', '', 'comma-separated nodes that must subscribe to (and match) '
            '/torque/pitch_torques before any goes out (then all waiting ones go out)')])
        self.robot = r = Robot(n=v['links'], m=v['mass'], l=v['half_length'])
        self.solver = EquilibriumSolver(r.n, r.m, r.l, r.g)
        self.events_executor_safe = True  # no timers
        self.pub = counted_publisher(self, PitchTorques, PITCH_TORQUES, COMMAND_QOS)
        subs = {YAW_TARGETS: self.create_subscription(YawTargets, YAW_TARGETS, self.on_targets,
                                                      COMMAND_QOS)}
        self.watch = PublisherWatch(self, subs, self._fault, subs)
        self.targets = StepCommands(YAW_TARGETS)
        self.solved_steps: set[int] = set()
        self.exit_code, self.ready = 0, not node_names(v['wait_for'])
        if not self.ready:
            self._discovery = self.create_timer(0.02, self.try_start, clock=Clock(
                clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f'torque solver n={r.n} m={r.m} l={r.l}')

    def try_start(self) -> None:
        # read here, so a run-time change counts until the gate opens (as in the gait node)
        if missing_subscribers(self, {PITCH_TORQUES: self.pub},
                               node_names(self.values['wait_for'])):
            return
        self._discovery.cancel()
        self.ready = True
        for step in sorted(self.targets.by_step):
            self._pair(step)

    def _fault(self, why: str) -> None:
        self.exit_code = CONFLICT_EXIT
        self.get_logger().error(why, throttle_duration_sec=2.0)

    def _store(self, store: StepCommands, command) -> bool:
        why = store.add(command)
        if why is not None:
            self._fault(why)
        return why is None

    def on_targets(self, msg: YawTargets) -> None:
        try:
            target = Target(msg, self.robot.n, GAITS)
        except InvalidFieldError as exc:
            self.get_logger().warning(f'dropped /gait/yaw_targets: {exc}',
                                      throttle_duration_sec=2.0)
            return
        if self._store(self.targets, target):
            self._pair(target.step)

    def _pair(self, step: int) -> None:
        target = self.targets.get(step)
        if not self.ready or target is None or step in self.solved_steps:
            return
        self.solved_steps.add(step)
        if step % 100 == 0:  # kept KEEP steps at least: later conflicts are spotted
            self.targets.prune_below(step - KEEP)
            self.solved_steps = {s for s in self.solved_steps if s >= step - KEEP}
        t0 = time.perf_counter()
        eq = self.solver.solve(target.phi_hold, target.grounded, target.ref[1]) \
            if target.grounded.any() else None  # no link grounded: no equilibrium (infeasible)
        out = PitchTorques(step=step)
        set_stamp(out.header.stamp, target.t)
        out.phi, out.grounded = to_float_seq(target.phi_hold), to_bool_list(target.grounded)
        if eq is not None and eq.solved:
            out.status = PitchTorques.STATUS_SOLVED
            out.tau_hat, out.n_roll = to_float_seq(eq.tau_hat), to_float_seq(eq.n_roll)
            out.f, out.p = to_float_seq(eq.f), to_float_seq(eq.p)
        else:
            out.status, out.reason = PitchTorques.STATUS_INFEASIBLE, (
                eq.reason if eq is not None else 'no link grounded') or 'infeasible'
            self.get_logger().warning(f'step {step}: infeasible: {out.reason}',
                                      throttle_duration_sec=2.0)
        out.solve_time = time.perf_counter() - t0
        self.pub.publish(out)


def main(args=None) -> int:
    return run_node(TorqueNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

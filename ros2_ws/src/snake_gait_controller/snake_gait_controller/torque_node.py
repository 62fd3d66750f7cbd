"""Torque node: the pitch torques that hold each commanded shape up (paper eqs 33-40).

For every control step k it pairs YawTargets k and GroundingMask k, solves the minimum-norm
vertical equilibrium of the shape held over the step (YawTargets.phi_hold) with that mask
(one EquilibriumSolver, kept warm), and publishes PitchTorques k: STATUS_SOLVED with every
array, or STATUS_INFEASIBLE with empty arrays and the reason.
"""

from __future__ import annotations

import time

from rclpy.node import Node
from snake_msgs.msg import GroundingMask, PitchTorques, YawTargets
from snake_sim.message_fields import (
    InvalidFieldError,
    bool_array,
    float_array,
    to_bool_list,
    to_float_seq,
)
from snake_sim.node_runner import counted_publisher, run_node
from snake_sim.parameters import Param, counts_param, declare_parameters, robot_params
from snake_sim.qos import COMMAND_QOS
from snake_sim.robot import Robot
from snake_sim.statics import EquilibriumSolver

KEEP = 500  # unpaired steps kept at most


def torque_params() -> list[Param]:
    return [
        *robot_params(),
        counts_param(),
    ]


class TorqueNode(Node):
    """PitchTorques for each (YawTargets, GroundingMask) pair of a step."""

    def __init__(self) -> None:
        super().__init__('torque')
        v = declare_parameters(self, torque_params())
        self.robot = Robot(n=v['links'], m=v['mass'], l=v['half_length'])
        r = self.robot
        self.solver = EquilibriumSolver(r.n, r.m, r.l, r.g)
        self.events_executor_safe = True  # no timers
        self.publish_counts: dict[str, int] = {}
        self.pub = counted_publisher(self, PitchTorques, '/torque/pitch_torques', COMMAND_QOS)
        self.create_subscription(YawTargets, '/gait/yaw_targets', self.on_targets, COMMAND_QOS)
        self.create_subscription(GroundingMask, '/gait/grounding_mask', self.on_mask,
                                 COMMAND_QOS)
        self.targets: dict[int, tuple] = {}
        self.masks: dict[int, object] = {}
        self.solved = self.infeasible = 0
        self.get_logger().info(f'torque solver n={r.n} m={r.m} l={r.l}')

    def on_targets(self, msg: YawTargets) -> None:
        k = self.robot.n - 1
        try:
            phi_hold = float_array(msg.phi_hold, k, 'phi_hold')
            phi_dot = float_array(msg.phi_dot, k, 'phi_dot')
        except InvalidFieldError as exc:
            self.get_logger().warning(f'dropped /gait/yaw_targets: {exc}',
                                      throttle_duration_sec=2.0)
            return
        self.targets[int(msg.step)] = (msg.header.stamp, phi_hold, phi_dot)
        self._pair(int(msg.step))

    def on_mask(self, msg: GroundingMask) -> None:
        try:
            self.masks[int(msg.step)] = bool_array(msg.grounded, self.robot.n, 'grounded')
        except InvalidFieldError as exc:
            self.get_logger().warning(f'dropped /gait/grounding_mask: {exc}',
                                      throttle_duration_sec=2.0)
            return
        self._pair(int(msg.step))

    def _pair(self, step: int) -> None:
        if step not in self.targets or step not in self.masks:
            if len(self.targets) > KEEP or len(self.masks) > KEEP:
                for d in (self.targets, self.masks):
                    for old in sorted(d)[:-KEEP]:
                        del d[old]
            return
        stamp, phi, phi_dot = self.targets.pop(step)
        grounded = self.masks.pop(step)
        t0 = time.perf_counter()
        eq = self.solver.solve(phi, grounded, phi_dot)
        out = PitchTorques(step=step)
        out.header.stamp = stamp
        out.phi, out.grounded = to_float_seq(phi), to_bool_list(grounded)
        if eq.solved:
            out.status = PitchTorques.STATUS_SOLVED
            out.tau_hat, out.n_roll = to_float_seq(eq.tau_hat), to_float_seq(eq.n_roll)
            out.f, out.p = to_float_seq(eq.f), to_float_seq(eq.p)
            self.solved += 1
        else:
            out.status, out.reason = PitchTorques.STATUS_INFEASIBLE, eq.reason or 'infeasible'
            self.infeasible += 1
            self.get_logger().warning(f'step {step}: infeasible: {out.reason}',
                                      throttle_duration_sec=2.0)
        out.solve_time = time.perf_counter() - t0
        self.pub.publish(out)


def main(args=None) -> int:
    return run_node(TorqueNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

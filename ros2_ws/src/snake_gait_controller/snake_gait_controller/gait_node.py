"""Gait node: serpenoid yaw targets with the step's grounding mask, one message per control step.

Topics (out): /gait/yaw_targets (snake_msgs/YawTargets, its ``grounded`` the mask of the step).
In (lockstep): /clock, the simulator's progress: it goes out at t_k as the simulator takes up
step k (and at its RK4 sub-steps), so floor(t / control_period) is the step it got to.

The targets of each step come from gait_generator.GaitGenerator (steps, the last one shortened
to end on ``duration``; run-time changes take effect on the next unpublished step: alpha and T
blended, the grounding rule -- gait, k_phi, lift_phase, lift_windows -- from that step whole).

Lockstep: once the simulator, torque and energy-monitor nodes subscribe (``wait_for``), steps
0..lookahead go out at once, then step k+lookahead+1 when /clock reports step k
(with ``publish_batch`` B > 1: the steps due go out together once B of them are due, B <=
lookahead, so the simulator never waits for them).
Free-run: steps 0..lookahead go out once the subscribers are there, then a sim-time timer
publishes lookahead steps ahead of the current time.
"""

from __future__ import annotations

import math

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from snake_model.gait.gait_generator import GaitGenerator, StepTarget
from snake_msgs.msg import YawTargets
from snake_ros_common.discovery import PublisherWatch, missing_subscribers, node_names
from snake_ros_common.message_fields import set_stamp, to_bool_list, to_float_seq
from snake_ros_common.node_runner import counted_publisher, run_node
from snake_ros_common.parameters import declare_parameters
from snake_ros_common.qos import COMMAND_QOS, PROGRESS_QOS
from snake_ros_common.run_checks import CONFLICT_EXIT
from snake_ros_common.topics import CLOCK, YAW_TARGETS

from snake_gait_controller.gait_params import check_gait_values, gait_params

CATCH_UP = 500  # steps past the published ones one clock may ask for (simulator max_ahead 1000)


class GaitNode(Node):
    """Publishes the YawTargets (targets and mask) of each control step."""

    def __init__(self) -> None:
        super().__init__('gait')
        self.values = declare_parameters(self, gait_params(), check_gait_values)
        v = self.values
        self.gen = GaitGenerator.from_params(v)
        # lockstep: a wall timer only, the EventsExecutor is safe; free-run: a sim-time timer,
        # which the EventsExecutor was seen to fire at the wrong rate
        self.events_executor_safe = v['mode'] == 'lockstep'
        self.publish_counts: dict[str, int] = {}
        self.yaw_pub = counted_publisher(self, YawTargets, YAW_TARGETS, COMMAND_QOS)
        self.started = False
        self.progress = -1  # latest step the simulator reported
        self._yaw_msg = YawTargets()
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._discovery = self.create_timer(0.02, self.try_start, clock=wall)
        self._waited = 0
        self.exit_code = 0
        if v['mode'] == 'lockstep':
            sub = self.create_subscription(ClockMsg, CLOCK, self.on_progress, PROGRESS_QOS)
            self.watch = PublisherWatch(self, [CLOCK], self._foreign, {CLOCK: sub})
        else:
            # sim time stands still until the simulator steps, and it steps once it has
            # targets: steps 0..lookahead go out from try_start (wall timer), then this timer
            # keeps lookahead steps ahead of the sim time
            self.create_timer(v['control_period'], self.on_free_run_tick)
        self.add_post_set_parameters_callback(self.on_params_set)
        self.get_logger().info(
            f"gait {v['gait']} alpha={v['alpha']} omega={v['omega']} T={v['T']} "
            f"k_phi={self.gen.k_phi} lift_phase={v['lift_phase']} "
            f"lift_windows={v['lift_windows']} links={v['links']} dt={v['control_period']} "
            f"mode={v['mode']}")

    def _foreign(self, why: str) -> None:
        self.exit_code = CONFLICT_EXIT
        self.get_logger().error(why)

    # --- run-time parameter changes take effect on the next unpublished step ---
    def on_params_set(self, params) -> None:
        self.gen.update(self.values)
        names = ', '.join(f'{p.name}={p.value}' for p in params)
        self.get_logger().info(f'from step {self.gen.next_step} on: {names}')

    def try_start(self) -> None:
        names = node_names(self.values['wait_for'])
        missing = missing_subscribers(self, {YAW_TARGETS: self.yaw_pub}, names)
        if missing:
            self._waited += 1
            if self._waited % 100 == 0:
                self.get_logger().warning(f"waiting for subscribers: {', '.join(missing)}")
            return
        self._discovery.cancel()
        self.started = True
        self.publish_until(self.values['lookahead'])

    def on_progress(self, msg: ClockMsg) -> None:
        if not self.started:
            return
        v, gen = self.values, self.gen
        t = msg.clock.sec + 1e-9 * msg.clock.nanosec  # rounded to 1 ns: floor with a margin
        step = math.floor(t / v['control_period'] + 1e-6)
        if gen.n_steps is not None:
            step = min(step, gen.n_steps)  # the closing target's time ends the last step
        if step >= gen.next_step:  # past what went out: another publisher's targets were
            # taken, or a foreign /clock (both faults the nodes report). Catch up, by at most
            # CATCH_UP steps, from the latest clock (not the largest): a foreign clock far
            # ahead is one bounded burst inside the simulator's max_ahead window
            self.get_logger().warning(f'/clock: t = {t:.9f} s is step {step}, past the '
                                      f'published steps (0..{gen.next_step - 1})',
                                      throttle_duration_sec=2.0)
        self.progress = min(step, gen.next_step + CATCH_UP)
        k_max = self.progress + v['lookahead'] + 1
        due = k_max - gen.next_step + 1
        batch = max(1, min(v['publish_batch'], v['lookahead']))
        if gen.n_steps is not None:
            batch = min(batch, gen.n_steps + 1 - gen.next_step)  # the run's last steps
        if due >= batch:
            self.publish_until(k_max)

    def on_free_run_tick(self) -> None:
        if not self.started:
            return
        now = self.get_clock().now().nanoseconds * 1e-9
        k_now = int(math.floor(now / self.values['control_period'] + 1e-9))
        self.publish_until(k_now + self.values['lookahead'])

    def publish_until(self, k_max: int) -> None:
        while self.gen.next_step <= k_max and not self.gen.finished():
            self.publish(self.gen.next())

    def publish(self, s: StepTarget) -> None:
        y = self._yaw_msg
        set_stamp(y.header.stamp, s.t)
        y.step, y.gait, y.alpha, y.omega, y.t_shape = s.step, s.gait, s.alpha, s.omega, s.T
        y.k_phi, y.phase, y.time, y.dt, y.last = s.k_phi, s.psi, s.t, s.dt, s.last
        y.lift_phase, y.lift_windows = s.lift_phase, s.lift_windows
        y.phi, y.phi_dot = to_float_seq(s.phi), to_float_seq(s.phi_dot)
        y.phi_ddot, y.phi_hold = to_float_seq(s.phi_ddot), to_float_seq(s.phi_hold)
        y.grounded = to_bool_list(s.grounded)
        self.yaw_pub.publish(y)


def main(args=None) -> int:
    return run_node(GaitNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

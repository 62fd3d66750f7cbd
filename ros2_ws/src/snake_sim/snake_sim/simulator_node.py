"""Simulator node: integrates the snake over each control step and owns the time (/clock);
``engine``: the planar model or snake_mujoco's 3D one (engines.py), picked once at start-up.

In: /gait/yaw_targets, /torque/pitch_torques (validated field by field on arrival, commands.py;
one source per step: a second, different command for a step is refused, reported on
/sim/status as ERROR and makes the exit code 3). Out: /clock and the state topics
(state_messages.py). The stepping, lockstep (default) or free-run, is stepping.Stepper.
Service /sim/reset (std_srvs/Trigger): the robot back to its initial pose; time keeps going.
"""

from __future__ import annotations

import time

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from snake_model.physics.environments import ENVIRONMENTS
from snake_model.physics.robot import Robot
from snake_msgs.msg import PitchTorques, YawTargets
from snake_ros_common.commands import Target, Torques
from snake_ros_common.discovery import PublisherWatch, missing_subscribers, node_names
from snake_ros_common.node_runner import run_node, topic_loggers
from snake_ros_common.parameters import declare_parameters
from snake_ros_common.qos import COMMAND_QOS
from snake_ros_common.topics import PITCH_TORQUES, RESET, TOPICS, YAW_TARGETS
from std_srvs.srv import Trigger

from snake_sim.engines import physics_of
from snake_sim.simulator_params import simulator_params
from snake_sim.state_messages import StatePublisher
from snake_sim.stepping import Stepper


class SimulatorNode(Node):
    """Planar snake simulator paced by the gait and torque nodes (lockstep) or a wall timer."""

    def __init__(self) -> None:
        super().__init__('simulator')
        self.values = v = declare_parameters(self, simulator_params())
        self.robot = Robot(n=v['links'], m=v['mass'], l=v['half_length'])
        self.physics = physics_of(v, self.robot)
        self._apply_env()
        self.events_executor_safe = True  # wall timers only
        self.out = StatePublisher(self, self.physics)
        self.sim = Stepper(self.physics, v, self.out, self.get_logger(), topic_loggers(
            self, (YAW_TARGETS, PITCH_TORQUES)),
            lambda: self.count_publishers(PITCH_TORQUES) > 0)
        subs = {YAW_TARGETS: self.create_subscription(YawTargets, YAW_TARGETS, self.on_targets,
                                                      COMMAND_QOS),
                PITCH_TORQUES: self.create_subscription(PitchTorques, PITCH_TORQUES,
                                                        self.on_torques, COMMAND_QOS)}
        # every topic of the run: a foreign publisher anywhere is an ERROR on /sim/status
        self.watch = PublisherWatch(self, TOPICS, self.sim.foreign, subs)
        self.create_service(Trigger, RESET, self.on_reset)
        self.state_matched, self.started = False, time.monotonic()
        wall, self._tick = Clock(clock_type=ClockType.STEADY_TIME), None
        if v['mode'] == 'lockstep':
            self._watchdog = self.create_timer(0.02, self.on_watchdog, clock=wall)
        else:
            self._tick = self.create_timer(self._tick_period(), self.on_tick, clock=wall)
        self.add_post_set_parameters_callback(self._on_params_set)
        self.sim.status('ok', 'waiting for the first yaw targets')
        self.get_logger().info(
            f"simulator n={self.robot.n} engine={v['engine']} friction={v['friction']} "
            f"c_xo={self.physics.c_xo} c_yo={self.physics.c_yo} "
            f"mode={v['mode']} k_p={v['k_p']} k_d={v['k_d']} h={v['integration_step']}")

    @property
    def exit_code(self) -> int:
        return self.sim.exit_code

    def _apply_env(self) -> None:
        v, p = self.values, self.physics
        p.c_xo, p.c_yo = ENVIRONMENTS[v['env']] if v['env'] else (v['c_xo'], v['c_yo'])
        p.k_p, p.k_d, p.h_max = v['k_p'], v['k_d'], v['integration_step']

    def _tick_period(self) -> float:
        """Free-run: wall seconds per control step."""
        return self.values['control_period'] / self.values['real_time_factor']

    def _on_params_set(self, params) -> None:
        """A run-time change into the copies: physics, the stepper's max_ahead, the tick."""
        self._apply_env()
        self.sim.cmd.max_ahead = self.values['max_ahead']
        if self._tick is not None:
            self._tick.timer_period_ns = int(self._tick_period() * 1e9)  # as create_timer

    def _ready(self) -> bool:
        """True once every node of ``wait_for`` subscribes to (and matched) every state topic."""
        if not self.state_matched:
            missing = missing_subscribers(self, self.out.pubs,
                                          node_names(self.values['wait_for']))
            if missing and time.monotonic() - self.started > 1.0:
                self.get_logger().warning(f"waiting for subscribers: {', '.join(missing)}",
                                          throttle_duration_sec=2.0)
            self.state_matched = not missing
        return self.state_matched

    def _advance(self) -> None:
        if self.values['mode'] == 'lockstep' and self._ready():
            self.sim.advance()

    def on_targets(self, msg: YawTargets) -> None:
        target = self.sim.accept(YAW_TARGETS, lambda: Target(msg, self.robot.n),
                                 self.sim.cmd.targets)
        if target is not None:
            self.sim.on_target(target)
            self._advance()

    def on_torques(self, msg: PitchTorques) -> None:
        tol = self.values['force_residual_tol']
        if self.sim.accept(PITCH_TORQUES, lambda: Torques(msg, self.robot, tol),
                           self.sim.cmd.torques, int(msg.step)) is not None:
            self._advance()

    def on_watchdog(self) -> None:
        if self.sim.finished:
            self._watchdog.cancel()
        elif self._ready() and (why := self.sim.waiting()):
            self.get_logger().warning(why)

    def on_tick(self) -> None:
        if self._ready():
            self.sim.tick()

    def on_reset(self, request, response):
        response.success, response.message = self.sim.reset()
        self.get_logger().info(response.message)
        return response


def main(args=None) -> int:
    return run_node(SimulatorNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

"""Gait node: serpenoid yaw targets and grounding masks, one pair per control step.

Topics (out): /gait/yaw_targets (snake_msgs/YawTargets), /gait/grounding_mask
(snake_msgs/GroundingMask). In (lockstep): /sim/normal_forces, whose ``step`` tells how far the
simulator got.

Step k starts at t_k = k dt (dt = control_period); with ``duration`` > 0 the run has
N = ceil(duration/dt) steps, the last one shorter so that t_N = duration exactly, and a final
target N (``last`` = true, ``dt`` = 0) closes it. The phase integrates omega step by step
(psi_{k+1} = psi_k + omega dt_k), so run-time changes of omega, gait or k_phi never make the
joint angles jump; a change of alpha or T blends the old shape into the new one with a smoothstep
over ``ramp_time`` seconds.

Lockstep: once the simulator, torque and energy-monitor nodes subscribe (``wait_for``), steps
0..lookahead go out at once, then step k+lookahead+1 when /sim/normal_forces reports step k
(with ``publish_batch`` B > 1: the steps due go out together once B of them are due, B <=
lookahead, so the simulator never waits for them).
Free-run: steps 0..lookahead go out once the subscribers are there (as in lockstep: sim time
only advances once the simulator has targets), then a sim-time timer publishes the step of the
current time, lookahead steps ahead.
"""

from __future__ import annotations

import math

import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from snake_msgs.msg import GroundingMask, NormalForces, YawTargets
from snake_sim.discovery import missing_subscribers, node_names
from snake_sim.message_fields import set_stamp, to_bool_list, to_float_seq
from snake_sim.node_runner import counted_publisher, run_node
from snake_sim.parameters import Param, ParameterError, counts_param, declare_parameters
from snake_sim.qos import COMMAND_QOS
from snake_sim.robot import N_LINKS_RANGE

from snake_gait_controller.grounding import (
    END_LINKS,
    GAITS,
    K_PHI,
    end_angles,
    grounded_links,
    serpenoid_mask,
)
from snake_gait_controller.serpenoid import phi_max, serpenoid

# progress: only the latest /sim/normal_forces matters. A deeper queue let the gait fall behind
# for good: one step out per message taken, so a backlog of L messages ate the whole lookahead
# and the simulator waited for every target.
PROGRESS_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                          reliability=ReliabilityPolicy.RELIABLE)


def smoothstep(x: float) -> tuple[float, float, float]:
    """3x^2 - 2x^3 on [0, 1] and its first two derivatives in x (0 outside)."""
    if x <= 0.0:
        return 0.0, 0.0, 0.0
    if x >= 1.0:
        return 1.0, 0.0, 0.0
    return x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x), 6.0 - 12.0 * x


class Serpenoid:
    """Shape of eq 54 for one (alpha, T): joints 0..n at phase psi."""

    def __init__(self, alpha: float, T: float, n: int) -> None:
        self.alpha, self.T, self.n = alpha, T, n
        self._joints = np.arange(0, n + 1)

    def settled(self, t: float) -> Serpenoid:
        return self

    def amplitude(self, t: float) -> float:
        return phi_max(self.alpha, self.T, self.n)

    def eval(self, psi: float, omega: float, t: float):
        return serpenoid(psi, omega, self.alpha, self.T, self.n, self._joints)


class Blend:
    """(1-w) old + w new, w a smoothstep from t0 over ``ramp`` seconds (shapes may nest)."""

    def __init__(self, old, new: Serpenoid, t0: float, ramp: float) -> None:
        self.old, self.new, self.t0, self.ramp = old, new, t0, ramp

    def settled(self, t: float):
        if t >= self.t0 + self.ramp:
            return self.new
        self.old = self.old.settled(t)
        return self

    def _w(self, t: float):
        w, w1, w2 = smoothstep((t - self.t0) / self.ramp)
        return w, w1 / self.ramp, w2 / self.ramp**2

    def amplitude(self, t: float) -> float:
        w = self._w(t)[0]
        return (1.0 - w) * self.old.amplitude(t) + w * self.new.amplitude(t)

    def eval(self, psi: float, omega: float, t: float):
        w, w1, w2 = self._w(t)
        a0, a1, a2 = self.old.eval(psi, omega, t)
        b0, b1, b2 = self.new.eval(psi, omega, t)
        return ((1 - w) * a0 + w * b0,
                (1 - w) * a1 + w * b1 + w1 * (b0 - a0),
                (1 - w) * a2 + w * b2 + 2.0 * w1 * (b1 - a1) + w2 * (b0 - a0))

    @property
    def alpha(self) -> float:
        return self.new.alpha

    @property
    def T(self) -> float:
        return self.new.T


class StepTarget:
    """Everything published for one control step."""

    __slots__ = ('step', 't', 'dt', 'last', 'gait', 'alpha', 'omega', 'T', 'k_phi', 'psi',
                 'phi', 'phi_dot', 'phi_ddot', 'phi_hold', 'grounded')


class GaitGenerator:
    """The targets of consecutive control steps (pure Python: no ROS)."""

    def __init__(self, gait: str, alpha: float, omega: float, T: float, links: int,
                 control_period: float, k_phi: float = 0.0, end_links: str = 'serpenoid',
                 duration: float = 0.0, ramp_time: float = 0.5) -> None:
        self.n, self.dt, self.duration = links, control_period, duration
        self.gait, self.omega, self.k_phi_param, self.end_links = gait, omega, k_phi, end_links
        self.ramp_time = ramp_time
        self.shape = Serpenoid(alpha, T, links)
        self.next_step, self.psi = 0, 0.0
        self.n_steps = (max(1, math.ceil(duration / control_period - 1e-9))
                        if duration > 0 else None)

    @property
    def k_phi(self) -> float:
        return self.k_phi_param if self.k_phi_param > 0 else K_PHI[self.gait]

    def time_of(self, k: int) -> float:
        if self.n_steps is not None and k >= self.n_steps:
            return self.duration
        return k * self.dt

    def finished(self) -> bool:
        return self.n_steps is not None and self.next_step > self.n_steps

    def set_shape(self, alpha: float, T: float) -> None:
        """New alpha/T from the next unpublished step on, blended over ramp_time."""
        if alpha == self.shape.alpha and T == self.shape.T:
            return
        t = self.time_of(self.next_step)
        new = Serpenoid(alpha, T, self.n)
        self.shape = Blend(self.shape.settled(t), new, t, self.ramp_time) \
            if self.ramp_time > 0 else new

    def _mask(self, psi: float, t: float, ext: np.ndarray) -> np.ndarray:
        shape = self.shape
        if isinstance(shape, Serpenoid):
            return serpenoid_mask(psi, shape.alpha, shape.T, self.n, self.gait, self.k_phi,
                                  self.end_links)
        th = self.k_phi * shape.amplitude(t)
        return grounded_links(ext[1:-1], self.gait, th, end_angles(ext, self.end_links))

    def next(self) -> StepTarget:
        k = self.next_step
        t = self.time_of(k)
        last = self.n_steps is not None and k == self.n_steps
        dt = 0.0 if last else self.time_of(k + 1) - t
        self.shape = self.shape.settled(t)
        s = StepTarget()
        s.step, s.t, s.dt, s.last, s.gait = k, t, dt, last, self.gait
        s.alpha, s.omega, s.T = self.shape.alpha, self.omega, self.shape.T
        s.k_phi, s.psi = self.k_phi, self.psi
        ext, ext_dot, ext_ddot = self.shape.eval(self.psi, self.omega, t)
        s.phi, s.phi_dot, s.phi_ddot = ext[1:-1], ext_dot[1:-1], ext_ddot[1:-1]
        psi_mid, t_mid = self.psi + 0.5 * self.omega * dt, t + 0.5 * dt
        hold = self.shape.eval(psi_mid, self.omega, t_mid)[0]
        s.phi_hold = hold[1:-1]
        s.grounded = self._mask(psi_mid, t_mid, hold)
        self.psi += self.omega * dt
        self.next_step += 1
        return s


def gait_params() -> list[Param]:
    lo, hi = N_LINKS_RANGE
    return [
        Param('gait', 'sidewinding', 'gait whose grounding criterion makes the masks',
              choices=GAITS),
        Param('alpha', 1.0, 'winding angle alpha [rad], < links/(4T)', 0.0, 16.0, lo_open=True,
              hi_open=True),
        Param('omega', 5.0, 'bending angular frequency [rad/s]', 0.0, 100.0, lo_open=True),
        Param('T', 2.0, 'spatial frequency: waves per body length', 0.0, 8.0, lo_open=True),
        Param('k_phi', 0.0, 'grounding threshold factor; <= 0: the gait default', -1.0, 1.0),
        Param('links', 16, 'number of links n', lo, hi, read_only=True),
        Param('end_links', 'serpenoid', 'end-link convention of the grounding criteria',
              choices=END_LINKS),
        Param('control_period', 0.01, 'control step dt [s]', 0.0005, 1.0, read_only=True),
        Param('duration', 0.0, 'run length [s] (last step shortened to end on it); 0: endless',
              0.0, 1e6, read_only=True),
        Param('lookahead', 4, 'steps published ahead of the simulator (lockstep)', 0, 1000),
        Param('publish_batch', 1, 'lockstep: publish once at least this many steps (at most '
              'lookahead) are due, in one burst (fewer wake-ups downstream); 1: every step',
              1, 1000),
        Param('ramp_time', 0.5, 'blend time of an alpha or T change [s]', 0.0, 60.0),
        Param('mode', 'lockstep', 'lockstep: paced by the simulator; free_run: sim-time timer',
              choices=('lockstep', 'free_run'), read_only=True),
        Param('wait_for', 'simulator,torque',
              'comma-separated nodes that must subscribe to /gait/yaw_targets and '
              '/gait/grounding_mask before step 0 goes out (lockstep)'),
        counts_param(),
    ]


def check_gait_values(v: dict) -> None:
    a_hi = v['links'] / (4.0 * v['T'])
    if not 0.0 < v['alpha'] < a_hi:
        raise ParameterError(f"parameter 'alpha' must be in (0, {a_hi:g}) rad "
                             f"(links/(4T), so that |phi| < pi/2); got {v['alpha']!r}")
    if v['k_phi'] > 0.0 and not v['k_phi'] <= 1.0:
        raise ParameterError(f"parameter 'k_phi' must be in (0, 1] (or <= 0: default); "
                             f"got {v['k_phi']!r}")


class GaitNode(Node):
    """Publishes YawTargets and GroundingMask of each control step."""

    def __init__(self) -> None:
        super().__init__('gait')
        self.values = declare_parameters(self, gait_params(), check_gait_values)
        v = self.values
        self.gen = GaitGenerator(v['gait'], v['alpha'], v['omega'], v['T'], v['links'],
                                 v['control_period'], v['k_phi'], v['end_links'],
                                 v['duration'], v['ramp_time'])
        # lockstep: a wall timer only, the EventsExecutor is safe; free-run: a sim-time timer,
        # which the EventsExecutor was seen to fire at the wrong rate
        self.events_executor_safe = v['mode'] == 'lockstep'
        self.publish_counts: dict[str, int] = {}
        self.yaw_pub = counted_publisher(self, YawTargets, '/gait/yaw_targets', COMMAND_QOS)
        self.mask_pub = counted_publisher(self, GroundingMask, '/gait/grounding_mask',
                                          COMMAND_QOS)
        self.started = False
        self.progress = -1  # latest step the simulator reported
        self._yaw_msg, self._mask_msg = YawTargets(), GroundingMask()
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._discovery = self.create_timer(0.02, self.try_start, clock=wall)
        self._waited = 0
        if v['mode'] == 'lockstep':
            self.create_subscription(NormalForces, '/sim/normal_forces', self.on_progress,
                                     PROGRESS_QOS)
        else:
            # sim time stands still until the simulator steps, and it steps once it has
            # targets: steps 0..lookahead go out from try_start (wall timer), then this timer
            # keeps lookahead steps ahead of the sim time
            self.create_timer(v['control_period'], self.on_free_run_tick)
        self.add_post_set_parameters_callback(self.on_params_set)
        self.get_logger().info(
            f"gait {v['gait']} alpha={v['alpha']} omega={v['omega']} T={v['T']} "
            f"links={v['links']} dt={v['control_period']} mode={v['mode']}")

    # --- run-time parameter changes take effect on the next unpublished step ---
    def on_params_set(self, params) -> None:
        v, g = self.values, self.gen
        g.gait, g.omega, g.k_phi_param, g.end_links = (v['gait'], v['omega'], v['k_phi'],
                                                       v['end_links'])
        g.ramp_time = v['ramp_time']
        g.set_shape(v['alpha'], v['T'])
        names = ', '.join(f'{p.name}={p.value}' for p in params)
        self.get_logger().info(f'from step {g.next_step} on: {names}')

    def try_start(self) -> None:
        missing = missing_subscribers(
            self, {'/gait/yaw_targets': self.yaw_pub, '/gait/grounding_mask': self.mask_pub},
            node_names(self.values['wait_for']))
        if missing:
            self._waited += 1
            if self._waited % 100 == 0:
                self.get_logger().warning(f"waiting for subscribers: {', '.join(missing)}")
            return
        self._discovery.cancel()
        self.started = True
        self.publish_until(self.values['lookahead'])

    def on_progress(self, msg: NormalForces) -> None:
        if not self.started:
            return
        v, gen = self.values, self.gen
        self.progress = max(self.progress, int(msg.step))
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
        y, m = self._yaw_msg, self._mask_msg
        set_stamp(y.header.stamp, s.t)
        y.step, y.gait, y.alpha, y.omega, y.t_shape = s.step, s.gait, s.alpha, s.omega, s.T
        y.k_phi, y.phase, y.time, y.dt, y.last = s.k_phi, s.psi, s.t, s.dt, s.last
        y.phi, y.phi_dot = to_float_seq(s.phi), to_float_seq(s.phi_dot)
        y.phi_ddot, y.phi_hold = to_float_seq(s.phi_ddot), to_float_seq(s.phi_hold)
        m.header.stamp = y.header.stamp
        m.step, m.gait, m.grounded = s.step, s.gait, to_bool_list(s.grounded)
        self.yaw_pub.publish(y)
        self.mask_pub.publish(m)


def main(args=None) -> int:
    return run_node(GaitNode, args)


if __name__ == '__main__':
    raise SystemExit(main())

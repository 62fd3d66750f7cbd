"""The commands of a control step, validated field by field: YawTargets (with the step's
grounding mask) and PitchTorques as the simulator and the torque node accept them, and one
source per step.

No rclpy import: the messages are read through their attributes, so every check runs (and is
fuzzed) without a ROS graph. A field that fails raises :class:`InvalidFieldError` naming it;
the nodes drop such a message with a throttled warning and never act on it.

One source per step (:class:`StepCommands`): the first valid command of each kind for a step is
kept; a later one that differs is refused and counted as a conflict (two publishers on one
topic, or a publisher that changed its mind). rclpy Jazzy's MessageInfo carries no publisher
GID, so the conflict is found on the content; docs/architecture.md says what else ROS 2 offers.
"""

from __future__ import annotations

import math

import numpy as np
from snake_model.gait.lifting_patterns import MAX_WINDOWS
from snake_model.physics.statics import equilibrium_residual

from snake_ros_common.message_fields import (
    InvalidFieldError,
    bool_array,
    finite_scalar,
    float_array,
)

HALF_PI = 0.5 * math.pi
MAX_DT = 1.0  # [s]: the largest control period a node accepts
STATUS_SOLVED, STATUS_INFEASIBLE = 0, 1  # snake_msgs/PitchTorques constants


def _step(value) -> int:
    step = int(value)
    if step < 0:
        raise InvalidFieldError('step', f'must be >= 0; got {step}')
    return step


def _stamp_matches(stamp, t: float) -> None:
    """header.stamp is the step's time rounded to the nanosecond."""
    if abs(stamp.sec + 1e-9 * stamp.nanosec - t) > 1e-6:
        raise InvalidFieldError('header.stamp', f'{stamp.sec}.{stamp.nanosec:09d} s is not '
                                f'the time {t!r} s of the step')


def _angles(values, length: int, field: str) -> np.ndarray:
    arr = float_array(values, length, field)
    if np.any(np.abs(arr) >= HALF_PI):
        raise InvalidFieldError(field, 'every value must be in (-pi/2, pi/2)')
    return arr


def _gait(value: str, gaits: tuple[str, ...] | None) -> str:
    if gaits is not None and value not in gaits:
        raise InvalidFieldError('gait', f"must be one of {', '.join(gaits)}; got {value!r}")
    return value


class Target:
    """A validated YawTargets message for a robot of n links (gaits: allowed gait names)."""

    __slots__ = ('step', 't', 'dt', 'last', 'gait', 'alpha', 'omega', 't_shape', 'phase',
                 'k_phi', 'lift_phase', 'lift_windows', 'ref', 'phi_hold', 'grounded')
    SCALARS = ('step', 't', 'dt', 'last', 'gait', 'alpha', 'omega', 't_shape', 'phase', 'k_phi',
               'lift_phase', 'lift_windows')

    def __init__(self, msg, n: int, gaits: tuple[str, ...] | None = None) -> None:
        k = n - 1
        self.step, self.last = _step(msg.step), bool(msg.last)
        self.gait = _gait(msg.gait, gaits)
        self.t = finite_scalar(msg.time, 'time')
        if self.t < 0.0:
            raise InvalidFieldError('time', f'must be >= 0; got {self.t!r}')
        _stamp_matches(msg.header.stamp, self.t)
        self.dt = finite_scalar(msg.dt, 'dt')
        if self.last and self.dt != 0.0:
            raise InvalidFieldError('dt', f'must be 0 on the last target; got {self.dt!r}')
        if not self.last and not 0.0 < self.dt <= MAX_DT:
            raise InvalidFieldError('dt', f'must be in (0, {MAX_DT:g}] s (0 only on the last '
                                    f'target); got {self.dt!r}')
        self.alpha = finite_scalar(msg.alpha, 'alpha')
        self.omega = finite_scalar(msg.omega, 'omega')
        for name, lo in (('alpha', 0.0), ('omega', 0.0), ('t_shape', 0.0)):
            value = finite_scalar(getattr(msg, name), name)
            if not value > lo:
                raise InvalidFieldError(name, f'must be > 0; got {value!r}')
        self.t_shape = finite_scalar(msg.t_shape, 't_shape')
        self.phase = finite_scalar(msg.phase, 'phase')
        self.k_phi = finite_scalar(msg.k_phi, 'k_phi')
        if not self.k_phi <= 1.0:
            raise InvalidFieldError('k_phi', f'must be <= 1; got {msg.k_phi!r}')
        self.lift_phase = finite_scalar(msg.lift_phase, 'lift_phase')
        if not 0.0 <= self.lift_phase < 2.0 * math.pi:
            raise InvalidFieldError('lift_phase', f'must be in [0, 2 pi) rad; got '
                                    f'{self.lift_phase!r}')
        self.lift_windows = int(msg.lift_windows)
        if not 1 <= self.lift_windows <= MAX_WINDOWS:
            raise InvalidFieldError('lift_windows', f'must be in [1, {MAX_WINDOWS}]; got '
                                    f'{self.lift_windows}')
        self.ref = (_angles(msg.phi, k, 'phi'), float_array(msg.phi_dot, k, 'phi_dot'),
                    float_array(msg.phi_ddot, k, 'phi_ddot'))
        self.phi_hold = _angles(msg.phi_hold, k, 'phi_hold')
        # the step's mask: no link grounded is a valid mask with no equilibrium, which the
        # torque node answers STATUS_INFEASIBLE (a result, as offline), never silence
        self.grounded = bool_array(msg.grounded, n, 'grounded')

    def same(self, other: Target) -> bool:
        """True when other commands exactly the same step: every field alike, the mask too."""
        return all(getattr(self, f) == getattr(other, f) for f in self.SCALARS) \
            and all(np.array_equal(a, b) for a, b in zip(
                (*self.ref, self.phi_hold, self.grounded),
                (*other.ref, other.phi_hold, other.grounded), strict=True))


class Torques:
    """A validated PitchTorques message: solved (every array, in equilibrium) or infeasible.

    A solved message is checked against eqs 34-36 with the arrays it carries (``tol`` [N]),
    so the simulator uses its p directly.
    """

    __slots__ = ('step', 'solved', 'reason', 'phi', 'grounded', 'p', 'tau_hat')

    def __init__(self, msg, robot, tol: float) -> None:
        n = robot.n
        self.step = _step(msg.step)
        finite_scalar(msg.solve_time, 'solve_time')
        if msg.status not in (STATUS_SOLVED, STATUS_INFEASIBLE):
            raise InvalidFieldError('status', f'must be {STATUS_SOLVED} (solved) or '
                                    f'{STATUS_INFEASIBLE} (infeasible); got {msg.status}')
        self.solved, self.reason = msg.status == STATUS_SOLVED, str(msg.reason)
        self.phi = _angles(msg.phi, n - 1, 'phi')
        self.grounded = bool_array(msg.grounded, n, 'grounded')
        if not self.solved:
            for name in ('tau_hat', 'n_roll', 'f', 'p'):
                float_array(getattr(msg, name), 0, name)
            self.p = self.tau_hat = None
            return
        self.tau_hat = float_array(msg.tau_hat, n - 1, 'tau_hat')
        n_roll = float_array(msg.n_roll, n - 1, 'n_roll')
        f = float_array(msg.f, n - 1, 'f')
        self.p = float_array(msg.p, n, 'p')
        if np.any(self.p < -tol):
            raise InvalidFieldError('p', 'normal forces must be >= 0')
        res = equilibrium_residual(self.phi, self.grounded, (self.p, self.tau_hat, n_roll, f),
                                   robot.m, robot.l, robot.g)
        if not res < tol:
            raise InvalidFieldError('tau_hat', f'not in equilibrium: residual {res:.3g} N')

    def same(self, other: Torques) -> bool:
        arrays = ('phi', 'grounded', 'p', 'tau_hat')
        return (self.step, self.solved) == (other.step, other.solved) and all(
            (getattr(self, a) is None and getattr(other, a) is None)
            or np.array_equal(getattr(self, a), getattr(other, a)) for a in arrays)


class StepCommands:
    """Commands of one kind by step, each step from one source; conflicts counted.

    ``add`` keeps the first command of a step; an identical repeat is ignored, a different one
    refused (returns the reason, and counts it in ``conflicts``).
    """

    def __init__(self, topic: str) -> None:
        self.topic = topic
        self.by_step: dict[int, object] = {}
        self.conflicts = 0
        self.first_conflict: int | None = None
        self.rejected: set[int] = set()  # steps of malformed commands (dropped)

    def add(self, command) -> str | None:
        old = self.by_step.get(command.step)
        if old is None:
            self.by_step[command.step] = command
            return None
        if old.same(command):
            return None
        self.conflicts += 1
        if self.first_conflict is None:
            self.first_conflict = command.step
        return (f'conflicting {self.topic} for step {command.step}: a second, different '
                f'command refused (kept the first; another publisher on the topic?)')

    def get(self, step: int):
        return self.by_step.get(step)

    def __contains__(self, step: int) -> bool:
        return step in self.by_step

    def pop(self, step: int):
        return self.by_step.pop(step, None)

    def prune_below(self, step: int) -> None:
        for old in [s for s in self.by_step if s < step]:
            del self.by_step[old]
        self.rejected = {s for s in self.rejected if s >= step}

    def __len__(self) -> int:
        return len(self.by_step)

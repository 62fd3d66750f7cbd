"""What the simulator knows of each control step: its commands and the contact held over it.

No rclpy. Step k needs YawTargets k and k+1 (k only, when k is the closing target) and
PitchTorques k. The PitchTorques carry the shape, the mask and the normal forces p they were
solved for, already checked on arrival (commands.Torques: every field, and eqs 34-36), so the
contact of the step is theirs when their shape and mask are the target's (phi_hold, grounded).
Otherwise,
or without torques once ``torque_timeout`` has passed, every link is grounded with p = m g
(the fallback).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from snake_model.physics.robot import Robot
from snake_ros_common.commands import StepCommands, Target, Torques
from snake_ros_common.topics import PITCH_TORQUES, YAW_TARGETS

SHAPE_TOL = 1e-9  # PitchTorques.phi vs YawTargets.phi_hold [rad]
KEEP_BEHIND = 1000  # commands of integrated steps kept, to spot late conflicting ones
FALLBACK_WARN = 'pitch torques missing or invalid: lifted links dropped (all grounded)'


@dataclass
class StepContact:
    """The contact of one step: normal forces, mask, pitch torques, and whether it fell back."""

    p: np.ndarray
    grounded: np.ndarray
    tau_hat: np.ndarray
    fallback: bool
    why: str = ''  # why it fell back


class Commands:
    """YawTargets and PitchTorques by step, one source per step, for a robot."""

    def __init__(self, robot: Robot, max_ahead: int) -> None:
        self.robot, self.max_ahead = robot, max_ahead
        self.targets = StepCommands(YAW_TARGETS)
        self.torques = StepCommands(PITCH_TORQUES)
        n = robot.n
        self.fallback = StepContact(np.full(n, robot.m * robot.g), np.ones(n, dtype=bool),
                                    np.zeros(n - 1), True)

    @property
    def conflicts(self) -> int:
        return self.targets.conflicts + self.torques.conflicts

    def too_far(self, step: int, k: int) -> str | None:
        """Why a command for ``step`` is refused while the simulator is at step k, or None."""
        if step - k > self.max_ahead:
            return (f'step: {step} is {step - k} steps ahead of the simulator (step {k}); '
                    f'max_ahead is {self.max_ahead}')
        return None

    def ready(self, k: int) -> Target | None:
        """Target k when step k can be integrated (or closed), else None."""
        target = self.targets.get(k)
        if target is None or (not target.last and k + 1 not in self.targets):
            return None
        return target

    def contact(self, k: int, allow_fallback: bool) -> StepContact | None:
        """Contact of step k from its PitchTorques; the fallback (with why) when they cannot be
        used; None while they are missing and the fallback is not yet allowed."""
        got: Torques | None = self.torques.get(k)
        if got is None:
            why = 'missing'
        elif not got.solved:
            why = f'infeasible: {got.reason}'
        elif np.max(np.abs(got.phi - self.targets.get(k).phi_hold)) > SHAPE_TOL:
            why = 'for another shape than YawTargets.phi_hold'
        elif not np.array_equal(got.grounded, self.targets.get(k).grounded):
            why = 'for another mask than YawTargets.grounded'
        else:
            return StepContact(got.p, got.grounded, got.tau_hat, False)
        if why == 'missing' and not allow_fallback:
            return None
        fb = self.fallback
        return StepContact(fb.p, fb.grounded, fb.tau_hat, True, why)

    def missing(self, k: int) -> list[str]:
        """The commands step k still waits for."""
        out = []
        target = self.targets.get(k)
        if target is None:
            out.append(f'YawTargets {k} from /gait')
        elif not target.last and k + 1 not in self.targets:
            out.append(f'YawTargets {k + 1} from /gait')
        if k not in self.torques:
            out.append(f'PitchTorques {k} from /torque')
        return out

    def done(self, k: int) -> None:
        """Step k integrated: forget what is too old to matter (every 100 steps)."""
        if k % 100 == 0:
            for d in (self.targets, self.torques):
                d.prune_below(k - KEEP_BEHIND)

    def at_time(self, t: float, latest: Target | None) -> Target | None:
        """Free-run: the latest target at or before time t (the earliest when all are
        ahead)."""
        best = None
        for target in self.targets.by_step.values():
            if target.t <= t + 1e-12 and (best is None or target.step > best.step):
                best = target
        if best is None and len(self.targets):
            best = self.targets.get(min(self.targets.by_step))
        return best or latest

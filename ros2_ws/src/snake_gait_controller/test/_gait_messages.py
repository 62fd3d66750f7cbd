"""The gait node's message of one control step, built here from a GaitGenerator StepTarget
field by field (what test_gait_node checks the node publishes; what the other node tests feed
their node)."""

from __future__ import annotations

from snake_gait_controller.gait_params import gait_params
from snake_model.gait.gait_generator import GaitGenerator, StepTarget
from snake_msgs.msg import YawTargets
from snake_ros_common.message_fields import set_stamp


def gait_values(**overrides) -> dict:
    """The gait node's parameter values: the table's defaults, then ``overrides``."""
    return {**{p.name: p.default for p in gait_params()}, **overrides}


def generator(**overrides) -> GaitGenerator:
    return GaitGenerator.from_params(gait_values(**overrides))


def step_message(s: StepTarget) -> YawTargets:
    y = YawTargets(step=s.step, gait=s.gait, alpha=s.alpha, omega=s.omega, t_shape=s.T,
                   k_phi=s.k_phi, lift_phase=s.lift_phase, lift_windows=s.lift_windows,
                   phase=s.psi, time=s.t, dt=s.dt, last=s.last,
                   phi=[float(v) for v in s.phi], phi_dot=[float(v) for v in s.phi_dot],
                   phi_ddot=[float(v) for v in s.phi_ddot],
                   phi_hold=[float(v) for v in s.phi_hold],
                   grounded=[bool(v) for v in s.grounded])
    set_stamp(y.header.stamp, s.t)
    return y

"""The simulator's physics by the ``engine`` parameter, picked once at start-up."""

from __future__ import annotations

from snake_model.engine.control_step import Physics
from snake_model.physics.robot import Robot


def physics_of(values: dict, robot: Robot):
    """planar: snake_model's Physics; mujoco: snake_mujoco's MujocoPhysics (its import, and
    MuJoCo's, only then)."""
    if values['engine'] == 'mujoco':
        from snake_mujoco.control_step import MujocoPhysics
        return MujocoPhysics(robot, 0.0, 0.0, values['friction'])
    return Physics(robot, 0.0, 0.0, values['k_p'], values['k_d'], values['integration_step'],
                   values['friction'], values['slip_speed'])

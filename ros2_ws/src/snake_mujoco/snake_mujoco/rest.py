"""The 3D model at rest: a yaw shape and a grounding mask held by the servos on the floor, no
friction, until the contacts settle; the normal forces and clearances it ends with (the
counterpart of the planar equilibrium, eqs 33-40)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from snake_model.physics.robot import Robot

from snake_mujoco.drive import LIFT_HEIGHT, elevations, pitch_angles, raised_points
from snake_mujoco.engine import quat
from snake_mujoco.friction import normal_forces
from snake_mujoco.model import ModelOptions, build, indices

REST_TIME = 1.0  # [s] held this long (hundreds of contact time constants, ~10 servo periods)


@dataclass(frozen=True)
class Rest:
    """What the model ends with: normal forces p (n,), each link's lowest point above the floor
    (n,), and the contact points' horizontal positions with their normal forces."""

    p: np.ndarray
    clearance: np.ndarray
    points: np.ndarray  # (c, 2)
    forces: np.ndarray  # (c,)
    cm: np.ndarray  # (2,) horizontal CM


def rest(robot: Robot, phi: np.ndarray, mask: np.ndarray, opts: ModelOptions | None = None,
         h: float = LIFT_HEIGHT, seconds: float = REST_TIME) -> Rest:
    """Hold the yaw shape phi (n-1,) with the end points of mask's lifted links raised by h."""
    opts = opts or ModelOptions(law="none")
    model = build(robot, opts)
    data = mujoco.MjData(model)
    idx = indices(model, robot.n)
    z = h * raised_points(np.asarray(mask, dtype=bool)[None])[0]
    beta = elevations(z[None], robot.l)
    pitch = pitch_angles(np.asarray(phi, dtype=float)[None], beta)[0]
    data.qpos[0:3] = (robot.l, 0.0, opts.radius + 0.5 * (z[0] + z[1]))
    data.qpos[3:7] = quat(0.0, -beta[0, 0])
    data.qpos[idx.yaw_qpos], data.qpos[idx.pitch_qpos] = phi, pitch
    data.ctrl[idx.yaw_act], data.ctrl[idx.pitch_act] = phi, pitch
    for _ in range(math.ceil(seconds / opts.dt)):
        mujoco.mj_step(model, data)
    mujoco.mj_forward(model, data)
    pos = data.xipos[idx.links]
    axis_z = data.xmat[idx.links][:, 6]
    clearance = pos[:, 2] - np.abs(axis_z) * (robot.l - opts.radius) - opts.radius
    ncon = data.ncon
    points = np.array(data.contact.pos[:ncon, :2]).reshape(-1, 2)
    forces = data.efc_force[np.asarray(data.contact.efc_address[:ncon])]
    return Rest(normal_forces(model, data, idx), clearance, points, forces,
                pos[:, :2].mean(axis=0))

"""The graph's 3D engine (control_step.MujocoPhysics) on the simulator's stepping API."""

from __future__ import annotations

import numpy as np
from snake_model.gait.serpenoid import serpenoid
from snake_model.physics.robot import Robot
from snake_mujoco.control_step import MujocoPhysics
from snake_mujoco.drive import Lift, MaskLift


def test_mask_lift_is_causal() -> None:
    lift = MaskLift(0.0625, Lift(h=0.005, transition=0.1), 6)
    grounded = np.array([True, True, False, False, True, True])
    lift.hold(grounded)
    z, _ = lift.heights(np.array([0.0]))
    assert z[0, 3] == 0.005 and z[0, 0] == 0.0  # the end point between links 3 and 4
    lift.switch(0.2, np.ones(6, dtype=bool))  # grounded from 0.2: the descent starts there
    z, z_dot = lift.heights(np.array([0.2, 0.25, 0.3]))
    assert z[0, 3] == 0.005 and 0 < z[1, 3] < 0.005 and abs(z[2, 3]) < 1e-15 and z_dot[1, 3] < 0


def test_steps_carry_the_weight_and_publish_the_efforts() -> None:
    r = Robot(n=16)
    physics = MujocoPhysics(r, 0.1, 0.5)
    ref = [np.array(serpenoid(0.05 * k, 5.0, 0.5, 2.0, r.n)) for k in range(4)]
    y = physics.initial_state(0.5, ref[0][0], ref[0][1])
    assert y.shape == (2 * r.n + 8,)
    grounded = np.ones(r.n, dtype=bool)
    for k in range(3):
        contact = physics.contact(np.full(r.n, r.m * r.g), grounded)
        tau, tau_pitch = physics.efforts(y, ref[k], contact, None)
        assert tau.shape == tau_pitch.shape == (r.n - 1,)
        y = physics.integrate(y, ref[k], ref[k + 1], 0.01, contact)
    weight = r.n * r.m * r.g
    assert abs(physics.contact(np.zeros(r.n)).p.sum() / weight - 1) < 0.05
    assert np.all(np.isfinite(y)) and np.allclose(physics.cm(y), y[-4:-2])

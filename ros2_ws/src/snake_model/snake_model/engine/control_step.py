"""One control step of the planar snake, integrated (no ROS): the stepping API of the simulator.

``Physics`` holds the robot, the friction and the tracking gains. A control step is: the contact
of the step (``contact``, from its normal forces), the torques at its start (``torques``), and
``integrate`` over the step on the quintic Hermite reference between two targets (RK4
sub-steps of at most ``h_max``, fewer if the contact needs it). ``efforts``: the joint-state
efforts. ``initial_state``, ``cm`` and ``cm_velocity`` give the start state and the centre of
mass the simulator publishes. snake_mujoco.control_step.MujocoPhysics answers the same API on
3D physics.
"""

from __future__ import annotations

import math

import numpy as np

from snake_model.physics.dynamics import as_buffer, base_velocity_at_rest, dynamics_of
from snake_model.physics.friction import DEFAULT_LAW, SLIP_SPEED, Friction
from snake_model.physics.integrator import rk4_steps
from snake_model.physics.kinematics import (
    center_of_mass,
    center_of_mass_velocity,
    link_angles,
    link_rates,
)
from snake_model.physics.reference import hermite5_stages, taylor
from snake_model.physics.robot import Robot
from snake_model.physics.tracking import Contact, closed_loop, max_stable_step


class Physics:
    """The integration of one control step: a thin shell over snake_sim's dynamics."""

    def __init__(self, robot: Robot, c_xo: float, c_yo: float, k_p: float, k_d: float,
                 h_max: float, friction: str = DEFAULT_LAW, slip_speed: float = SLIP_SPEED
                 ) -> None:
        self.robot, self.c_xo, self.c_yo = robot, c_xo, c_yo
        self.friction, self.slip_speed = friction, slip_speed
        self.k_p, self.k_d, self.h_max = k_p, k_d, h_max
        self.fallback_p = np.full(robot.n, robot.m * robot.g)

    def initial_state(self, alpha: float, phi: np.ndarray, phi_dot: np.ndarray) -> np.ndarray:
        """q = [0, 0, alpha, phi], base velocity at rest (paper sec V.A)."""
        q = np.concatenate(([0.0, 0.0, alpha], phi))
        return np.concatenate((q, base_velocity_at_rest(q, phi_dot, self.robot), phi_dot))

    @property
    def environment(self) -> Friction:
        """The friction environment (law, c_xo, c_yo, slip speed); c_xo, c_yo may be reset."""
        return Friction(self.friction, self.c_xo, self.c_yo, self.slip_speed)

    def pitch_joints(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The pitch joints' angles and rates (n-1,): the planar model's do not move."""
        z = np.zeros(self.robot.n - 1)
        return z, z

    def anticipate(self, target) -> None:
        """The step's targets, told before it is integrated: the planar engine's contact
        switches with each step's mask, so it needs nothing ahead (the 3D engine does)."""

    def contact(self, p: np.ndarray, grounded: np.ndarray | None = None) -> Contact:
        """The contact of normal forces p (the mask is theirs: p > 0; ``grounded`` is for
        engines that realise the mask themselves, snake_mujoco.control_step)."""
        return Contact.of(p, self.environment, self.robot.l)

    def efforts(self, y: np.ndarray, ref, contact: Contact, step) -> tuple[np.ndarray,
                                                                            np.ndarray]:
        """The joint efforts at y: the yaw torques, and the step's received pitch torques
        (``step.tau_hat``: the quasi-static equilibrium)."""
        return self.torques(y, ref, contact)[1], step.tau_hat

    def torques(self, y: np.ndarray, ref, contact: Contact) -> tuple[np.ndarray, np.ndarray]:
        """dy/dt and the yaw torques at y for the reference ref."""
        return closed_loop(y, ref, contact, self.robot, self.k_p, self.k_d)

    def _substeps(self, dt: float, contact: Contact) -> tuple[int, float]:
        h = min(self.h_max, max_stable_step(contact, self.robot.m))
        n_sub = max(1, math.ceil(dt / h - 1e-9))
        return n_sub, dt / n_sub

    def integrate(self, y: np.ndarray, start, end, dt: float, contact: Contact,
                  on_substep=None) -> np.ndarray:
        """y at the end of a step of length dt on the Hermite reference from start to end
        (end None: Taylor extrapolation of start), by the engine's one RK4 loop
        (integrator.rk4_steps) with the contact held. ``on_substep(s)`` is called for every
        RK4 sub-step but the last, with s the time since the step's start, once the step is
        integrated."""
        n_sub, h = self._substeps(dt, contact)
        times = np.empty(2 * n_sub + 1)  # 0, h/2, h, 3h/2, ...: the RK4 stage times
        times[0::2] = np.arange(n_sub + 1) * h
        times[1::2] = (np.arange(n_sub) + 0.5) * h
        if end is None:
            refs = np.array([taylor(start, s) for s in times], dtype=float)
        else:
            refs = hermite5_stages(start, end, dt, times)  # (stages, 3, n-1)
        index = (2 * np.arange(n_sub)[:, None] + np.array([0, 1, 1, 2])).astype(np.intp)
        k = self.robot.n - 1
        taus = np.empty((n_sub, 4, 1, k))
        rows = [as_buffer(a).reshape(1, 1, -1)
                for a in (contact.c_x, contact.c_y, contact.c_theta)]
        y = np.array(y, dtype=float).reshape(1, -1)
        dyn = dynamics_of(self.robot, contact.law, contact.epsilon)
        rk4_steps(dyn, y, h, n_sub, refs, index, self.k_p, self.k_d, *rows, taus,
                  np.empty_like(taus), np.empty((0, 1, y.shape[1])))
        if on_substep is not None:
            for i in range(1, n_sub):
                on_substep(i * h)
        return y[0]

    def cm(self, y: np.ndarray) -> np.ndarray:
        n = self.robot.n
        return center_of_mass(y[0], y[1], link_angles(y[2], y[3:n + 2]), self.robot.l)

    def cm_velocity(self, y: np.ndarray) -> np.ndarray:
        """d CM/dt at y."""
        n2 = self.robot.n + 2
        theta = link_angles(y[2], y[3:n2])
        theta_dot = link_rates(y[n2 + 2], y[n2 + 3:2 * n2])
        return center_of_mass_velocity(y[n2], y[n2 + 1], theta, theta_dot, self.robot.l)

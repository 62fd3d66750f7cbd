"""One control step of the 3D snake on MuJoCo (no ROS): the graph simulator's engine=mujoco.

`MujocoPhysics` answers the stepping API of snake_model.engine.control_step.Physics, so the
simulator node's Stepper runs on it unchanged: ``initial_state``, ``contact`` (the step's
mask and the torque node's predicted normal forces), ``efforts`` (the actuators' yaw and
pitch torques at the state), ``integrate`` (one control step: MuJoCo steps of at most the
model's dt, the yaw servos on the same quintic Hermite reference as the planar engine, the
pitch servos on the step's mask through `drive.MaskLift`, which `MaskForecast` tells the
masks of the steps ahead from the rule the step's targets carry (``anticipate``), so the lift
is the offline plan's; the viscous law from the last constraint solve's normal forces:
engine.begin_step), ``cm`` and ``cm_velocity``.

The state y is the planar state of the 3D model's horizontal projection (head position, theta_1,
the yaw angles, and their rates: what the state topics publish), then the measured CM and its
velocity (4 values); the MuJoCo data itself is held here, so y is always the latest state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from snake_model.gait.rules import grounding_rule
from snake_model.physics.reference import hermite5_stages, taylor
from snake_model.physics.robot import Robot

from snake_mujoco.drive import Lift, MaskLift
from snake_mujoco.engine import begin_step, place, settle
from snake_mujoco.friction import coulomb_coefficients
from snake_mujoco.model import ModelOptions, build, indices, servo_gains


@dataclass
class MeasuredContact:
    """A step's contact on MuJoCo: the measured normal forces p at its start, the mask it
    realises, and the torque node's prediction (its quasi-static equilibrium)."""

    p: np.ndarray
    grounded: np.ndarray
    p_predicted: np.ndarray


class MaskForecast:
    """The masks of the steps ahead, read off the rule a step's targets carry (gait, k_phi,
    lift_phase, lift_windows; alpha, T, omega and the phase), as the gait node reads a step's
    mask: the rule's at the phase of the step's midpoint (a settled serpenoid, serpenoid end
    links). A forecast is only used where it gives the step's own mask (``masks``), so a rule
    this cannot read (a blend of shapes, other end links, a changed rule) falls back on the
    causal lift. The rule and the masks are cached per rule (by phase: each step adds one
    mask); the horizon is two transitions of steps and one more."""

    def __init__(self, n: int, transition: float) -> None:
        self.n, self.transition = n, transition
        self.key: tuple | None = None
        self.rule = None
        self.cache: dict[float, np.ndarray] = {}

    def _mask(self, rule, target, psi: float) -> np.ndarray:
        key = round(psi, 9)
        got = self.cache.get(key)
        if got is None:
            got = self.cache[key] = np.asarray(
                rule.mask(psi, target.alpha, target.t_shape, self.n, "serpenoid"), dtype=bool)
        return got

    def masks(self, target, t: float, dt: float, grounded: np.ndarray) -> np.ndarray:
        """(H, n): the masks of the steps from t + dt, t + 2 dt, ... (none where the rule
        does not give ``grounded``, the mask of the step from t)."""
        key = (target.gait, target.k_phi, target.lift_phase, target.lift_windows,
               target.alpha, target.t_shape, target.omega, dt)
        if key != self.key:
            self.key, self.cache = key, {}
            try:
                self.rule = grounding_rule(target.gait, target.k_phi, target.lift_phase,
                                           target.lift_windows)
            except ValueError:
                self.rule = None
        rule = self.rule
        if rule is None:
            return np.zeros((0, self.n), dtype=bool)
        phase = target.phase + target.omega * (t - target.t)  # psi at t

        def psi(j: int) -> float:
            return phase + target.omega * (j + 0.5) * dt

        if not np.array_equal(self._mask(rule, target, psi(0)), grounded):
            return np.zeros((0, self.n), dtype=bool)
        horizon = math.ceil(2.0 * self.transition / dt) + 1
        out = np.array([self._mask(rule, target, psi(j)) for j in range(1, horizon + 1)])
        low = round(psi(0), 9)
        self.cache = {k: v for k, v in self.cache.items() if k >= low}
        return out


class MujocoPhysics:
    """The 3D model stepped one control step at a time (the Physics API of the simulator)."""

    def __init__(self, robot: Robot, c_xo: float, c_yo: float, friction: str = "viscous",
                 lift: Lift | None = None, model: ModelOptions | None = None) -> None:
        self.robot, self.c_xo, self.c_yo, self.friction = robot, c_xo, c_yo, friction
        self.lift = lift or Lift()
        self.mopts = model or ModelOptions(law=friction)
        self.k_p = self.k_d = self.h_max = 0.0  # the planar tracking's; unused here
        n = robot.n
        self.fallback_p = np.full(n, robot.m * robot.g)
        self.efforts_at: tuple[np.ndarray, np.ndarray] | None = None

    def initial_state(self, alpha: float, phi: np.ndarray, phi_dot: np.ndarray) -> np.ndarray:
        """q = [0, 0, alpha, phi] at rest, every link grounded; the lifted links of the first
        step's mask start lifted (``integrate`` settles the pose on its first call)."""
        mopts = self.mopts
        if mopts.law == "coulomb" and mopts.mu is None:
            from dataclasses import replace
            mopts = replace(mopts, mu=coulomb_coefficients(self.c_xo, self.c_yo))
        self.model = build(self.robot, mopts)
        self.data = mujoco.MjData(self.model)
        self.idx = indices(self.model, self.robot.n)
        n = self.robot.n
        self.kp, self.kv = servo_gains(self.robot, mopts.servo_hz, "yaw")
        self.kp_p, self.kv_p = servo_gains(self.robot, mopts.servo_hz, "pitch")
        self.start = (float(alpha), np.array(phi, dtype=float), np.array(phi_dot, dtype=float))
        self.plan = MaskLift(self.robot.l, self.lift, n)
        self.forecast = MaskForecast(n, self.lift.transition)
        self.target = None
        self.t, self.settled, self.efforts_at = 0.0, False, None
        self._pose(np.ones(n, dtype=bool))
        return self.state()

    def _pose(self, grounded: np.ndarray) -> None:
        """Pose and settle at t = 0 with the end points of ``grounded`` at their heights."""
        alpha, phi, phi_dot = self.start
        self.plan.hold(grounded)
        pitch, pitch_dot, beta = self.plan.references(np.array([0.0]), phi[None], phi_dot[None])
        z, _ = self.plan.heights(np.array([0.0]))
        base = place(self.robot, self.data, self.idx, alpha, phi, phi_dot, pitch[0], beta[0],
                     z[0], self.mopts.radius)
        settle(self.model, self.data, self.idx, self.mopts.dt, phi, pitch[0], base, phi_dot,
               pitch_dot[0])
        mujoco.mj_forward(self.model, self.data)
        mujoco.mj_subtreeVel(self.model, self.data)
        self.p = self.data.sensordata[:self.robot.n].copy()

    def anticipate(self, target) -> None:
        """The targets of the step about to be integrated (commands.Target): their rule tells
        the lift the masks ahead."""
        self.target = target

    def _switch(self, grounded: np.ndarray, dt: float) -> None:
        """The step's mask from self.t on, and the masks ahead over two transitions."""
        self.plan.switch(self.t, grounded)
        if self.target is not None and dt > 0:
            ahead = self.forecast.masks(self.target, self.t, dt, np.asarray(grounded, bool))
            self.plan.anticipate(self.t, dt, ahead)

    def contact(self, p: np.ndarray, grounded: np.ndarray | None = None) -> MeasuredContact:
        """The contact of a step whose torque node predicted p (mask: ``grounded``, or p > 0)."""
        mask = np.asarray(p) > 0 if grounded is None else np.asarray(grounded, dtype=bool)
        measured = self.p.copy() if hasattr(self, "p") else np.asarray(p, dtype=float)
        return MeasuredContact(measured, mask, np.asarray(p, dtype=float))

    def _pitch(self, times: np.ndarray, yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pitch, pitch_dot, _ = self.plan.references(times, yaw[:, 0], yaw[:, 1])
        return pitch, pitch_dot

    def _ctrl(self, yaw: np.ndarray, pitch: np.ndarray, pitch_dot: np.ndarray) -> np.ndarray:
        """Servo targets q_ref + (kv / kp) q_dot_ref (engine.py), yaw then pitch."""
        return np.concatenate((yaw[:, 0] + (self.kv / self.kp) * yaw[:, 1],
                               pitch + (self.kv_p / self.kp_p) * pitch_dot), axis=1)

    def efforts(self, y, ref, contact, step) -> tuple[np.ndarray, np.ndarray]:
        """The servos' yaw and pitch torques at the state: those the last MuJoCo step applied
        (implicit damping: engine.run's reading); before any step, the servo law
        kp (q_ref - q) + kv (q_dot_ref - q_dot) at the state for the reference ref."""
        if not self.settled:
            self._settle_once(contact.grounded)
        if self.efforts_at is not None:
            return self.efforts_at
        self.plan.switch(self.t, contact.grounded)
        yaw = np.asarray(ref, dtype=float)[None, :2]
        pitch, pitch_dot = self._pitch(np.array([self.t]), yaw)
        m = 2 * (self.robot.n - 1)
        self.data.ctrl[:m] = self._ctrl(yaw, pitch, pitch_dot)[0]
        mujoco.mj_fwdActuation(self.model, self.data)
        force = self.data.actuator_force
        return force[self.idx.yaw_act].copy(), force[self.idx.pitch_act].copy()

    def torques(self, y, ref, contact) -> tuple[None, np.ndarray]:
        return None, self.efforts(y, ref, contact, None)[0]

    def _settle_once(self, grounded: np.ndarray) -> None:
        self.settled = True
        if not np.all(grounded):
            self._pose(grounded)
        self.model.opt.timestep = self.mopts.dt

    def integrate(self, y, start, end, dt: float, contact: MeasuredContact,
                  on_substep=None) -> np.ndarray:
        """The state at the end of a control step of length dt (end None: Taylor from
        start), in MuJoCo steps of at most the model's dt."""
        if not self.settled:
            self._settle_once(contact.grounded)
        self._switch(contact.grounded, dt)
        n_sub = max(1, math.ceil(dt / self.mopts.dt - 1e-9))
        h = dt / n_sub
        s = h * np.arange(n_sub)
        yaw = (np.array([taylor(start, x) for x in s]) if end is None
               else hermite5_stages(start, end, dt, s))
        pitch, pitch_dot = self._pitch(self.t + s, yaw)
        ctrl = self._ctrl(yaw, pitch, pitch_dot)
        model, data, n = self.model, self.data, self.robot.n
        model.opt.timestep = h
        m = 2 * (n - 1)
        gains = model.actuator_biasprm[m:, 2] if self.mopts.law == "viscous" else None
        p = self.p
        idx = self.idx
        for i in range(n_sub):
            begin_step(model, data, ctrl[i], gains, p, self.c_xo, self.c_yo, self.robot.l,
                       False)
            v0 = data.qvel.copy()
            mujoco.mj_step2(model, data)
            p = data.sensordata[:n].copy()  # this solve's: the next step's viscous law
        # the torques the last MuJoCo step applied (implicit damping at the new velocity, as
        # engine.run reads them): the efforts published at the step's end
        dv = data.qvel - v0
        self.efforts_at = (data.actuator_force[idx.yaw_act] - self.kv * dv[idx.yaw_dof],
                           data.actuator_force[idx.pitch_act] - self.kv_p * dv[idx.pitch_dof])
        mujoco.mj_forward(model, data)  # the state at the step's end: kinematics, p
        mujoco.mj_subtreeVel(model, data)
        self.p = data.sensordata[:n].copy()
        self.t += dt
        if on_substep is not None:
            for i in range(1, n_sub):
                on_substep(i * h)
        return self.state()

    def state(self) -> np.ndarray:
        """The planar projection (2n + 4: head, theta_1, yaw angles, their rates), then the
        CM and its velocity in the plane."""
        d, idx, r = self.data, self.idx, self.robot
        b = idx.links[0]
        axis = d.xmat[b].reshape(3, 3)[:2, 0]
        theta = math.atan2(axis[1], axis[0])
        e = np.array([math.cos(theta), math.sin(theta)])
        w = d.cvel[b, 2]
        v_c = d.cvel[b, 3:5] + np.cross(d.cvel[b, :3], d.xipos[b] - d.subtree_com[0])[:2]
        head = d.xipos[b, :2] - r.l * e
        v_head = v_c - r.l * w * np.array([-e[1], e[0]])
        return np.concatenate((head, [theta], d.qpos[idx.yaw_qpos], v_head, [w],
                               d.qvel[idx.yaw_dof], d.subtree_com[0, :2],
                               d.subtree_linvel[0, :2]))

    def pitch_joints(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The pitch hinges' angles and rates (n-1,) now (y is always the latest state)."""
        return (self.data.qpos[self.idx.pitch_qpos].copy(),
                self.data.qvel[self.idx.pitch_dof].copy())

    def cm(self, y: np.ndarray) -> np.ndarray:
        return y[-4:-2]

    def cm_velocity(self, y: np.ndarray) -> np.ndarray:
        return y[-2:]

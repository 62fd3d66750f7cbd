"""One 3D run of a planar `Case` on MuJoCo: the model from `Robot`, the drive of drive.py,
a friction law of friction.py, and the figures of figures.py.

A step k (time t_k = k dt): mj_step1 (kinematics and contacts at t_k), the servo targets at
t_k and the viscous law's gains from the normal forces p of the last constraint solve (step
k-1's, ``p_source='previous'``) or of a first pass of this step (``'second_pass'``), then
mj_step2 (actuation, constraint solve, implicit-fast integration). The servos are position
actuators with implicit damping; the target q_ref + (kv / kp) q_dot_ref makes their torque
kp (q_ref - q) + kv (q_dot_ref - q_dot). The step is at most ModelOptions.dt and a period /
STEPS_PER_PERIOD, shortened to end on t_end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import mujoco
import numpy as np
from snake_model.engine.case import Case
from snake_model.gait.serpenoid import serpenoid
from snake_model.physics.dynamics import base_velocity_at_rest
from snake_model.physics.environments import viscous_coefficients
from snake_model.spec import gait_period

from snake_mujoco.drive import (
    CONTROL_DT,
    LIFT_HEIGHT,
    TRANSITION,
    Lift,
    PitchPlan,
    yaw_references,
)
from snake_mujoco.friction import coulomb_coefficients, cross
from snake_mujoco.model import (
    DT,
    TIMECONST,
    Indices,
    ModelOptions,
    build,
    indices,
    servo_gains,
)

P_SOURCES: tuple[str, ...] = ("previous", "second_pass")
SETTLE = 0.05  # [s] the pose is held at rest on the floor this long before t = 0
# steps per gait period at least: MuJoCo's semi-implicit Euler step lets the horizontal
# momentum drift by O(dt omega^2) (frictionless lateral undulation at omega 20: 0.046 m/s at
# 1 ms, halving with dt), so above omega = 2 pi / (1024 dt) = 6.1 rad/s the step shrinks with
# the period and the drift stays the check case's share of the speed
STEPS_PER_PERIOD = 1024
MAX_STEPS_3D = 2_000_000  # MuJoCo steps one run may take (about 2 minutes)


@dataclass(frozen=True)
class Options3D:
    """How the 3D model runs a case: model, lift, control interval, where p comes from."""

    model: ModelOptions = field(default_factory=ModelOptions)
    lift: Lift = field(default_factory=Lift)
    control_dt: float = CONTROL_DT
    p_source: str = "previous"

    def __post_init__(self) -> None:
        if self.p_source not in P_SOURCES:
            raise ValueError(f"p_source must be one of {', '.join(P_SOURCES)}; "
                             f"got {self.p_source!r}")
        if not (math.isfinite(self.control_dt) and 1e-4 <= self.control_dt <= 0.1):
            raise ValueError(f"control_dt must be in [0.0001, 0.1] s; got {self.control_dt!r}")


def options_from(friction: str = "viscous", dt: float | None = None,
                 timeconst: float | None = None, lift_height: float | None = None,
                 transition: float | None = None, mu: tuple[float, float] | None = None,
                 p_source: str = "previous") -> Options3D:
    """Options3D from optional values (None: the documented default), checked."""
    if friction not in ("viscous", "coulomb"):
        raise ValueError(f"friction must be one of viscous, coulomb; got {friction!r}")
    model = ModelOptions(law=friction, dt=DT if dt is None else dt,
                         timeconst=TIMECONST if timeconst is None else timeconst,
                         mu=None if mu is None else (float(mu[0]), float(mu[1])))
    lift = Lift(h=LIFT_HEIGHT if lift_height is None else lift_height,
                transition=TRANSITION if transition is None else transition)
    return Options3D(model=model, lift=lift, p_source=p_source)


@dataclass
class Run:
    """The raw record of a run: samples at every step start t_k and at t_end."""

    t: np.ndarray
    tau_yaw: np.ndarray
    tau_pitch: np.ndarray
    rate_yaw: np.ndarray
    rate_pitch: np.ndarray
    p: np.ndarray  # (S, n) normal forces of the solve at t_k
    cm: np.ndarray  # (S, 2) horizontal CM
    clearance: np.ndarray  # (S, n) lowest point of each link above the floor
    speed_xy: np.ndarray  # (S, n) horizontal speed of each link's centre
    phi: np.ndarray  # (S, n-1) yaw angles
    phi_ref: np.ndarray  # (S, n-1)
    steps: int
    momentum: np.ndarray  # (S, 2) horizontal linear momentum
    pitch: np.ndarray  # (S, n-1) pitch angles
    pitch_ref: np.ndarray  # (S, n-1)


def quat(yaw: float, tilt: float) -> np.ndarray:
    """Quaternion of R_z(yaw) R_y(tilt)."""
    qz = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
    qy = np.array([math.cos(tilt / 2), 0.0, math.sin(tilt / 2), 0.0])
    out = np.empty(4)
    mujoco.mju_mulQuat(out, qz, qy)
    return out


def initial_state(case: Case, model: mujoco.MjModel, data: mujoco.MjData, idx: Indices,
                  plan: PitchPlan, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The planar engine's initial state (sec V.A: q(0) = [0, 0, alpha, phi(0)], phi_dot(0)
    from eq 54, the base velocity of zero CM velocity and zero angular momentum), with the
    pitch pose of the lift plan at t = 0, at rest on the floor."""
    r = case.robot
    phi, phi_dot, _ = serpenoid(0.0, case.omega, case.alpha, case.T, r.n)
    pitch, pitch_dot, beta = plan.references(np.array([0.0]), phi[None], phi_dot[None])
    z, _ = plan.heights(np.array([0.0]))
    base = place(r, data, idx, case.alpha, phi, phi_dot, pitch[0], beta[0], z[0], radius)
    return base, phi_dot, pitch_dot[0]


def place(r, data: mujoco.MjData, idx: Indices, theta: float, phi: np.ndarray,
          phi_dot: np.ndarray, pitch: np.ndarray, beta: np.ndarray, z: np.ndarray,
          radius: float) -> np.ndarray:
    """Pose the model (q = [0, 0, theta, phi], the pitch angles ``pitch``, link 1's elevation
    beta[0], end-point heights z) at rest; the base velocity (6,) of sec V.A for phi_dot."""
    data.qpos[:] = 0.0
    data.qvel[:] = 0.0
    data.qpos[0:3] = (r.l * math.cos(theta), r.l * math.sin(theta),
                      radius + 0.5 * (z[0] + z[1]))
    data.qpos[3:7] = quat(theta, -beta[0])
    data.qpos[idx.yaw_qpos] = phi
    data.qpos[idx.pitch_qpos] = pitch
    q = np.concatenate(([0.0, 0.0, theta], phi))
    w_dot = base_velocity_at_rest(q, phi_dot, r)  # sec V.A
    v = (w_dot[0] - r.l * math.sin(theta) * w_dot[2], w_dot[1] + r.l * math.cos(theta) * w_dot[2])
    return np.array([v[0], v[1], 0.0, 0.0, 0.0, w_dot[2]])


def settle(model: mujoco.MjModel, data: mujoco.MjData, idx: Indices, dt: float,
           yaw0: np.ndarray, pitch0: np.ndarray, base_vel: np.ndarray, phi_dot0: np.ndarray,
           pitch_dot0: np.ndarray) -> None:
    """The pose held at rest on the floor for SETTLE, then the initial velocities at t = 0."""
    data.ctrl[idx.yaw_act] = yaw0
    data.ctrl[idx.pitch_act] = pitch0
    model.opt.timestep = dt
    for _ in range(math.ceil(SETTLE / dt)):
        mujoco.mj_step(model, data)
        data.qvel[:] = 0.0
    data.qvel[0:6] = base_vel
    data.qvel[idx.yaw_dof] = phi_dot0
    data.qvel[idx.pitch_dof] = pitch_dot0
    data.time = 0.0


def begin_step(model: mujoco.MjModel, data: mujoco.MjData, ctrl: np.ndarray,
               gains: np.ndarray | None, p: np.ndarray, c_xo: float, c_yo: float, l: float,
               second_pass: bool) -> None:
    """mj_step1 at t_k, the servo targets ``ctrl`` and (``gains`` given: the viscous law) the
    viscous wrench of sec V from the normal forces p (or, ``second_pass``, of a first pass
    of this step); mj_step2 completes the step."""
    mujoco.mj_step1(model, data)
    data.ctrl[:ctrl.size] = ctrl
    if gains is not None:
        gains[:] = -np.concatenate(viscous_coefficients(p, c_xo, c_yo, l))  # sec V
        if second_pass:
            _forces(model, data)
            gains[:] = -np.concatenate(viscous_coefficients(data.sensordata[:p.size], c_xo,
                                                            c_yo, l))


def resolved(mopts: ModelOptions, case: Case) -> ModelOptions:
    """The model options with the Coulomb coefficients of the case's environment when the
    law is coulomb and none were given (friction.coulomb_coefficients)."""
    if mopts.law == "coulomb" and mopts.mu is None:
        return replace(mopts, mu=coulomb_coefficients(case.c_xo, case.c_yo))
    return mopts


def _targets(ref: np.ndarray, rate: np.ndarray, kp: np.ndarray, kv: np.ndarray
             ) -> np.ndarray:
    return ref + (kv / kp) * rate


def run(case: Case, opts: Options3D | None = None) -> Run:
    """Integrate ``case`` on MuJoCo over case.t_end (t_end / dt rounded up to whole steps)."""
    opts = opts or Options3D()
    mopts = resolved(opts.model, case)
    robot = case.robot
    model = build(robot, mopts)
    data = mujoco.MjData(model)
    idx = indices(model, robot.n)
    plan = PitchPlan.of(case, opts.lift)
    h = min(mopts.dt, gait_period(case.omega) / STEPS_PER_PERIOD)  # the longest step
    steps = max(1, math.ceil(case.t_end / h - 1e-9))
    if steps > MAX_STEPS_3D:
        raise ValueError(f"this case needs {steps:,} MuJoCo steps, more than {MAX_STEPS_3D:,} "
                         "(a larger dt, fewer periods or a larger omega)")
    dt = case.t_end / steps
    kp, kv = servo_gains(robot, mopts.servo_hz, "yaw")
    kp_p, kv_p = servo_gains(robot, mopts.servo_hz, "pitch")
    times = dt * np.arange(steps + 1)
    yaw = yaw_references(case, times, opts.control_dt)
    pitch, pitch_dot, _ = plan.references(times, yaw[:, 0], yaw[:, 1])
    yaw_ctrl = _targets(yaw[:, 0], yaw[:, 1], kp, kv)
    pitch_ctrl = _targets(pitch, pitch_dot, kp_p, kv_p)
    base_vel, phi_dot0, pitch_dot0 = initial_state(case, model, data, idx, plan, mopts.radius)

    settle(model, data, idx, mopts.dt, yaw[0, 0], pitch[0], base_vel, phi_dot0, pitch_dot0)
    model.opt.timestep = dt
    mujoco.mj_forward(model, data)

    viscous = mopts.law == "viscous"
    n = robot.n
    S = steps + 1
    m = 2 * (n - 1)  # the servos are actuators 0..m-1 (yaw, then pitch), links bodies 1..n
    if not (np.array_equal(idx.yaw_act, np.arange(n - 1))
            and np.array_equal(idx.pitch_act, np.arange(n - 1, m))
            and np.array_equal(idx.links, np.arange(1, n + 1))):
        raise RuntimeError("unexpected actuator or body order in the generated model")
    ctrl = np.concatenate((yaw_ctrl, pitch_ctrl), axis=1)
    gains = model.actuator_biasprm[m:, 2]  # the viscous law's (fx, fy, tz) x links, a view
    xipos, xmat, cvel = (getattr(data, key)[1:n + 1] for key in ("xipos", "xmat", "cvel"))
    sensor = data.sensordata[:n]
    raw = {"pos": np.empty((S, n, 3)), "mat": np.empty((S, n, 9)), "cvel": np.empty((S, n, 6))}
    com = np.empty((S, 3))
    qpos = np.empty((S, model.nq))
    qvel = np.empty((S, model.nv))
    force = np.empty((S, model.nu))
    p_all = np.empty((S, n))
    p = sensor.copy()  # the forward's at t = 0
    for k in range(S):
        # p: the last constraint solve's (step k-1's, or the forward's at t = 0)
        begin_step(model, data, ctrl[k], gains if viscous else None, p, case.c_xo, case.c_yo,
                   robot.l, opts.p_source == "second_pass")
        raw["pos"][k], raw["mat"][k], raw["cvel"][k] = xipos, xmat, cvel
        com[k] = data.subtree_com[0]
        qpos[k], qvel[k] = data.qpos, data.qvel
        if k == S - 1:  # t_end: the forces of this state, no step
            _forces(model, data)
        else:
            mujoco.mj_step2(model, data)
        force[k] = data.actuator_force
        p = p_all[k] = sensor
    raw["axis"] = raw["mat"][:, :, [0, 3, 6]]
    raw["w"], raw["v0"] = raw["cvel"][:, :, :3], raw["cvel"][:, :, 3:]
    vel = raw["v0"] + cross(raw["w"], raw["pos"] - com[:, None, :])
    mass = model.body_mass[1:n + 1]
    seg = robot.l - mopts.radius
    # implicit-fast integrates the servo damping at the new velocity: the torque the step
    # applied is kp (ctrl - q_k) - kv q_dot_{k+1}, actuator_force minus kv (q_dot_{k+1} - q_dot_k)
    force[:-1, idx.yaw_act] -= kv * np.diff(qvel[:, idx.yaw_dof], axis=0)
    force[:-1, idx.pitch_act] -= kv_p * np.diff(qvel[:, idx.pitch_dof], axis=0)
    return Run(t=times, tau_yaw=force[:, idx.yaw_act], tau_pitch=force[:, idx.pitch_act],
               rate_yaw=qvel[:, idx.yaw_dof], rate_pitch=qvel[:, idx.pitch_dof], p=p_all,
               cm=raw["pos"][:, :, :2].mean(axis=1),
               clearance=raw["pos"][:, :, 2] - np.abs(raw["axis"][:, :, 2]) * seg - mopts.radius,
               speed_xy=np.hypot(vel[..., 0], vel[..., 1]), phi=qpos[:, idx.yaw_qpos],
               phi_ref=yaw[:, 0], steps=steps, momentum=np.einsum("j,kjd->kd", mass, vel[..., :2]),
               pitch=qpos[:, idx.pitch_qpos], pitch_ref=pitch)


def _forces(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """The actuator and constraint forces of the current state (mj_step2 without the step)."""
    mujoco.mj_fwdActuation(model, data)
    mujoco.mj_fwdAcceleration(model, data)
    mujoco.mj_fwdConstraint(model, data)
    mujoco.mj_sensorAcc(model, data)

"""The MJCF of the snake, generated from `Robot` (Table I): n capsule links, a yaw and a pitch
hinge at each joint (yaw then pitch, from the front), a free base on the head, a plane floor
and one explicit capsule-plane contact pair per link.

Link i is a body whose frame sits at the link's centre with x along the link, pointing from
its front joint (i-1) to its rear joint (i), as the planar model's e_i = (cos theta_i,
sin theta_i) (eq 5: the link centres are head + l K cos theta). Joint i sits at the front end
of link i+1: a yaw hinge about z, then a pitch hinge about the link's y. A positive yaw
angle is the paper's phi_i (theta_{i+1} = theta_i + phi_i, eq 31); a positive pitch angle
turns the rear link's far end down (MuJoCo's right-hand rotation about y).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from snake_model.physics.robot import Robot

LAWS: tuple[str, ...] = ("viscous", "coulomb", "none")

RADIUS = 0.01  # [m] capsule radius: a 2 cm thick body, about a third of the 6.25 cm link
DT = 1e-3  # [s] MuJoCo's longest time step (engine.STEPS_PER_PERIOD may shorten it)
TIMECONST = 2e-3  # [s] contact time constant (solref[0]); MuJoCo's floor is 2 dt
SERVO_HZ = 50.0  # servo bandwidth [Hz] on each joint (servo_gains; critically damped)
MU_REF_SPEED = 1.0  # [m/s] coulomb: mu = c_o v_ref, the Coulomb law equal to eq sec V at v_ref
NOSLIP = 10  # coulomb: noslip iterations (MuJoCo's remedy for creep of soft friction)


# the viscous law's actuators on each link's site (its centre, frame along the link): force
# along the link, force across it, torque about its normal
VISCOUS: tuple[tuple[str, str], ...] = (("fx", "1 0 0 0 0 0"), ("fy", "0 1 0 0 0 0"),
                                        ("tz", "0 0 0 0 0 1"))


def check_law(law: str) -> str:
    """``law`` if it is one of LAWS, else ValueError naming the option."""
    if law not in LAWS:
        raise ValueError(f"friction must be one of {', '.join(LAWS)}; got {law!r}")
    return law


@dataclass(frozen=True)
class ModelOptions:
    """What the MJCF needs beyond `Robot`; every default is documented in docs/model.md."""

    law: str = "viscous"
    dt: float = DT
    timeconst: float = TIMECONST  # contact softness: solref = (timeconst, 1)
    radius: float = RADIUS
    servo_hz: float = SERVO_HZ
    mu: tuple[float, float] | None = None  # coulomb (along, across); None: from the case
    uniform_floor: bool = True  # the same contact stiffness in force units under every link

    def __post_init__(self) -> None:
        check_law(self.law)
        for name, lo, hi in (("dt", 1e-5, 1e-2), ("timeconst", 1e-5, 1.0),
                             ("servo_hz", 0.1, 1e4)):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and lo <= value <= hi):
                raise ValueError(f"{name} must be in [{lo:g}, {hi:g}]; got {value!r}")
        if not (0.0 < self.radius < 1.0):
            raise ValueError(f"radius must be in (0, 1) m; got {self.radius!r}")
        if self.mu is not None and not (
                len(self.mu) == 2 and all(math.isfinite(v) and 0.0 <= v <= 10.0 for v in self.mu)):
            raise ValueError(f"mu must be two values in [0, 10]; got {self.mu!r}")


def joint_inertias(robot: Robot) -> np.ndarray:
    """(n-1,) the reduced inertia I_f I_r / (I_f + I_r) of the straight body about each joint,
    I_f and I_r the inertias of the links in front of it and behind it about the joint (point
    masses at the link centres plus the rod's J): what a joint's servo turns."""
    n, m, l = robot.n, robot.m, robot.l
    out = np.empty(n - 1)
    for j in range(1, n):
        front = sum(m * ((j - k + 0.5) * 2 * l) ** 2 + robot.J for k in range(1, j + 1))
        rear = sum(m * ((k - j - 0.5) * 2 * l) ** 2 + robot.J for k in range(j + 1, n + 1))
        out[j - 1] = front * rear / (front + rear)
    return out


def servo_gains(robot: Robot, hz: float, kind: str) -> tuple[np.ndarray, np.ndarray]:
    """(kp, kv) (n-1,) of critically damped servos of bandwidth hz, kp = I w^2, kv = 2 I w,
    w = 2 pi hz. Yaw: I the joint's reduced inertia (joint_inertias), so every yaw joint tracks
    alike (one gain for all, a lone link's, left the middle joints 20 times slower than the
    tail's). Pitch: I = m (2 l)^2 / 3, a lone link about its end: a lifted link between two
    grounded ones is all a pitch servo may move, and a larger gain is unstable there at the
    default step."""
    w = 2.0 * math.pi * hz
    if kind == "yaw":
        inertia = joint_inertias(robot)
    elif kind == "pitch":
        inertia = np.full(robot.n - 1, robot.m * (2.0 * robot.l) ** 2 / 3.0)
    else:
        raise ValueError(f"kind must be yaw or pitch; got {kind!r}")
    return inertia * w * w, 2.0 * inertia * w


def mjcf(robot: Robot, opts: ModelOptions) -> str:
    """The MJCF text of the robot under ``opts``."""
    n, m, l, r = robot.n, robot.m, robot.l, opts.radius
    if not r < l:
        raise ValueError(f"radius must be < l = {l:g} m; got {r!r}")
    seg = l - r  # the capsule spans exactly the link's 2 l: neighbours' end contacts never meet
    inertia = f"{m * r * r / 2.0:.17g} {robot.J:.17g} {robot.J:.17g}"  # roll; rod J, Table I
    condim = 3 if opts.law == "coulomb" else 1  # viscous / none: frictionless contacts
    if opts.law == "coulomb" and opts.mu is None:
        raise ValueError("mu must be given for the coulomb law (friction.coulomb_coefficients)")
    mu_x, mu_y = opts.mu if opts.law == "coulomb" else (0.0, 0.0)
    gains = {kind: servo_gains(robot, opts.servo_hz, kind) for kind in ("yaw", "pitch")}
    bodies, close = [], []
    for i in range(1, n + 1):
        if i == 1:
            head = '<freejoint name="base"/>'
            pos = f"{l:.17g} 0 {r:.17g}"
        else:
            head = (f'<joint name="yaw{i - 1}" type="hinge" axis="0 0 1" pos="{-l:.17g} 0 0"/>'
                    f'<joint name="pitch{i - 1}" type="hinge" axis="0 1 0" pos="{-l:.17g} 0 0"/>')
            pos = f"{2.0 * l:.17g} 0 0"
        bodies.append(
            f'<body name="link{i}" pos="{pos}">{head}'
            f'<inertial pos="0 0 0" mass="{m:.17g}" diaginertia="{inertia}"/>'
            f'<geom name="link{i}" type="capsule" fromto="{-seg:.17g} 0 0 {seg:.17g} 0 0" '
            f'size="{r:.17g}" contype="0" conaffinity="0"/>'
            f'<site name="link{i}" type="box" size="{l:.17g} {2 * r:.17g} {2 * r:.17g}"/>')
        close.append("</body>")
    pairs = "".join(
        f'<pair geom1="floor" geom2="link{i}" condim="{condim}" '
        f'friction="{mu_x:.17g} {mu_y:.17g} 0 0 0" solref="{opts.timeconst:.17g} 1"/>'
        for i in range(1, n + 1))
    servos = "".join(
        f'<position name="{kind}{j}" joint="{kind}{j}" kp="{gains[kind][0][j - 1]:.17g}" '
        f'kv="{gains[kind][1][j - 1]:.17g}"/>' for kind in ("yaw", "pitch") for j in range(1, n))
    if opts.law == "viscous":  # eq 12's forces: velocity servos with gains c_x, c_y, c_theta
        servos += "".join(
            f'<general name="{kind}{i}" site="link{i}" gear="{gear}" biastype="affine" '
            'biasprm="0 0 0" gainprm="0"/>'
            for kind, gear in VISCOUS for i in range(1, n + 1))
    # the normal force of each link: its contacts' points lie in its site (the link's box)
    touch = "".join(f'<touch name="p{i}" site="link{i}"/>' for i in range(1, n + 1))
    noslip = NOSLIP if opts.law == "coulomb" else 0
    return (
        f'<mujoco model="snake{n}">'
        f'<option timestep="{opts.dt:.17g}" gravity="0 0 {-robot.g:.17g}" '
        f'integrator="implicitfast" cone="elliptic" solver="Newton" '
        f'noslip_iterations="{noslip}"/>'
        '<worldbody><geom name="floor" type="plane" size="0 0 1" contype="0" conaffinity="0"/>'
        f'{"".join(bodies)}{"".join(close)}</worldbody>'
        f'<contact>{pairs}</contact><actuator>{servos}</actuator>'
        f'<sensor>{touch}</sensor></mujoco>')


def build(robot: Robot, opts: ModelOptions) -> mujoco.MjModel:
    """The compiled model. With ``uniform_floor``, every link's contact has the stiffness of
    the middle link's: MuJoCo scales a contact's softness by its bodies' inverse weight at the
    reference pose (body_invweight0), which makes the floor stiffer under the end links (at rest
    the end links then carried 0.956 m g, their neighbours 1.049 m g)."""
    model = mujoco.MjModel.from_xml_string(mjcf(robot, opts))
    if opts.uniform_floor:
        model.body_invweight0[1:] = model.body_invweight0[1 + robot.n // 2]
    return model


@dataclass(frozen=True)
class Indices:
    """Addresses of the joints in qpos / qvel and of the actuators."""

    yaw_qpos: np.ndarray
    pitch_qpos: np.ndarray
    yaw_dof: np.ndarray
    pitch_dof: np.ndarray
    yaw_act: np.ndarray
    pitch_act: np.ndarray
    links: np.ndarray  # body ids of links 1..n
    geoms: np.ndarray  # geom ids of links 1..n
    viscous: np.ndarray  # (3, n) actuator ids of the viscous law (fx, fy, tz), -1 without it


def indices(model: mujoco.MjModel, n: int) -> Indices:
    """The addresses of the robot's joints, actuators, bodies and geoms in ``model``."""
    def jnt(kind: str, attr: str) -> np.ndarray:
        ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{kind}{j}")
               for j in range(1, n)]
        return np.array([getattr(model, attr)[i] for i in ids], dtype=np.intp)

    def named(obj: int, fmt: str, count: range) -> np.ndarray:
        return np.array([mujoco.mj_name2id(model, obj, fmt.format(j)) for j in count],
                        dtype=np.intp)

    act = mujoco.mjtObj.mjOBJ_ACTUATOR
    return Indices(jnt("yaw", "jnt_qposadr"), jnt("pitch", "jnt_qposadr"),
                   jnt("yaw", "jnt_dofadr"), jnt("pitch", "jnt_dofadr"),
                   named(act, "yaw{}", range(1, n)), named(act, "pitch{}", range(1, n)),
                   named(mujoco.mjtObj.mjOBJ_BODY, "link{}", range(1, n + 1)),
                   named(mujoco.mjtObj.mjOBJ_GEOM, "link{}", range(1, n + 1)),
                   np.array([named(act, kind + "{}", range(1, n + 1)) for kind, _ in VISCOUS]))

"""The robot description (URDF) of a Robot, its joint and frame names, and the link frames of a
state: one definition for the simulator's /tf and joint_states, the viewers and a 3D engine.

No ROS import. Conventions followed:

* REP 103: SI units, right-handed frames, z up. A link's frame sits on its head-side end, x
  along the link towards its tail (the model's link angle theta_i, eq 31), so link i runs
  from x = 0 to x = 2 l of its frame.
* REP 105: ``odom`` is world-fixed; ``base_link`` is rigidly on the body: on the head end of
  link 1, oriented as link 1 (the pose of the simulator's base odometry).
* URDF (ROS urdf/XML spec): ``base_link`` carries no inertia (KDL, robot_state_publisher's
  solver, refuses an inertial root) and holds link_1 by a fixed joint; joint i (1..n-1) is a
  yaw revolute (axis z) ``yaw_i`` from link_i into the massless ``yaw_i_link``, then a pitch
  revolute (axis y) ``pitch_i`` into link_{i+1}, both at x = 2 l of link_i. The joint names
  are those of the JointState messages (:func:`joint_names`).

Each body link: a cylinder of length 2 l and ``radius`` (visual and collision), mass m at its
centre, inertia about the centre: I_yy = I_zz = m (2 l)^2 / 12 (Robot.J, the rod the planar
model uses), I_xx = m r^2 / 2 (the cylinder's own axial moment: a 3D engine needs a positive
definite tensor).
"""

from __future__ import annotations

import math
from xml.sax.saxutils import quoteattr

import numpy as np

from snake_model.physics.robot import Robot

ODOM, BASE_LINK = 'odom', 'base_link'
DEFAULT_LIFT_HEIGHT = 0.02  # [m] a lifted link drawn this high above the ground (TF, views)
YAW_LIMIT, PITCH_LIMIT = math.pi / 2, math.pi / 2  # [rad] joint limits written in the URDF
JOINT_EFFORT, JOINT_VELOCITY = 100.0, 100.0  # [N m], [rad/s] URDF limits (the model has none)


def link_name(i: int) -> str:
    """Body link i (1..n)."""
    return f'link_{i}'


def yaw_joint(i: int) -> str:
    return f'yaw_{i}'


def pitch_joint(i: int) -> str:
    return f'pitch_{i}'


def yaw_link(i: int) -> str:
    """The massless link between yaw joint i and pitch joint i."""
    return f'yaw_{i}_link'


def joint_names(n: int) -> list[str]:
    """The joints of an n-link snake, in JointState order: yaw_1..yaw_{n-1},
    pitch_1..pitch_{n-1}."""
    return [yaw_joint(i) for i in range(1, n)] + [pitch_joint(i) for i in range(1, n)]


def default_radius(robot: Robot) -> float:
    """The body's radius when none is given: 0.4 l (12.5 mm for Table I's links)."""
    return 0.4 * robot.l


def _f(x: float) -> str:
    return repr(float(x))


def _inertial(robot: Robot, r: float) -> str:
    i_axial, i_rod = 0.5 * robot.m * r * r, robot.J
    return (f'    <inertial>\n      <origin xyz="{_f(robot.l)} 0 0" rpy="0 0 0"/>\n'
            f'      <mass value="{_f(robot.m)}"/>\n'
            f'      <inertia ixx="{_f(i_axial)}" ixy="0" ixz="0" iyy="{_f(i_rod)}" iyz="0" '
            f'izz="{_f(i_rod)}"/>\n    </inertial>\n')


def _geometry(tag: str, robot: Robot, r: float, material: bool) -> str:
    # a URDF cylinder lies along its z axis: pitched by pi/2 about y it lies along x
    mat = '      <material name="body"/>\n' if material else ''
    return (f'    <{tag}>\n      <origin xyz="{_f(robot.l)} 0 0" rpy="0 {_f(math.pi / 2)} 0"/>\n'
            f'      <geometry><cylinder radius="{_f(r)}" length="{_f(2 * robot.l)}"/>'
            f'</geometry>\n{mat}    </{tag}>\n')


def _joint(name: str, kind: str, parent: str, child: str, x: float, axis: str = '',
           limit: float = 0.0) -> str:
    out = (f'  <joint name={quoteattr(name)} type="{kind}">\n'
           f'    <parent link={quoteattr(parent)}/>\n    <child link={quoteattr(child)}/>\n'
           f'    <origin xyz="{_f(x)} 0 0" rpy="0 0 0"/>\n')
    if axis:
        out += (f'    <axis xyz="{axis}"/>\n    <limit lower="{_f(-limit)}" upper="{_f(limit)}" '
                f'effort="{_f(JOINT_EFFORT)}" velocity="{_f(JOINT_VELOCITY)}"/>\n')
    return out + '  </joint>\n'


def urdf(robot: Robot, radius: float | None = None, name: str = 'snake',
         frame_prefix: str = '') -> str:
    """The URDF (XML text) of ``robot``: base_link, links link_1..link_n, the fixed joint
    base_link -> link_1 and the yaw and pitch joints of every joint pair (module docstring).
    ``frame_prefix`` goes before every link name (robot_state_publisher's frame_prefix)."""
    r = default_radius(robot) if radius is None else float(radius)
    if not r > 0:
        raise ValueError(f'radius must be > 0; got {radius!r}')
    p, two_l = frame_prefix, 2.0 * robot.l
    parts = [f'<?xml version="1.0"?>\n<robot name={quoteattr(name)}>\n',
             '  <material name="body"><color rgba="0.1 0.6 0.1 1"/></material>\n',
             f'  <link name={quoteattr(p + BASE_LINK)}/>\n']
    for i in range(1, robot.n + 1):
        parts.append(f'  <link name={quoteattr(p + link_name(i))}>\n'
                     + _inertial(robot, r) + _geometry('visual', robot, r, True)
                     + _geometry('collision', robot, r, False) + '  </link>\n')
        if i < robot.n:
            parts.append(f'  <link name={quoteattr(p + yaw_link(i))}/>\n')
    parts.append(_joint('base_joint', 'fixed', p + BASE_LINK, p + link_name(1), 0.0))
    for i in range(1, robot.n):
        parts.append(_joint(yaw_joint(i), 'revolute', p + link_name(i), p + yaw_link(i), two_l,
                            '0 0 1', YAW_LIMIT))
        parts.append(_joint(pitch_joint(i), 'revolute', p + yaw_link(i), p + link_name(i + 1),
                            0.0, '0 1 0', PITCH_LIMIT))
    parts.append('</robot>\n')
    return ''.join(parts)


# ----------------------------------------------------------------- frames of a state (TF)


def static_frames(n: int, prefix: str = '', joints: bool = True) -> list[tuple[str, str]]:
    """(parent, child) of the fixed transforms, all identities: base_link -> link_1 (the fixed
    joint) and, with ``joints``, every pitch joint yaw_i_link -> link_{i+1} (the planar model
    keeps them at 0: they are fixed, so tf_static carries them and tf only the yaw joints)."""
    out = [(prefix + BASE_LINK, prefix + link_name(1))]
    if joints:
        out += [(prefix + yaw_link(i), prefix + link_name(i + 1)) for i in range(1, n)]
    return out


def dynamic_frames(n: int, prefix: str = '') -> list[tuple[str, str]]:
    """(parent, child) of the moving transforms, in :func:`frame_poses` order: odom ->
    base_link, then each yaw joint link_i -> yaw_i_link."""
    out = [(ODOM, prefix + BASE_LINK)]  # odom is world-fixed, shared (REP 105)
    return out + [(prefix + link_name(i), prefix + yaw_link(i)) for i in range(1, n)]


def link_heights(grounded, lift_height: float = DEFAULT_LIFT_HEIGHT) -> np.ndarray:
    """z of each link's frame: 0 grounded, ``lift_height`` lifted (a viewer sees the mask)."""
    return np.where(np.asarray(grounded, dtype=bool), 0.0, float(lift_height))


def frame_poses(x_h: float, y_h: float, theta_1: float, phi, z, l: float) -> np.ndarray:
    """(n, 4) [x, y, z, yaw] of each :func:`dynamic_frames` transform in its parent: odom ->
    base_link at the head (x_h, y_h, z_1) turned theta_1; link_i -> yaw_i_link at x = 2 l
    turned phi_i (the yaw joint) and raised z_{i+1} - z_i, so that link_{i+1}, on the fixed
    pitch joint, sits at z_{i+1}. ``z``: :func:`link_heights`."""
    phi, z = np.asarray(phi, dtype=float), np.asarray(z, dtype=float)
    out = np.zeros((phi.size + 1, 4))
    out[0] = (x_h, y_h, z[0], theta_1)
    out[1:, 0], out[1:, 2], out[1:, 3] = 2.0 * l, np.diff(z), phi
    return out

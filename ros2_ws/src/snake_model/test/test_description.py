"""The URDF generated from a Robot, and the link frames of a state (snake_model.description)."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from snake_model import description as d
from snake_model.physics.kinematics import joint_positions, link_angles
from snake_model.physics.robot import Robot


def _tree(robot: Robot, **kw) -> ET.Element:
    root = ET.fromstring(d.urdf(robot, **kw))
    assert root.tag == 'robot'
    return root


@pytest.mark.parametrize('robot', [Robot(), Robot(n=4, m=0.7, l=0.05), Robot(n=64)])
def test_urdf_parses_with_the_robots_links_joints_and_mass(robot: Robot) -> None:
    root = _tree(robot)
    links = {e.get('name'): e for e in root.findall('link')}
    body = [d.link_name(i) for i in range(1, robot.n + 1)]
    assert set(links) == {d.BASE_LINK, *body, *(d.yaw_link(i) for i in range(1, robot.n))}
    masses = [float(e.find('inertial/mass').get('value')) for e in root.iter('link')
              if e.find('inertial') is not None]
    assert len(masses) == robot.n
    assert sum(masses) == pytest.approx(robot.n * robot.m, rel=1e-12)
    joints = root.findall('joint')
    revolute = [j for j in joints if j.get('type') == 'revolute']
    assert len(revolute) == 2 * (robot.n - 1)
    assert [j.get('name') for j in revolute if j.find('axis').get('xyz') == '0 0 1'] == [
        d.yaw_joint(i) for i in range(1, robot.n)]
    assert sorted(j.get('name') for j in revolute) == sorted(d.joint_names(robot.n))
    # a tree: every link but the root is the child of exactly one joint
    children = [j.find('child').get('link') for j in joints]
    assert sorted(children) == sorted(set(links) - {d.BASE_LINK})
    for name in body:
        e = links[name]
        for tag in ('visual', 'collision'):
            cyl = e.find(f'{tag}/geometry/cylinder')
            assert float(cyl.get('length')) == pytest.approx(2 * robot.l)
        inertia = e.find('inertial/inertia')
        assert float(inertia.get('izz')) == pytest.approx(robot.J)  # the model's rod
        assert float(inertia.get('iyy')) == pytest.approx(robot.J)
        assert float(inertia.get('ixx')) > 0


def test_joint_names_match_the_joint_states() -> None:
    from snake_ros_common.message_fields import joint_names
    assert joint_names(16) == d.joint_names(16)
    assert d.joint_names(3) == ['yaw_1', 'yaw_2', 'pitch_1', 'pitch_2']


def test_frame_prefix_and_radius() -> None:
    root = _tree(Robot(n=4), frame_prefix='s1/', radius=0.02)
    assert all(e.get('name').startswith('s1/') for e in root.findall('link'))
    assert {float(c.get('radius')) for c in root.iter('cylinder')} == {0.02}
    with pytest.raises(ValueError, match='radius'):
        d.urdf(Robot(), radius=0.0)


def _compose(edges: dict[str, tuple[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """Each frame's [x, y, z, yaw] in odom, chaining the planar transforms {child: (parent,
    pose in the parent)}."""
    world = {d.ODOM: np.zeros(4)}

    def pose(frame: str) -> np.ndarray:
        if frame not in world:
            parent, (x, y, z, yaw) = edges[frame]
            px, py, pz, pyaw = pose(parent)
            c, s = math.cos(pyaw), math.sin(pyaw)
            world[frame] = np.array([px + c * x - s * y, py + s * x + c * y, pz + z, pyaw + yaw])
        return world[frame]

    for f in edges:
        pose(f)
    return world


def test_frames_of_a_state_follow_the_kinematics() -> None:
    rng = np.random.default_rng(3)
    robot = Robot(n=7)
    phi, theta_1 = rng.uniform(-1, 1, robot.n - 1), 0.4
    grounded = rng.random(robot.n) < 0.5
    z = d.link_heights(grounded, 0.03)
    frames = d.dynamic_frames(robot.n)
    poses = d.frame_poses(1.5, -2.0, theta_1, phi, z, robot.l)
    static = d.static_frames(robot.n)  # identities
    edges = {c: (p, np.zeros(4)) for p, c in static}
    edges.update({c: (p, pose) for (p, c), pose in zip(frames, poses, strict=True)})
    assert len(edges) == len(static) + len(frames)  # a tree: one parent per frame
    world = _compose(edges)
    xs, ys = joint_positions(1.5, -2.0, link_angles(theta_1, phi), robot.l)
    theta = link_angles(theta_1, phi)
    for i in range(1, robot.n + 1):
        f = world[d.link_name(i)]
        assert f[:2] == pytest.approx([xs[i - 1], ys[i - 1]], abs=1e-12)  # head-side end
        assert f[3] == pytest.approx(theta[i - 1], abs=1e-12)
        assert f[2] == pytest.approx(0.0 if grounded[i - 1] else 0.03)
    root = _tree(robot)
    urdf_edges = {j.find('child').get('link'): j.find('parent').get('link')
                  for j in root.findall('joint')}
    assert {c: p for c, (p, _) in edges.items() if p != d.ODOM} == urdf_edges  # its tree
    assert len(frames) == robot.n and len(static) == robot.n
    assert d.static_frames(robot.n, joints=False) == [(d.BASE_LINK, d.link_name(1))]

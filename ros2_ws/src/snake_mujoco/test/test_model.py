"""The generated MJCF is the robot of Table I: masses, inertias, link length, joint order,
contact frames along the links, and the floor carries the weight."""

import mujoco
import numpy as np
import pytest
from snake_model.physics.robot import Robot
from snake_mujoco.model import ModelOptions, build, indices, mjcf
from snake_mujoco.rest import rest

ROBOT = Robot()


def _forward(robot: Robot, opts: ModelOptions) -> tuple[mujoco.MjModel, mujoco.MjData]:
    model = build(robot, opts)
    data = mujoco.MjData(model)
    data.qpos[2] = opts.radius
    mujoco.mj_forward(model, data)
    return model, data


@pytest.mark.parametrize("n", [4, 16, 64])
def test_mass_inertia_length(n: int) -> None:
    robot = Robot(n=n)
    model, data = _forward(robot, ModelOptions())
    idx = indices(model, n)
    assert model.body_mass[idx.links].sum() == pytest.approx(n * robot.m, rel=1e-12)
    # the rod's inertia about the vertical through the link's centre (Table I)
    assert np.allclose(model.body_inertia[idx.links, 2], robot.m * (2 * robot.l) ** 2 / 12)
    # neighbouring centres 2 l apart on a straight body, the whole body n 2 l long
    gaps = np.linalg.norm(np.diff(data.xipos[idx.links], axis=0), axis=1)
    assert np.allclose(gaps, 2 * robot.l, rtol=1e-12)
    assert model.nv == 6 + 2 * (n - 1) and model.npair == n
    assert model.nu == 2 * (n - 1) + 3 * n  # yaw, pitch servos; the viscous law's three a link


def test_yaw_then_pitch_from_the_front() -> None:
    model, _ = _forward(ROBOT, ModelOptions())
    for j in range(1, ROBOT.n):
        yaw = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"yaw{j}")
        pitch = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"pitch{j}")
        assert model.jnt_bodyid[yaw] == model.jnt_bodyid[pitch]  # both on link j + 1
        assert yaw < pitch  # applied first: the outer joint
        assert np.allclose(model.jnt_axis[yaw], [0, 0, 1])
        assert np.allclose(model.jnt_axis[pitch], [0, 1, 0])


def test_positive_yaw_is_the_papers_phi() -> None:
    """theta_{i+1} = theta_i + phi_i (eq 31): a positive yaw turns the next link to the left."""
    model = build(ROBOT, ModelOptions())
    data = mujoco.MjData(model)
    idx = indices(model, ROBOT.n)
    data.qpos[2] = 0.01
    data.qpos[idx.yaw_qpos[0]] = 0.3
    mujoco.mj_forward(model, data)
    ax = data.xmat[idx.links[1]].reshape(3, 3)[:, 0]
    assert np.arctan2(ax[1], ax[0]) == pytest.approx(0.3)


@pytest.mark.parametrize("theta", [0.0, 0.7, -2.0])
def test_contact_frames_along_the_links(theta: float) -> None:
    """Capsule-plane: the normal is vertical, the first tangent along the link's axis."""
    model = build(ROBOT, ModelOptions(law="coulomb", mu=(0.1, 0.3)))
    data = mujoco.MjData(model)
    idx = indices(model, ROBOT.n)
    data.qpos[2] = 0.01 - 1e-5
    data.qpos[3:7] = [np.cos(theta / 2), 0, 0, np.sin(theta / 2)]
    data.qpos[idx.yaw_qpos] = 0.2 * np.sin(np.arange(ROBOT.n - 1))
    mujoco.mj_forward(model, data)
    assert data.ncon == 2 * ROBOT.n  # one contact at each end of each capsule
    for c in data.contact:
        frame = np.asarray(c.frame).reshape(3, 3)
        link_axis = data.xmat[model.geom_bodyid[c.geom2]].reshape(3, 3)[:, 0]
        assert np.allclose(frame[0], [0, 0, 1], atol=1e-12)
        assert abs(frame[1] @ link_axis) == pytest.approx(1.0, abs=1e-12)
        assert c.dim == 3
    assert (np.asarray(model.pair_friction)[:, :2] == [0.1, 0.3]).all()


def test_mjcf_is_generated_from_robot() -> None:
    assert mjcf(Robot(n=5, m=1.0, l=0.1), ModelOptions()) != mjcf(ROBOT, ModelOptions())
    with pytest.raises(ValueError, match="radius"):
        mjcf(Robot(l=0.005), ModelOptions())


@pytest.mark.parametrize("n", [4, 16, 33])
def test_rest_straight_carries_the_weight_evenly(n: int) -> None:
    """At rest on the floor the normal forces sum to n m g, m g under each link (a uniform
    floor); tolerance 1e-6 of the weight, reached after 1 s of settling."""
    robot = Robot(n=n)
    r = rest(robot, np.zeros(n - 1), np.ones(n, dtype=bool))
    assert r.p.sum() == pytest.approx(robot.weight, rel=1e-6)
    assert np.allclose(r.p, robot.m * robot.g, rtol=1e-5)


def test_floor_stiffness_depends_on_mujocos_inverse_weights() -> None:
    """Without uniform_floor MuJoCo's softness scales with each body's inverse weight: the end
    links carry less than m g, their neighbours more; the sum is still n m g."""
    r = rest(ROBOT, np.zeros(ROBOT.n - 1), np.ones(ROBOT.n, dtype=bool),
             ModelOptions(law="none", uniform_floor=False))
    mg = ROBOT.m * ROBOT.g
    assert r.p.sum() == pytest.approx(ROBOT.weight, rel=1e-6)
    assert r.p[0] < 0.97 * mg and r.p[1] > 1.03 * mg

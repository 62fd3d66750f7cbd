"""Dynamics (eqs 10-32) and computed torque (eqs 43-52) against laws that must hold."""

import numpy as np
import pytest
from snake_model.physics.dynamics import (
    base_velocity_at_rest,
    computed_torque,
    equations_of_motion,
    kinetic_energy,
)
from snake_model.physics.kinematics import link_angles, link_positions, link_rates
from snake_model.physics.robot import Robot

RNG = np.random.default_rng(7)


def random_state(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    n = robot.n
    q = np.concatenate((RNG.normal(size=3), RNG.uniform(-1.2, 1.2, n - 1)))
    q_dot = RNG.normal(size=n + 2)
    return q, q_dot


def link_kinematics(q, q_dot, q_ddot, robot):
    """Link velocities and accelerations worked out by hand from eq 3, independent of eq 32."""
    n, l = robot.n, robot.l
    theta = link_angles(q[2], q[3:])
    th_d = link_rates(q_dot[2], q_dot[3:])
    th_dd = link_rates(q_ddot[2], q_ddot[3:])
    K = 2.0 * np.tril(np.ones((n, n)), -1) + np.eye(n)
    c, s = np.cos(theta), np.sin(theta)
    xd = q_dot[0] - l * K @ (s * th_d)
    yd = q_dot[1] + l * K @ (c * th_d)
    xdd = q_ddot[0] - l * K @ (c * th_d**2 + s * th_dd)
    ydd = q_ddot[1] + l * K @ (-s * th_d**2 + c * th_dd)
    return theta, th_d, th_dd, xd, yd, xdd, ydd


@pytest.mark.parametrize("n", [4, 16, 64])
def test_inertia_symmetric_positive_definite(n):
    robot = Robot(n=n)
    for _ in range(5):
        q, q_dot = random_state(robot)
        zeros = np.zeros(n)
        H, _, _ = equations_of_motion(q, q_dot, zeros, zeros, zeros, robot)
        assert np.allclose(H, H.T, atol=1e-14)
        assert np.linalg.eigvalsh(H).min() > 0.0


@pytest.mark.parametrize("n", [4, 16])
def test_kinetic_energy_matches_link_sum(n):
    robot = Robot(n=n)
    q, q_dot = random_state(robot)
    zeros = np.zeros(n)
    H, _, _ = equations_of_motion(q, q_dot, zeros, zeros, zeros, robot)
    _, th_d, _, xd, yd, _, _ = link_kinematics(q, q_dot, np.zeros(n + 2), robot)
    T_links = 0.5 * robot.m * (xd @ xd + yd @ yd) + 0.5 * robot.J * th_d @ th_d
    assert kinetic_energy(H, q_dot) == pytest.approx(T_links, rel=1e-12)


@pytest.mark.parametrize("n", [4, 16, 40])
def test_power_balance(n):
    """Yaw power = friction dissipation + dT/dt, at any state and any commanded phi_ddot."""
    robot = Robot(n=n)
    for _ in range(10):
        q, q_dot = random_state(robot)
        c_x, c_y = RNG.uniform(0, 2, n), RNG.uniform(0, 5, n)
        c_th = RNG.uniform(0, 1e-3, n)
        c_x[RNG.random(n) < 0.3] = 0.0  # some lifted links
        u = RNG.normal(size=n - 1)
        H, W_vec, C_vec = equations_of_motion(q, q_dot, c_x, c_y, c_th, robot)
        tau, w_ddot = computed_torque(H, W_vec, C_vec, u)
        q_ddot = np.concatenate((w_ddot, u))
        theta, th_d, th_dd, xd, yd, xdd, ydd = link_kinematics(q, q_dot, q_ddot, robot)
        dT = robot.m * (xd @ xdd + yd @ ydd) + robot.J * th_d @ th_dd
        v_par = np.cos(theta) * xd + np.sin(theta) * yd
        v_perp = -np.sin(theta) * xd + np.cos(theta) * yd
        dissipation = np.sum(c_x * v_par**2 + c_y * v_perp**2 + c_th * th_d**2)
        power = tau @ q_dot[3:]
        scale = abs(power) + abs(dT) + dissipation
        assert abs(power - dissipation - dT) < 1e-6 * scale


def test_computed_torque_satisfies_equations_of_motion():
    robot = Robot(n=10)
    q, q_dot = random_state(robot)
    c = RNG.uniform(0.1, 1.0, (3, robot.n))
    u = RNG.normal(size=robot.n - 1)
    H, W_vec, C_vec = equations_of_motion(q, q_dot, *c, robot)
    tau, w_ddot = computed_torque(H, W_vec, C_vec, u)
    q_ddot = np.concatenate((w_ddot, u))
    E_tau = np.concatenate((np.zeros(3), tau))
    assert np.allclose(H @ q_ddot + W_vec + C_vec, E_tau, atol=1e-12)  # eq 32
    calH = H[3:, 3:] - H[3:, :3] @ np.linalg.solve(H[:3, :3], H[:3, 3:])  # eq 49
    h = W_vec + C_vec
    tau50 = calH @ u + h[3:] - H[3:, :3] @ np.linalg.solve(H[:3, :3], h[:3])  # eq 50
    assert np.allclose(tau, tau50, atol=1e-12)


def test_friction_force_on_a_sliding_straight_body():
    """A straight body on the x axis sliding sideways at v feels -sum(c_y) v, by hand."""
    robot = Robot(n=6)
    q = np.zeros(robot.n + 2)
    q_dot = np.zeros(robot.n + 2)
    q_dot[1] = 0.3  # y_h velocity: perpendicular to every link
    c_y = np.full(robot.n, 0.7)
    H, W_vec, C_vec = equations_of_motion(q, q_dot, np.full(robot.n, 0.1), c_y,
                                          np.zeros(robot.n),
                                      robot)
    force = C_vec
    assert force[0] == pytest.approx(0.0, abs=1e-15)
    assert force[1] == pytest.approx(robot.n * 0.7 * 0.3, rel=1e-14)
    assert H[0, 0] == pytest.approx(robot.total_mass, rel=1e-14)


def test_initial_base_velocity_gives_zero_momentum():
    robot = Robot(n=16)
    q, q_dot = random_state(robot)
    q_dot[:3] = base_velocity_at_rest(q, q_dot[3:], robot)
    _, th_d, _, xd, yd, _, _ = link_kinematics(q, q_dot, np.zeros(robot.n + 2), robot)
    x, y = link_positions(q[0], q[1], link_angles(q[2], q[3:]), robot.l)
    assert abs(xd.sum()) < 1e-12 and abs(yd.sum()) < 1e-12
    L = robot.m * np.sum((x - x.mean()) * yd - (y - y.mean()) * xd) + robot.J * th_d.sum()
    assert abs(L) < 1e-12


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"n": 3}, r"links must be an integer in \[4, 64\]"), ({"n": 65}, "links"),
     ({"m": 0.0}, "m must be > 0"), ({"l": -1.0}, "l must be > 0")],
)
def test_robot_rejects_bad_parameters(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Robot(**kwargs)


def test_friction_matches_the_matrix_of_eq_14():
    """Cbar qbar_dot equals the paper's matrix form J_xy^T [[...]] J_xy + C_rot applied to
    qbar_dot, and Cbar (the map's Jacobian) is symmetric positive semi-definite."""
    from snake_model.physics.dynamics import friction_bar
    from snake_model.physics.kinematics import link_jacobians
    n = 7
    theta = RNG.uniform(-2, 2, n)
    J_x, J_y = link_jacobians(theta, 0.05)  # the reference matrices (eq 9)
    c_x, c_y, c_th = RNG.uniform(0, 1, n), RNG.uniform(0, 3, n), RNG.uniform(0, 0.1, n)
    C, S = np.diag(np.cos(theta)), np.diag(np.sin(theta))
    Cx, Cy = np.diag(c_x), np.diag(c_y)
    block = np.block([[Cx @ C @ C + Cy @ S @ S, (Cx - Cy) @ S @ C],
                      [(Cx - Cy) @ S @ C, Cx @ S @ S + Cy @ C @ C]])
    J_xy = np.vstack((J_x, J_y))  # eq 16
    C_bar = J_xy.T @ block @ J_xy  # eq 14
    C_bar[2:, 2:] += np.diag(c_th)  # eq 15
    columns = np.array([friction_bar(theta, 0.05, c_x, c_y, c_th, e)
                        for e in np.eye(n + 2)]).T
    assert np.allclose(columns, C_bar, atol=1e-14)
    assert np.allclose(C_bar, C_bar.T, atol=1e-14)
    assert np.linalg.eigvalsh(C_bar).min() > -1e-12

"""Planar dynamics with anisotropic viscous friction (paper eqs 10-32) and the
computed-torque yaw control (eqs 43-52).

Coordinates: qbar = [x_h, y_h, theta_1..theta_n] (eq 30), q = [x_h, y_h, theta_1, phi_1..phi_{n-1}]
(eq 32), w = q[:3] the base, phi = q[3:] the yaw joints. Every function also takes a stack of
states with leading batch dimensions (..., n+2), for several environments integrated together.
"""

from functools import lru_cache

import numpy as np

from snake_sim.kinematics import J_phi_theta, K_matrix, link_angles, link_jacobians
from snake_sim.robot import Robot


@lru_cache(maxsize=64)
def J_q_qbar(n: int) -> np.ndarray:
    """J_qqbar = blockdiag(I_2, J_phi_theta) of eq 31: qbar = J_qqbar q."""
    J = np.zeros((n + 2, n + 2))
    J[:2, :2] = np.eye(2)
    J[2:, 2:] = J_phi_theta(n)
    J.setflags(write=False)
    return J


def _t(A: np.ndarray) -> np.ndarray:
    """Transpose of the last two axes."""
    return np.swapaxes(A, -1, -2)


def inertia_bar(J_x: np.ndarray, J_y: np.ndarray, robot: Robot) -> np.ndarray:
    """Hbar of eq 11 (M = m I, J = robot.J I)."""
    H = robot.m * (_t(J_x) @ J_x + _t(J_y) @ J_y)  # eq 11
    H[..., 2:, 2:] += robot.J * np.eye(robot.n)  # Jbar
    return H


def coriolis_bar(theta: np.ndarray, J_x: np.ndarray, J_y: np.ndarray, robot: Robot) -> np.ndarray:
    """Wbar of eq 30, with script-J_x, script-J_y of eq 22."""
    lK = robot.l * K_matrix(robot.n)
    Jc_x = -lK * np.cos(theta)[..., None, :]  # eq 22 (theta columns; x_h, y_h columns are zero)
    Jc_y = -lK * np.sin(theta)[..., None, :]
    W = np.zeros(theta.shape[:-1] + (robot.n + 2, robot.n + 2))
    W[..., 2:] = robot.m * (_t(J_x) @ Jc_x + _t(J_y) @ Jc_y)  # eq 30
    return W


def dissipation_bar(
    theta: np.ndarray,
    J_x: np.ndarray,
    J_y: np.ndarray,
    c_x: np.ndarray,
    c_y: np.ndarray,
    c_theta: np.ndarray,
) -> np.ndarray:
    """Cbar = C_tr + C_rot of eqs 13-18 (per-link viscous friction in the link frame, eq 12)."""
    c, s = np.cos(theta), np.sin(theta)
    cxx = c_x * c**2 + c_y * s**2  # eq 14, the 2x2 block of link frame friction in the world frame
    cxy = (c_x - c_y) * s * c
    cyy = c_x * s**2 + c_y * c**2
    JxT, JyT = _t(J_x), _t(J_y)
    C = (
        JxT @ (cxx[..., None] * J_x)
        + JxT @ (cxy[..., None] * J_y)
        + JyT @ (cxy[..., None] * J_x)
        + JyT @ (cyy[..., None] * J_y)
    )  # eq 14
    C[..., 2:, 2:] += c_theta[..., None] * np.eye(c_theta.shape[-1])  # eq 15
    return C


def equations_of_motion(
    q: np.ndarray,
    q_dot: np.ndarray,
    c_x: np.ndarray,
    c_y: np.ndarray,
    c_theta: np.ndarray,
    robot: Robot,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """H, the Coriolis-centrifugal vector and C of eq 32: H q_ddot + W_vec + C q_dot = E tau."""
    n = robot.n
    theta = link_angles(q[..., 2], q[..., 3:])
    J_x, J_y = link_jacobians(theta, robot.l)
    Jq = J_q_qbar(n)
    qbar_dot = q_dot @ Jq.T  # eq 31
    H = Jq.T @ inertia_bar(J_x, J_y, robot) @ Jq  # eq 32
    W_bar = coriolis_bar(theta, J_x, J_y, robot)
    W_vec = (W_bar @ (qbar_dot**2)[..., None])[..., 0] @ Jq  # eq 32: W diag(.) .
    C = Jq.T @ dissipation_bar(theta, J_x, J_y, c_x, c_y, c_theta) @ Jq  # eq 32
    return H, W_vec, C


def computed_torque(
    H: np.ndarray, W_vec: np.ndarray, C_vec: np.ndarray, u: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Yaw torques tau that give phi_ddot = u exactly, and the resulting base acceleration.

    Returns (tau, w_ddot). tau equals eq 50, tau = calH u + W_2 + C_2 - H_21 H_11^-1 (W_1 + C_1);
    it is evaluated as eq 44 with w_ddot from eq 48, which is the same expression.
    """
    h = W_vec + C_vec
    rhs = (H[..., :3, 3:] @ u[..., None])[..., 0] + h[..., :3]
    w_ddot = -np.linalg.solve(H[..., :3, :3], rhs[..., None])[..., 0]  # eq 48 (= eq 51, 52)
    tau = (H[..., 3:, :3] @ w_ddot[..., None] + H[..., 3:, 3:] @ u[..., None])[..., 0] \
        + h[..., 3:]  # eq 44 -> eq 50
    return tau, w_ddot


def base_velocity_at_rest(q: np.ndarray, phi_dot: np.ndarray, robot: Robot) -> np.ndarray:
    """w_dot that makes the CM velocity and the total angular momentum zero (sec V.A).

    The first three rows of H q_dot are the linear momentum and the angular momentum about the
    head; with zero linear momentum the latter is the angular momentum about any point.
    """
    zeros = np.zeros(robot.n)
    H, _, _ = equations_of_motion(q, np.zeros(robot.n + 2), zeros, zeros, zeros, robot)
    return -np.linalg.solve(H[:3, :3], H[:3, 3:] @ phi_dot)


def kinetic_energy(H: np.ndarray, q_dot: np.ndarray) -> float:
    """T of eq 10."""
    return 0.5 * float(q_dot @ H @ q_dot)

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


def coriolis_bar(
    theta: np.ndarray, theta_dot: np.ndarray, J_x: np.ndarray, J_y: np.ndarray, robot: Robot
) -> np.ndarray:
    """Wbar diag(qbar_dot) qbar_dot of eq 30, with script-J_x, script-J_y of eq 22.

    script-J diag(qbar_dot) qbar_dot = -l K (cos(theta) theta_dot^2) (and sin for y): the
    centripetal accelerations of the link centres; Wbar maps them back through J^T M.
    """
    lK = robot.l * K_matrix(robot.n)
    w2 = theta_dot**2
    a_x = -(np.cos(theta) * w2) @ lK.T  # eq 22: script-J_x diag(qbar_dot) qbar_dot
    a_y = -(np.sin(theta) * w2) @ lK.T  # eq 22: script-J_y diag(qbar_dot) qbar_dot
    return robot.m * ((a_x[..., None, :] @ J_x)[..., 0, :]
                      + (a_y[..., None, :] @ J_y)[..., 0, :])  # eq 30: J^T M script-J ...


def friction_bar(
    theta: np.ndarray,
    J_x: np.ndarray,
    J_y: np.ndarray,
    c_x: np.ndarray,
    c_y: np.ndarray,
    c_theta: np.ndarray,
    qbar_dot: np.ndarray,
) -> np.ndarray:
    """Cbar qbar_dot = dR/dqbar_dot (eq 29) of the dissipation function of eqs 12-18.

    Each link's centre velocity is turned into its own frame (x^i along the link), damped by
    c_x,i and c_y,i there (eq 12), and mapped back with J^T (eq 14); plus c_theta,i (eq 15).
    Cbar itself is the Jacobian of this map with respect to qbar_dot.
    """
    c, s = np.cos(theta), np.sin(theta)
    x_dot = (J_x @ qbar_dot[..., None])[..., 0]  # eq 8
    y_dot = (J_y @ qbar_dot[..., None])[..., 0]
    f_par = c_x * (c * x_dot + s * y_dot)  # eq 12: diag(c_x, c_y) (G_R_i)^T x_dot_i
    f_perp = c_y * (-s * x_dot + c * y_dot)
    F_x, F_y = c * f_par - s * f_perp, s * f_par + c * f_perp  # back to the world: G_R_i
    out = (F_x[..., None, :] @ J_x)[..., 0, :] + (F_y[..., None, :] @ J_y)[..., 0, :]  # eq 14
    out[..., 2:] += c_theta * qbar_dot[..., 2:]  # eq 15
    return out


def equations_of_motion(
    q: np.ndarray,
    q_dot: np.ndarray,
    c_x: np.ndarray,
    c_y: np.ndarray,
    c_theta: np.ndarray,
    robot: Robot,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """H, W diag(J q_dot) J q_dot and C q_dot of eq 32: H q_ddot + W_vec + C_vec = E tau."""
    n = robot.n
    theta = link_angles(q[..., 2], q[..., 3:])
    J_x, J_y = link_jacobians(theta, robot.l)
    Jq = J_q_qbar(n)
    qbar_dot = q_dot @ Jq.T  # eq 31
    H = Jq.T @ inertia_bar(J_x, J_y, robot) @ Jq  # eq 32: H = J^T Hbar J
    W_vec = coriolis_bar(theta, qbar_dot[..., 2:], J_x, J_y, robot) @ Jq  # eq 32: W = J^T Wbar
    C_vec = friction_bar(theta, J_x, J_y, c_x, c_y, c_theta, qbar_dot) @ Jq  # eq 32: J^T Cbar J
    return H, W_vec, C_vec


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
    theta = link_angles(q[2], q[3:])
    Jq = J_q_qbar(robot.n)
    H = Jq.T @ inertia_bar(*link_jacobians(theta, robot.l), robot) @ Jq
    return -np.linalg.solve(H[:3, :3], H[:3, 3:] @ phi_dot)


def kinetic_energy(H: np.ndarray, q_dot: np.ndarray) -> float:
    """T of eq 10."""
    return 0.5 * float(q_dot @ H @ q_dot)

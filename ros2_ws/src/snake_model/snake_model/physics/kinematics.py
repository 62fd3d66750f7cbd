"""Planar kinematics of the snake: link angles, positions and Jacobians (paper eqs 3-9, 22, 31)."""

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=64)
def K_matrix(n: int) -> np.ndarray:
    """K of eq 6: 1 on the diagonal, 2 below it."""
    K = 2.0 * np.tril(np.ones((n, n)), -1) + np.eye(n)  # eq 6
    K.setflags(write=False)
    return K


@lru_cache(maxsize=64)
def J_phi_theta(n: int) -> np.ndarray:
    """J_phi_theta of eq 31: theta = J_phi_theta [theta_1, phi]."""
    J = np.tril(np.ones((n, n)))  # eq 31
    J.setflags(write=False)
    return J


@lru_cache(maxsize=64)
def J_q_qbar(n: int) -> np.ndarray:
    """J_qqbar = blockdiag(I_2, J_phi_theta) of eq 31: qbar = J_qqbar q."""
    J = np.zeros((n + 2, n + 2))
    J[:2, :2] = np.eye(2)
    J[2:, 2:] = J_phi_theta(n)
    J.setflags(write=False)
    return J


def link_angles(theta_1: float | np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Absolute link orientations theta (..., n) from theta_1 (...) and phi (..., n-1) (eq 31)."""
    phi = np.asarray(phi)
    zero = np.zeros(phi.shape[:-1] + (1,))
    theta_1 = np.asarray(theta_1)[..., None]
    return theta_1 + np.concatenate((zero, np.cumsum(phi, axis=-1)), axis=-1)  # eq 31


def link_rates(theta_1_dot: float | np.ndarray, phi_dot: np.ndarray) -> np.ndarray:
    """theta_dot (n,) from theta_1_dot and phi_dot (eq 31, differentiated)."""
    return link_angles(theta_1_dot, phi_dot)


def link_positions(
    x_h: float, y_h: float, theta: np.ndarray, l: float
) -> tuple[np.ndarray, np.ndarray]:
    """Centres of the links (eq 5)."""
    K = K_matrix(theta.size)
    return x_h + l * (K @ np.cos(theta)), y_h + l * (K @ np.sin(theta))  # eq 5


def joint_positions(
    x_h: float, y_h: float, theta: np.ndarray, l: float
) -> tuple[np.ndarray, np.ndarray]:
    """Head, the n-1 joints and the tail: the n+1 link end points."""
    x = x_h + 2.0 * l * np.concatenate(([0.0], np.cumsum(np.cos(theta))))
    y = y_h + 2.0 * l * np.concatenate(([0.0], np.cumsum(np.sin(theta))))
    return x, y


def link_jacobians(theta: np.ndarray, l: float) -> tuple[np.ndarray, np.ndarray]:
    """J_qbar_x and J_qbar_y of eq 9: x_dot = J_x qbar_dot, y_dot = J_y qbar_dot.

    theta may carry leading batch dimensions (..., n); the Jacobians are then (..., n, n+2).
    """
    n = theta.shape[-1]
    lK = l * K_matrix(n)
    J_x = np.zeros(theta.shape + (n + 2,))
    J_y = np.zeros(theta.shape + (n + 2,))
    J_x[..., 0] = 1.0
    J_y[..., 1] = 1.0
    J_x[..., 2:] = -lK * np.sin(theta)[..., None, :]  # eq 9: -l K S_theta
    J_y[..., 2:] = lK * np.cos(theta)[..., None, :]  # eq 9: l K C_theta
    return J_x, J_y


@lru_cache(maxsize=64)
def K_mean(n: int) -> np.ndarray:
    """The column means of K (eq 6): the mean of the link centres of eq 5 is
    x_h + l K_mean . cos(theta)."""
    k = K_matrix(n).mean(axis=0)
    k.setflags(write=False)
    return k


def center_of_mass(x_h: float, y_h: float, theta: np.ndarray, l: float) -> np.ndarray:
    """CM of the robot: the mean of the link centres of eq 5 (equal link masses)."""
    k = K_mean(theta.size)
    return np.array([x_h + l * (k @ np.cos(theta)), y_h + l * (k @ np.sin(theta))])  # eq 5


def center_of_mass_velocity(x_h_dot: float, y_h_dot: float, theta: np.ndarray,
                            theta_dot: np.ndarray, l: float) -> np.ndarray:
    """d CM/dt: eq 5 differentiated in time, averaged over the links."""
    k = K_mean(theta.size)
    return np.array([x_h_dot - l * (k @ (np.sin(theta) * theta_dot)),
                     y_h_dot + l * (k @ (np.cos(theta) * theta_dot))])  # eq 5, d/dt

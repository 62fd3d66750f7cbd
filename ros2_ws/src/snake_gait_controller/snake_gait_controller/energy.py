"""DC-motor energy model (paper eqs 41-42) and the energy efficiency (eq 56)."""

import numpy as np

GAMMA_YAW = 4.6e4  # heat-loss coefficient of the yaw motors [Ohm (A/Nm)^2], sec V.C
R_YAW = 76.0  # gear reduction ratio of the yaw motors
GAMMA_PITCH = 8.1e2  # heat-loss coefficient of the pitch motors [Ohm (A/Nm)^2]
R_PITCH = 51.0  # gear reduction ratio of the pitch motors


def motor_power(tau: np.ndarray, omega: np.ndarray, gamma: float, r_m: float) -> np.ndarray:
    """Integrand of eq 41 for joint torques tau and joint rates omega.

    The motor torque is tau / r_m and its speed r_m omega, so the mechanical term is the joint's
    own tau omega (negative work is not stored) and the heat term gamma tau^2 / r_m^2.
    """
    return np.maximum(tau * omega, 0.0) + gamma / r_m**2 * tau**2  # eq 41


def yaw_power(tau: np.ndarray, phi_dot: np.ndarray) -> np.ndarray:
    """Power drawn by each yaw motor (eq 41 with gamma_yaw, r_yaw)."""
    return motor_power(tau, phi_dot, GAMMA_YAW, R_YAW)


def pitch_power(tau_hat: np.ndarray) -> np.ndarray:
    """Power drawn by each pitch motor: pitch joints do not move in the planar model (omega = 0),
    so eq 41 leaves the Joule heat only."""
    return GAMMA_PITCH / R_PITCH**2 * tau_hat**2  # eq 41 with omega = 0


def energy_efficiency(distance: float, energy: float) -> float:
    """Distance the CM travelled per joule (eq 56)."""
    return distance / energy if energy > 0.0 else float("nan")  # eq 56

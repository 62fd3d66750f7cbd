"""Serpenoid yaw-joint targets (paper eqs 53-55)."""

import numpy as np


def phi_max(alpha: float, T: float, n: int) -> float:
    """Amplitude of the joint angles, 2 pi alpha T / n (sec V.A)."""
    return 2.0 * np.pi * alpha * T / n


def joint_phase_lag(T: float, n: int) -> float:
    """beta = 2 pi T / n, the phase lag between neighbouring joints in eq 54."""
    return 2.0 * np.pi * T / n


def serpenoid(
    psi: float, omega: float, alpha: float, T: float, n: int, joints: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """phi, phi_dot, phi_ddot of the joints at bending phase psi = v t (eqs 54-55).

    ``joints`` are the joint indices i (default 1..n-1); i = 0 and i = n give the serpenoid's
    curvature at the body ends, used by the grounding criteria of the end links.
    """
    i = np.arange(1, n) if joints is None else np.asarray(joints)
    beta = joint_phase_lag(T, n)
    amplitude = beta * alpha
    arg = psi - beta * i
    s = np.sin(arg)
    phi = amplitude * s  # eq 54
    phi_dot = amplitude * omega * np.cos(arg)  # d/dt of eq 54
    phi_ddot = -amplitude * omega**2 * s  # eq 55
    return phi, phi_dot, phi_ddot

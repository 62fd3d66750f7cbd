"""Joint references between control steps: the quintic Hermite curve through two targets.

A target gives (phi, phi_dot, phi_ddot) at the start of a control step; the curve matches both
ends up to the second derivative, so the reference the joints track inside a step stays within
O(dt^6) of a smooth trajectory (the serpenoid) and its acceleration within O(dt^4).
"""

import numpy as np

Reference = tuple[np.ndarray, np.ndarray, np.ndarray]


# Quintic Hermite basis h_j(x) = sum_k BASIS[j, k] x^k on x in [0, 1], j over
# (p0, dt v0, dt^2 a0, p1, dt v1, dt^2 a1): h_j and its first two derivatives match the ends.
BASIS = np.array([
    [1, 0, 0, -10, 15, -6],
    [0, 1, 0, -6, 8, -3],
    [0, 0, 0.5, -1.5, 1.5, -0.5],
    [0, 0, 0, 10, -15, 6],
    [0, 0, 0, -4, 7, -3],
    [0, 0, 0, 0.5, -1, 0.5],
])
_K = np.arange(6)


def hermite5_stages(start: Reference, end: Reference, dt: float, s: np.ndarray) -> np.ndarray:
    """(phi, phi_dot, phi_ddot) at the times s (m,) in [0, dt] on the curve from ``start`` to
    ``end``: an array (m, 3, n-1)."""
    x = np.asarray(s, dtype=float)[:, None] / dt
    powers = x ** _K  # (m, 6): 1, x, ..., x^5
    zeros = np.zeros_like(x)
    d1 = np.concatenate((zeros, _K[1:] * powers[:, :-1]), axis=1)  # d/dx
    d2 = np.concatenate((zeros, zeros, _K[2:] * (_K[2:] - 1) * powers[:, :-2]), axis=1)
    (p0, v0, a0), (p1, v1, a1) = start, end
    coeff = np.stack((p0, dt * v0, dt * dt * a0, p1, dt * v1, dt * dt * a1))
    h = np.stack((powers, d1, d2), axis=1) @ BASIS.T  # (m, 3 derivative orders, 6 basis)
    out = h @ coeff  # (m, 3, n-1)
    out[:, 1] /= dt
    out[:, 2] /= dt * dt
    return out


def hermite5(start: Reference, end: Reference, dt: float, s: float) -> Reference:
    """(phi, phi_dot, phi_ddot) at time s in [0, dt] on the curve from ``start`` to ``end``."""
    phi, phi_dot, phi_ddot = hermite5_stages(start, end, dt, np.array([s]))[0]
    return phi, phi_dot, phi_ddot


def taylor(start: Reference, s: float) -> Reference:
    """Extrapolation from one target when the next is not known yet (free-run mode)."""
    p0, v0, a0 = start
    return p0 + v0 * s + 0.5 * a0 * s * s, v0 + a0 * s, a0

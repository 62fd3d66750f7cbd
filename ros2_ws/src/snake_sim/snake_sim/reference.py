"""Joint references between control steps: the quintic Hermite curve through two targets.

A target gives (phi, phi_dot, phi_ddot) at the start of a control step; the curve matches both
ends up to the second derivative, so the reference the joints track inside a step stays within
O(dt^6) of a smooth trajectory (the serpenoid) and its acceleration within O(dt^4).
"""

import numpy as np

Reference = tuple[np.ndarray, np.ndarray, np.ndarray]


def hermite5(start: Reference, end: Reference, dt: float, s: float) -> Reference:
    """(phi, phi_dot, phi_ddot) at time s in [0, dt] on the curve from ``start`` to ``end``."""
    x = s / dt
    x2, x3, x4, x5 = x * x, x**3, x**4, x**5
    (p0, v0, a0), (p1, v1, a1) = start, end
    coeff = (p0, dt * v0, dt * dt * a0, p1, dt * v1, dt * dt * a1)
    basis = (
        (1 - 10 * x3 + 15 * x4 - 6 * x5, -30 * x2 + 60 * x3 - 30 * x4,
         -60 * x + 180 * x2 - 120 * x3),
        (x - 6 * x3 + 8 * x4 - 3 * x5, 1 - 18 * x2 + 32 * x3 - 15 * x4,
         -36 * x + 96 * x2 - 60 * x3),
        (0.5 * x2 - 1.5 * x3 + 1.5 * x4 - 0.5 * x5, x - 4.5 * x2 + 6 * x3 - 2.5 * x4,
         1 - 9 * x + 18 * x2 - 10 * x3),
        (10 * x3 - 15 * x4 + 6 * x5, 30 * x2 - 60 * x3 + 30 * x4, 60 * x - 180 * x2 + 120 * x3),
        (-4 * x3 + 7 * x4 - 3 * x5, -12 * x2 + 28 * x3 - 15 * x4, -24 * x + 84 * x2 - 60 * x3),
        (0.5 * x3 - x4 + 0.5 * x5, 1.5 * x2 - 4 * x3 + 2.5 * x4, 3 * x - 12 * x2 + 10 * x3),
    )
    phi = sum(b[0] * c for b, c in zip(basis, coeff, strict=True))
    phi_dot = sum(b[1] * c for b, c in zip(basis, coeff, strict=True)) / dt
    phi_ddot = sum(b[2] * c for b, c in zip(basis, coeff, strict=True)) / dt**2
    return phi, phi_dot, phi_ddot


def taylor(start: Reference, s: float) -> Reference:
    """Extrapolation from one target when the next is not known yet (free-run mode)."""
    p0, v0, a0 = start
    return p0 + v0 * s + 0.5 * a0 * s * s, v0 + a0 * s, a0

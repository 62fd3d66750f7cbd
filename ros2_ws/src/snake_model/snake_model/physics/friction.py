"""The friction laws of the ground contact, in one place: a law and its coefficients make an
environment. The kernel (dynamics.Dynamics) takes the law once, when it is made; this module
gives the per-link coefficients of each law and the stiffness that bounds the RK4 step.

- ``viscous`` (the paper, sec V): force = c v, c_x,i = p_i c_xo, c_y,i = p_i c_yo along and
  across link i, torque c_theta,i theta_dot with c_theta,i = p_i l^2 c_xo / 3; c_xo, c_yo in s/m.
- ``coulomb``: force = mu p tanh(v / epsilon) along and across the link (dimensionless mu_x =
  c_xo, mu_y = c_yo), torque (p l c_xo / 2) tanh(l theta_dot / epsilon) (docs/model.md, eqs
  C1-C3: the rotational term derived as the paper derives c_theta). tanh is the smooth signum
  of Makkar, Dixon, Sawyer and Hu (2005), "A new continuously differentiable friction model for
  control systems design", IEEE/ASME AIM; within a slip speed epsilon of zero it is a stiff
  viscous law of coefficient mu p / epsilon, outside it the force is mu p to
  2 exp(-2 |v| / epsilon).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

VISCOUS, COULOMB = 0, 1  # the kernel's codes (dynamics.Dynamics.law)
LAWS: dict[str, int] = {"viscous": VISCOUS, "coulomb": COULOMB}
DEFAULT_LAW = "viscous"
# Coulomb's slip speed [m/s]: explicit RK4's compromise by the convergence study of
# docs/model.md (speed within 2e-4 of the epsilon -> 0 limit on the check cases, energies not
# within 1e-3); the implicit step's converged setting is physics.implicit.CONVERGED_SLIP_SPEED,
# its epsilon -> 0 limit the set-valued step (integrator 'set-valued', no slip speed)
SLIP_SPEED = 1e-4
SLIP_SPEED_RANGE: tuple[float, float] = (1e-8, 1.0)
UNITS: dict[str, str] = {"viscous": "s/m", "coulomb": "(friction coefficient, 1)"}


def check_law(law: str) -> str:
    """``law`` if it is a friction law's name, else ValueError naming the parameter and the
    allowed values."""
    if law not in LAWS:
        raise ValueError(f"friction must be one of {', '.join(LAWS)}; got {law!r}")
    return law


def check_slip_speed(epsilon: float) -> float:
    lo, hi = SLIP_SPEED_RANGE
    if isinstance(epsilon, bool) or not (isinstance(epsilon, int | float)
                                         and np.isfinite(epsilon) and lo <= epsilon <= hi):
        raise ValueError(f"slip_speed must be in [{lo:g}, {hi:g}] m/s; got {epsilon!r}")
    return float(epsilon)


def viscous_coefficients(
    p: np.ndarray, c_xo: float, c_yo: float, l: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-link c_x, c_y, c_theta proportional to the normal force p (sec V)."""
    c_theta_o = l**2 * c_xo / 3.0  # c_theta_o = l^2 c_xo / 3, sec V
    return p * c_xo, p * c_yo, p * c_theta_o


def coulomb_coefficients(
    p: np.ndarray, mu_x: float, mu_y: float, l: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-link force magnitudes mu_x p, mu_y p along and across the link and the torque
    magnitude mu_theta p, mu_theta = l mu_x / 2 (eq C2, docs/model.md)."""
    mu_theta = l * mu_x / 2.0  # eq C2: the paper's c_theta derivation under Coulomb friction
    return p * mu_x, p * mu_y, p * mu_theta


def coefficients(law: str, p: np.ndarray, c_xo, c_yo, l: float
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The kernel's per-link (c_x, c_y, c_theta) of a law; c_xo, c_yo may be arrays (B, 1)."""
    return (coulomb_coefficients if LAWS[law] == COULOMB else viscous_coefficients)(
        p, c_xo, c_yo, l)


@dataclass(frozen=True)
class Friction:
    """A friction environment: a law and its coefficients along (c_xo) and across (c_yo) the
    link (s/m under ``viscous``, dimensionless mu under ``coulomb``), and Coulomb's slip speed
    epsilon [m/s] (unused by the viscous law)."""

    law: str = DEFAULT_LAW
    c_xo: float = 0.1
    c_yo: float = 0.5
    epsilon: float = SLIP_SPEED

    def __post_init__(self) -> None:
        check_law(self.law)
        check_slip_speed(self.epsilon)

    @property
    def coulomb(self) -> bool:
        return LAWS[self.law] == COULOMB

    def kernel_law(self) -> tuple[int, float]:
        """(law code, epsilon) for dynamics.Dynamics; the viscous law ignores epsilon."""
        return (COULOMB, self.epsilon) if self.coulomb else (VISCOUS, 1.0)

    def coefficients(self, p: np.ndarray, l: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return coefficients(self.law, p, self.c_xo, self.c_yo, l)

    def as_dict(self) -> dict[str, object]:
        """The run settings' form (bags, tables): law, c_xo, c_yo, slip speed."""
        return {"friction": self.law, "c_xo": self.c_xo, "c_yo": self.c_yo,
                "slip_speed": self.epsilon}


def friction_rate(law: str, c_x: np.ndarray, c_y: np.ndarray, m: float,
                  epsilon: float = SLIP_SPEED) -> float:
    """The fastest friction rate of a single link [1/s], which bounds those of the whole body.

    viscous: c_y,i / m (c_theta,i / J = c_x,i / m, no faster where c_xo <= c_yo). coulomb: the
    slope at zero slip, c / epsilon: across c_y,i / (epsilon m), in rotation
    d(c_theta tanh(l w / epsilon))/dw / J = (l c_x / 2)(l / epsilon) / (m l^2 / 3)
    = 1.5 c_x,i / (epsilon m)."""
    if LAWS[law] == COULOMB:
        return max(float(np.max(c_y)), 1.5 * float(np.max(c_x))) / (epsilon * m)
    return float(np.max(c_y)) / m

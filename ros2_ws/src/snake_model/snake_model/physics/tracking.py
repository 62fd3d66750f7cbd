"""Closed-loop planar motion: the yaw joints track a reference through the computed-torque law
(eqs 50-52), u = phi_ddot_ref + k_d (phi_dot_ref - phi_dot) + k_p (phi_ref - phi).

The state is y = [q, q_dot] with q = [x_h, y_h, theta_1, phi] (eq 32). With k_p = k_d = 0 and a
state on the reference, this is the paper's exact tracking phi_ddot = u = phi_ddot_ref (eq 52).
"""

from dataclasses import dataclass

import numpy as np

from snake_model.physics.dynamics import as_buffer, dynamics_of
from snake_model.physics.friction import (
    DEFAULT_LAW,
    SLIP_SPEED,
    Friction,
    friction_rate,
    viscous_coefficients,
)
from snake_model.physics.robot import Robot


@dataclass(frozen=True)
class Contact:
    """Friction of one instant: the per-link coefficients of a friction law from the normal
    forces p (sec V; snake_model.physics.friction), the law and Coulomb's slip speed. c_xo,
    c_yo may be arrays (B, 1) for a stack of B environments on the same normal forces."""

    p: np.ndarray
    c_x: np.ndarray
    c_y: np.ndarray
    c_theta: np.ndarray
    law: str = DEFAULT_LAW
    epsilon: float = SLIP_SPEED

    def rows(self, batch: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """c_x, c_y, c_theta as (batch, n) arrays, one row per state of a stack."""
        return tuple(np.broadcast_to(a, (batch, a.shape[-1])).copy() if a.ndim == 1
                     or a.shape[0] != batch else as_buffer(a)
                     for a in (self.c_x, self.c_y, self.c_theta))

    @classmethod
    def from_normal_forces(cls, p: np.ndarray, c_xo: float, c_yo: float, l: float) -> "Contact":
        return cls(p, *viscous_coefficients(p, c_xo, c_yo, l))

    @classmethod
    def of(cls, p: np.ndarray, friction: Friction, l: float) -> "Contact":
        """The contact of normal forces p in a friction environment."""
        return cls(p, *friction.coefficients(p, l), friction.law, friction.epsilon)


STABILITY = 2.0  # RK4 step times the fastest friction rate (RK4 is stable to 2.78)


def max_stable_step(contact: Contact, m: float) -> float:
    """Longest RK4 step the stiffest friction mode allows: STABILITY / the fastest rate.

    The friction rates of the whole body are bounded by those of single links
    (friction.friction_rate: c_y,i / m under the viscous law, the slope at zero slip,
    max(c_y,i, 1.5 c_x,i) / (epsilon m), under regularised Coulomb friction): this caps the step
    where friction is stiff.
    """
    rate = friction_rate(contact.law, contact.c_x, contact.c_y, m, contact.epsilon)
    return STABILITY / rate if rate > 0.0 else np.inf


def closed_loop(
    y: np.ndarray,
    reference: tuple[np.ndarray, np.ndarray, np.ndarray],
    contact: Contact,
    robot: Robot,
    k_p: float = 0.0,
    k_d: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """dy/dt and the yaw torques tau, for the reference (phi, phi_dot, phi_ddot) of this instant.
    y is one state (2n+4,) or a stack (B, 2n+4) with one row of contact coefficients each."""
    y = np.asarray(y, dtype=float)
    single = y.ndim == 1
    y2 = np.atleast_2d(y)
    B, n = y2.shape[0], robot.n
    if y2.shape[1] != 2 * (n + 2):
        y2 = y2[:, :2 * (n + 2)]
    dy, tau = np.empty((B, 2 * (n + 2))), np.empty((B, n - 1))
    phi, phi_dot, phi_ddot = (as_buffer(r) for r in reference)
    dyn = dynamics_of(robot, contact.law, contact.epsilon)
    dyn.closed_loop(as_buffer(y2), phi, phi_dot, phi_ddot, float(k_p), float(k_d),
                    *contact.rows(B), dy, tau)  # eqs 50-52
    return (dy[0], tau[0]) if single else (dy, tau)

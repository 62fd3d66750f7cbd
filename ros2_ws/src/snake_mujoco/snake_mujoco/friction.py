"""The friction laws of the 3D model, chosen by name (model.LAWS).

* ``viscous``: the paper's law (sec III, eq 12's dissipation): link i gets the force
  -(c_x,i v_x e_x + c_y,i v_y e_y) at its centre and the torque -c_theta,i theta_dot about its
  normal, with c_x,i = p_i c_xo, c_y,i = p_i c_yo, c_theta,i = p_i l^2 c_xo / 3
  (`environments.viscous_coefficients`) and p_i the link's contact normal force as MuJoCo
  computed it in the previous step's solve (engine.py). e_x is the link's axis, e_y across it
  (a grounded link lies flat, so they lie in the floor; a lifted link has p_i = 0). The forces
  are three velocity servos per link on a site at its centre (model.VISCOUS: gain 0, bias
  -c v), so MuJoCo's implicit-fast step integrates them implicitly in the velocity, as it does
  the servos' damping; the same forces applied as xfrc_applied (explicit) gave first-order
  errors three times larger (speed of the check case 1.2 % per halving of the step, against
  0.44 %). The contacts are frictionless (condim 1): this is the only tangential force.
* ``coulomb``: MuJoCo's own anisotropic pair friction, coefficients (mu_x, mu_y) along and
  across the link (the capsule-plane contact frame is aligned with the capsule), elliptic
  cones, noslip iterations; nothing is applied here.
* ``none``: frictionless contacts, nothing applied (momentum checks).
"""

from __future__ import annotations

import mujoco
import numpy as np

from snake_mujoco.model import MU_REF_SPEED, Indices


def coulomb_coefficients(c_xo: float, c_yo: float, v_ref: float = MU_REF_SPEED
                         ) -> tuple[float, float]:
    """(mu_x, mu_y) of the Coulomb law that gives the viscous law's force at slip speed v_ref:
    mu = c_o v_ref (c_o in s/m, so that p c_o v is a force)."""
    return c_xo * v_ref, c_yo * v_ref


def normal_forces(model: mujoco.MjModel, data: mujoco.MjData, idx: Indices) -> np.ndarray:
    """p (n,): each link's contact normal force from the last constraint solve: the touch
    sensor of its site, which sums the normal forces of the contacts inside the link's box."""
    return data.sensordata[:idx.links.size].copy()


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b over the last axis (np.cross without its overhead, for small arrays)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0), axis=-1)

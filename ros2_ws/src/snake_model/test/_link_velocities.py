"""The links' centre velocities along and across each link and their rates (eq 9 written out
here, not the kernel's): the slips the friction laws act on, for the dissipation checks."""

from __future__ import annotations

import numpy as np


def link_slips(q: np.ndarray, q_dot: np.ndarray, l: float) -> tuple[np.ndarray, ...]:
    """(v_par, v_perp, w) (n,) of the state q, q_dot (n+2,), half link length l."""
    theta = q[2] + np.concatenate(([0.0], np.cumsum(q[3:])))
    w = q_dot[2] + np.concatenate(([0.0], np.cumsum(q_dot[3:])))
    s, c = np.sin(theta), np.cos(theta)
    vx = q_dot[0] - l * (2 * np.concatenate(([0.0], np.cumsum(s * w)[:-1])) + s * w)
    vy = q_dot[1] + l * (2 * np.concatenate(([0.0], np.cumsum(c * w)[:-1])) + c * w)
    return c * vx + s * vy, c * vy - s * vx, w

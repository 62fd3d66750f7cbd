"""Classical fourth-order Runge-Kutta step, shared by the offline engine and the simulator node."""

from collections.abc import Callable

import numpy as np

Derivative = Callable[[float, np.ndarray], np.ndarray]


def rk4_step(f: Derivative, t: float, y: np.ndarray, h: float,
             k1: np.ndarray | None = None) -> np.ndarray:
    """y(t + h) from y(t) for dy/dt = f(t, y); f sees the stage times t, t + h/2 (twice), t + h.
    ``k1``, if given, is f(t, y) already evaluated by the caller."""
    k1 = f(t, y) if k1 is None else k1
    k2 = f(t + 0.5 * h, y + 0.5 * h * k1)
    k3 = f(t + 0.5 * h, y + 0.5 * h * k2)
    k4 = f(t + h, y + h * k3)
    return y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

"""Gait shapes over time: the serpenoid of one (alpha, T), and a smooth blend between two.

A shape gives the joint angles 0..n (the two end values feed the end-link grounding criteria)
and their first two time derivatives at bending phase psi and time t. A change of alpha or T
blends the old shape into the new one with a smoothstep, so the commanded joints never jump.
Pure Python: no ROS.
"""

from __future__ import annotations

import numpy as np

from snake_model.gait.serpenoid import phi_max, serpenoid


def smoothstep(x: float) -> tuple[float, float, float]:
    """3x^2 - 2x^3 on [0, 1] and its first two derivatives in x (0 outside)."""
    if x <= 0.0:
        return 0.0, 0.0, 0.0
    if x >= 1.0:
        return 1.0, 0.0, 0.0
    return x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x), 6.0 - 12.0 * x


class Serpenoid:
    """Shape of eq 54 for one (alpha, T): joints 0..n at phase psi."""

    def __init__(self, alpha: float, T: float, n: int) -> None:
        self.alpha, self.T, self.n = alpha, T, n
        self._joints = np.arange(0, n + 1)

    def settled(self, t: float) -> Serpenoid:
        return self

    def amplitude(self, t: float) -> float:
        return phi_max(self.alpha, self.T, self.n)

    def eval(self, psi: float, omega: float, t: float):
        return serpenoid(psi, omega, self.alpha, self.T, self.n, self._joints)

    def lifting_wave(self, pattern, psi: float, t: float) -> np.ndarray:
        """A lifting pattern's wave w at joints 0..n (lifting_patterns.LiftingPattern)."""
        return pattern.lifting_wave(psi, self.alpha, self.T, self.n, self._joints)


class Blend:
    """(1-w) old + w new, w a smoothstep from t0 over ``ramp`` seconds (shapes may nest)."""

    def __init__(self, old, new: Serpenoid, t0: float, ramp: float) -> None:
        self.old, self.new, self.t0, self.ramp = old, new, t0, ramp

    def settled(self, t: float):
        if t >= self.t0 + self.ramp:
            return self.new
        self.old = self.old.settled(t)
        return self

    def _w(self, t: float):
        w, w1, w2 = smoothstep((t - self.t0) / self.ramp)
        return w, w1 / self.ramp, w2 / self.ramp**2

    def amplitude(self, t: float) -> float:
        w = self._w(t)[0]
        return (1.0 - w) * self.old.amplitude(t) + w * self.new.amplitude(t)

    def lifting_wave(self, pattern, psi: float, t: float) -> np.ndarray:
        """(1-w) old + w new lifting waves of a pattern, as the shapes are blended."""
        w = self._w(t)[0]
        return ((1.0 - w) * self.old.lifting_wave(pattern, psi, t)
                + w * self.new.lifting_wave(pattern, psi, t))

    def eval(self, psi: float, omega: float, t: float):
        w, w1, w2 = self._w(t)
        a0, a1, a2 = self.old.eval(psi, omega, t)
        b0, b1, b2 = self.new.eval(psi, omega, t)
        return ((1 - w) * a0 + w * b0,
                (1 - w) * a1 + w * b1 + w1 * (b0 - a0),
                (1 - w) * a2 + w * b2 + 2.0 * w1 * (b1 - a1) + w2 * (b0 - a0))

    @property
    def alpha(self) -> float:
        return self.new.alpha

    @property
    def T(self) -> float:
        return self.new.T

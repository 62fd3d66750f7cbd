"""The gait's targets of consecutive control steps: one StepTarget per step (pure Python).

Step k starts at t_k = k dt; with ``duration`` > 0 the run has N = ceil(duration/dt) steps, the
last one shorter so that t_N = duration exactly, and a final target N (``last``, dt = 0) closes
it. The phase integrates omega step by step (psi_{k+1} = psi_k + omega dt_k), so run-time
changes of omega, gait or k_phi never make the joint angles jump; a change of alpha or T blends
the shapes over ``ramp_time`` (gait_shapes.Blend). The contact of a step is the grounding mask
of the shape at the step's midpoint (``phi_hold``).
"""

from __future__ import annotations

import math

import numpy as np

from snake_gait_controller.gait_shapes import Blend, Serpenoid
from snake_gait_controller.grounding import K_PHI, end_angles, grounded_links, serpenoid_mask


class StepTarget:
    """Everything published for one control step."""

    __slots__ = ('step', 't', 'dt', 'last', 'gait', 'alpha', 'omega', 'T', 'k_phi', 'psi',
                 'phi', 'phi_dot', 'phi_ddot', 'phi_hold', 'grounded')


class GaitGenerator:
    """The targets of consecutive control steps (pure Python: no ROS)."""

    def __init__(self, gait: str, alpha: float, omega: float, T: float, links: int,
                 control_period: float, k_phi: float = 0.0, end_links: str = 'serpenoid',
                 duration: float = 0.0, ramp_time: float = 0.5) -> None:
        self.n, self.dt, self.duration = links, control_period, duration
        self.gait, self.omega, self.k_phi_param, self.end_links = gait, omega, k_phi, end_links
        self.ramp_time = ramp_time
        self.shape = Serpenoid(alpha, T, links)
        self.next_step, self.psi = 0, 0.0
        self.n_steps = (max(1, math.ceil(duration / control_period - 1e-9))
                        if duration > 0 else None)

    @property
    def k_phi(self) -> float:
        return self.k_phi_param if self.k_phi_param > 0 else K_PHI[self.gait]

    def time_of(self, k: int) -> float:
        if self.n_steps is not None and k >= self.n_steps:
            return self.duration
        return k * self.dt

    def finished(self) -> bool:
        return self.n_steps is not None and self.next_step > self.n_steps

    def set_shape(self, alpha: float, T: float) -> None:
        """New alpha/T from the next unpublished step on, blended over ramp_time."""
        if alpha == self.shape.alpha and T == self.shape.T:
            return
        t = self.time_of(self.next_step)
        new = Serpenoid(alpha, T, self.n)
        self.shape = Blend(self.shape.settled(t), new, t, self.ramp_time) \
            if self.ramp_time > 0 else new

    def _mask(self, psi: float, t: float, ext: np.ndarray) -> np.ndarray:
        shape = self.shape
        if isinstance(shape, Serpenoid):
            return serpenoid_mask(psi, shape.alpha, shape.T, self.n, self.gait, self.k_phi,
                                  self.end_links)
        th = self.k_phi * shape.amplitude(t)
        return grounded_links(ext[1:-1], self.gait, th, end_angles(ext, self.end_links))

    def next(self) -> StepTarget:
        k = self.next_step
        t = self.time_of(k)
        last = self.n_steps is not None and k == self.n_steps
        dt = 0.0 if last else self.time_of(k + 1) - t
        self.shape = self.shape.settled(t)
        s = StepTarget()
        s.step, s.t, s.dt, s.last, s.gait = k, t, dt, last, self.gait
        s.alpha, s.omega, s.T = self.shape.alpha, self.omega, self.shape.T
        s.k_phi, s.psi = self.k_phi, self.psi
        ext, ext_dot, ext_ddot = self.shape.eval(self.psi, self.omega, t)
        s.phi, s.phi_dot, s.phi_ddot = ext[1:-1], ext_dot[1:-1], ext_ddot[1:-1]
        psi_mid, t_mid = self.psi + 0.5 * self.omega * dt, t + 0.5 * dt
        hold = self.shape.eval(psi_mid, self.omega, t_mid)[0]
        s.phi_hold = hold[1:-1]
        s.grounded = self._mask(psi_mid, t_mid, hold)
        self.psi += self.omega * dt
        self.next_step += 1
        return s

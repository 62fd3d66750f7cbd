"""The gait's targets of consecutive control steps: one StepTarget per step (pure Python).

Step k starts at t_k = k dt; with ``duration`` > 0 the run has N = ceil(duration/dt) steps, the
last one shorter so that t_N = duration exactly, and a final target N (``last``, dt = 0) closes
it. The phase integrates omega step by step (psi_{k+1} = psi_k + omega dt_k), so run-time
changes of omega, gait or k_phi never make the joint angles jump; a change of alpha or T blends
the shapes over ``ramp_time`` (gait_shapes.Blend). The contact of a step is the grounding mask
of the shape at the step's midpoint (``phi_hold``), by the step's grounding rule: the paper's
criterion of ``gait`` (lift_phase 0, lift_windows 1) or a member of the lifting-pattern family
(lifting_patterns.LiftingPattern, read off the shape's lifting wave). A change of the rule (gait,
k_phi, lift_phase, lift_windows) is not blended: it holds from the next unpublished step on,
whole steps only (a step boundary), since a mask has no in-between.
"""

from __future__ import annotations

import math

import numpy as np

from snake_model.gait.gait_shapes import Blend, Serpenoid
from snake_model.gait.grounding import K_PHI
from snake_model.gait.rules import grounding_rule


class StepTarget:
    """Everything published for one control step."""

    __slots__ = ('step', 't', 'dt', 'last', 'gait', 'alpha', 'omega', 'T', 'k_phi', 'psi',
                 'lift_phase', 'lift_windows', 'phi', 'phi_dot', 'phi_ddot', 'phi_hold',
                 'grounded')


class GaitGenerator:
    """The targets of consecutive control steps (pure Python: no ROS)."""

    def __init__(self, gait: str, alpha: float, omega: float, T: float, links: int,
                 control_period: float, k_phi: float = 0.0, end_links: str = 'serpenoid',
                 duration: float = 0.0, ramp_time: float = 0.5, lift_phase: float = 0.0,
                 lift_windows: int = 1) -> None:
        self.n, self.dt, self.duration = links, control_period, duration
        self.omega, self.ramp_time = omega, ramp_time
        self.set_rule(gait, k_phi, lift_phase, lift_windows, end_links)
        self.shape = Serpenoid(alpha, T, links)
        self.next_step, self.psi = 0, 0.0
        self.n_steps = (max(1, math.ceil(duration / control_period - 1e-9))
                        if duration > 0 else None)

    @classmethod
    def from_params(cls, v: dict) -> GaitGenerator:
        """The generator of the gait node's parameter values (gait_params)."""
        return cls(v['gait'], v['alpha'], v['omega'], v['T'], v['links'], v['control_period'],
                   v['k_phi'], v['end_links'], v['duration'], v['ramp_time'], v['lift_phase'],
                   v['lift_windows'])

    def update(self, v: dict) -> None:
        """Run-time parameter values, from the next unpublished step on (shape blended)."""
        self.omega, self.ramp_time = v['omega'], v['ramp_time']
        self.set_rule(v['gait'], v['k_phi'], v['lift_phase'], v['lift_windows'], v['end_links'])
        self.set_shape(v['alpha'], v['T'])

    def set_rule(self, gait: str, k_phi: float, lift_phase: float, lift_windows: int,
                 end_links: str) -> None:
        """The grounding rule from the next unpublished step on (k_phi <= 0: the gait's)."""
        self.gait, self.k_phi_param, self.end_links = gait, k_phi, end_links
        self.lift_phase, self.lift_windows = float(lift_phase), int(lift_windows)
        self.rule = grounding_rule(gait, self.k_phi, self.lift_phase, self.lift_windows)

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
        shape, rule = self.shape, self.rule
        if isinstance(shape, Serpenoid):
            return rule.mask(psi, shape.alpha, shape.T, self.n, self.end_links)
        # a blend: the blend of the shapes' lifting waves (the curvature for the paper's rule)
        wave = ext if rule.follows_curvature else shape.lifting_wave(rule, psi, t)
        return rule.mask_of_wave(wave, self.k_phi * shape.amplitude(t), self.end_links)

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
        s.lift_phase, s.lift_windows = self.lift_phase, self.lift_windows
        ext, ext_dot, ext_ddot = self.shape.eval(self.psi, self.omega, t)
        s.phi, s.phi_dot, s.phi_ddot = ext[1:-1], ext_dot[1:-1], ext_ddot[1:-1]
        psi_mid, t_mid = self.psi + 0.5 * self.omega * dt, t + 0.5 * dt
        hold = self.shape.eval(psi_mid, self.omega, t_mid)[0]
        s.phi_hold = hold[1:-1]
        s.grounded = self._mask(psi_mid, t_mid, hold)
        self.psi += self.omega * dt
        self.next_step += 1
        return s


def never_grounds(v: dict, samples: int = 1024) -> bool:
    """True when the rule of the gait node's values ``v`` (gait_params) grounds no link at any
    control step of a gait period: no step of such a run has an equilibrium, so the graph
    refuses the rule up front (offline it is all infeasible steps). A rule that grounds no
    link at some steps only runs: those steps are infeasible (a result, as offline). Periods
    of more than ``samples`` steps are sampled at ``samples`` phases (the masks of a settled
    shape depend on the phase only)."""
    period = 2.0 * math.pi / v['omega']
    dt = v['control_period']
    steps = math.ceil(period / dt - 1e-9)
    if steps > samples:
        dt, steps = period / samples, samples
    gen = GaitGenerator(v['gait'], v['alpha'], v['omega'], v['T'], v['links'], dt, v['k_phi'],
                        v['end_links'], 0.0, 0.0, v['lift_phase'], v['lift_windows'])
    return not any(gen.next().grounded.any() for _ in range(steps))

"""One simulation case: gait, serpenoid parameters, friction environment and robot, checked
on construction."""

from dataclasses import dataclass

import numpy as np
from snake_sim.robot import Robot

from snake_gait_controller.grounding import (
    JUMP_STEP,
    K_PHI,
    MERGE,
    check_end_links,
    check_gait,
    equilibrium_jump_phases,
    serpenoid_mask,
    switch_phases,
)

STEPS_PER_PERIOD = 128  # RK4 steps per gait period (more where friction needs it); converged


@dataclass(frozen=True)
class Case:
    """One simulation: gait, serpenoid parameters, friction environment and robot."""

    gait: str
    alpha: float
    omega: float
    c_xo: float
    c_yo: float
    T: float = 2.0
    links: int = 16
    periods: float = 2.1
    end_links: str = "serpenoid"
    k_phi: float | None = None
    steps_per_period: int = STEPS_PER_PERIOD

    def __post_init__(self) -> None:
        check_gait(self.gait)
        check_end_links(self.end_links)
        Robot(n=self.links)  # checks links
        if not (np.isfinite(self.T) and self.T > 0.0):
            raise ValueError(f"T must be > 0; got {self.T!r}")
        a_hi = self.links / (4.0 * self.T)
        if not 0.0 < self.alpha < a_hi:
            raise ValueError(
                f"alpha must be in (0, {a_hi:g}) rad (n/(4T), so that |phi| < pi/2); "
                f"got {self.alpha!r}"
            )
        for name in ("omega", "periods"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be > 0; got {value!r}")
        for name in ("c_xo", "c_yo"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be >= 0 s/m; got {value!r}")
        if self.k_phi is not None and not 0.0 < self.k_phi <= 1.0:
            raise ValueError(f"k_phi must be in (0, 1]; got {self.k_phi!r}")
        if self.steps_per_period < 8:
            raise ValueError(f"steps_per_period must be >= 8; got {self.steps_per_period!r}")

    @property
    def robot(self) -> Robot:
        return Robot(n=self.links)

    @property
    def k(self) -> float:
        return K_PHI[self.gait] if self.k_phi is None else self.k_phi

    @property
    def t_end(self) -> float:
        return self.periods * 2.0 * np.pi / self.omega

    def mask(self, t: float) -> np.ndarray:
        """Grounding mask at time t."""
        return serpenoid_mask(self.omega * t, self.alpha, self.T, self.links, self.gait, self.k,
                              self.end_links)

    def breakpoints(self) -> np.ndarray:
        """0, every mask switch time and every equilibrium jump time, t_end."""
        hi = self.omega * self.t_end
        psi = np.sort(np.concatenate((
            switch_phases(self.gait, self.k, self.T, self.links, self.end_links, 0.0, hi),
            equilibrium_jump_phases(self.gait, self.T, self.links, 0.0, hi))))
        psi = psi[np.concatenate(([True], np.diff(psi) > MERGE))] if psi.size else psi
        return np.concatenate(([0.0], psi / self.omega, [self.t_end]))

    def equilibrium_window(self, t0: float, t1: float) -> tuple[float, float]:
        """[lo, hi] inside the piece [t0, t1] to which its stage times are clipped when the
        equilibrium is solved: an end that is an equilibrium jump is read JUMP_STEP of phase
        inside the piece (the piece's one-sided limit), every other end as it is."""
        d = min(JUMP_STEP / self.omega, 0.5 * (t1 - t0))
        psi = equilibrium_jump_phases(self.gait, self.T, self.links,
                                      self.omega * t0 - JUMP_STEP, self.omega * t1 + JUMP_STEP)
        jump = np.abs(psi - self.omega * t0).min(initial=np.inf) < JUMP_STEP
        lo = t0 + d if jump else t0
        jump = np.abs(psi - self.omega * t1).min(initial=np.inf) < JUMP_STEP
        return lo, t1 - d if jump else t1

"""One simulation case: gait, serpenoid parameters, friction environment and robot, checked
on construction against the ranges of snake_model.spec, step budget included."""

import math
from dataclasses import dataclass

import numpy as np

from snake_model.energy import DEFAULT_READING
from snake_model.fields import (
    FIELDS,
    IMPLICIT_INTEGRATORS,
    RK4_STEPS_PER_PERIOD,
    check_case,
    run_integrator,
)
from snake_model.gait.grounding import JUMP_STEP, K_PHI, MERGE, equilibrium_jump_phases
from snake_model.gait.lifting_patterns import LiftingPattern
from snake_model.gait.rules import GroundingRule, grounding_rule
from snake_model.physics.friction import DEFAULT_LAW, SLIP_SPEED, Friction, friction_rate
from snake_model.physics.robot import Robot
from snake_model.physics.tracking import STABILITY
from snake_model.spec import (
    GAIT_TABLE,
    MAX_STEPS,
    MAX_STEPS_COULOMB,
    MAX_STEPS_IMPLICIT,
    PIECES_PER_PERIOD_PER_LINK,
    gait_period,
    run_time,
)

# RK4 steps per gait period (more where friction needs it); converged for the viscous law
STEPS_PER_PERIOD = RK4_STEPS_PER_PERIOD
# physics.integrator (every law), physics.implicit (coulomb only)
INTEGRATORS: tuple[str, ...] = FIELDS["integrator"].choices


@dataclass(frozen=True)
class Case:
    """One simulation: gait, serpenoid parameters, friction environment and robot. The
    environment is the law ``friction`` with c_xo, c_yo (s/m viscous, friction coefficients
    under Coulomb) and Coulomb's slip speed (m/s). ``integrator``: ``rk4`` (explicit, its step
    bound by the friction's stiffness) or, for Coulomb friction only, ``implicit``
    (physics.implicit: the step is a period over steps_per_period whatever the slip speed) or
    ``set-valued`` (the same step on the unregularised law, epsilon = 0: slip_speed unused).
    ``integrator`` and ``steps_per_period`` left None are the law's (fields.run_integrator:
    Coulomb set-valued at the converged CONVERGED_STEPS_PER_PERIOD, viscous RK4 at
    STEPS_PER_PERIOD), filled in on construction."""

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
    steps_per_period: int | None = None
    energy_reading: str = DEFAULT_READING
    friction: str = DEFAULT_LAW
    slip_speed: float = SLIP_SPEED
    integrator: str | None = None

    def __post_init__(self) -> None:
        integrator, steps = run_integrator(self.friction, self.integrator,
                                           self.steps_per_period)
        object.__setattr__(self, "integrator", integrator)
        object.__setattr__(self, "steps_per_period", steps)
        check_case(self)  # every field against the table (snake_model.fields)
        if self.implicit and not self.environment.coulomb:
            raise ValueError(f"integrator {self.integrator!r} is for friction 'coulomb' only")
        budget = (MAX_STEPS_IMPLICIT if self.implicit else MAX_STEPS_COULOMB
                  if self.environment.coulomb else MAX_STEPS)
        if self.max_steps() > budget:
            what = ("a smaller steps_per_period" if self.implicit else "a larger slip_speed"
                    if self.environment.coulomb else "a smaller c_yo")
            raise ValueError(
                f"this case needs up to {self.max_steps():.3g} integration steps, more than the "
                f"maximum {budget:,} (fewer periods, a larger omega or {what})")

    @property
    def implicit(self) -> bool:
        """Whether the run steps the Coulomb friction implicitly (physics.implicit): on the
        regularised law (``implicit``) or on the set-valued one, epsilon = 0 (``set-valued``)."""
        return self.integrator in IMPLICIT_INTEGRATORS

    @property
    def robot(self) -> Robot:
        return Robot(n=self.links)

    @property
    def environment(self) -> Friction:
        """The friction environment: law, coefficients and slip speed."""
        return Friction(self.friction, self.c_xo, self.c_yo, self.slip_speed)

    @property
    def k(self) -> float:
        return K_PHI[self.gait] if self.k_phi is None else self.k_phi

    @property
    def t_end(self) -> float:
        return run_time(self.periods, self.omega)

    @property
    def h_max(self) -> float:
        """The longest RK4 step: a gait period over steps_per_period."""
        return gait_period(self.omega) / self.steps_per_period

    def max_steps(self) -> float:
        """An upper bound on the steps of the engine's rule: steps no longer than a period
        over steps_per_period, nor (RK4 only) than the friction cap STABILITY over the fastest
        friction rate (tracking.max_stable_step) with p at most the weight n m g; plus one per
        piece (mask switches and equilibrium jumps). The implicit step has no friction cap
        (each of its three solves at most implicit.NEWTON_MAX Newton iterations)."""
        pieces = PIECES_PER_PERIOD_PER_LINK * self.links * math.ceil(self.periods) + 1
        if self.implicit:
            return self.t_end / self.h_max + pieces
        r = self.robot
        rate = friction_rate(self.friction, np.array([self.c_xo * r.weight]),
                             np.array([self.c_yo * r.weight]), r.m, self.slip_speed)
        h_cap = STABILITY / rate if rate > 0 else math.inf
        h = min(self.h_max, h_cap)
        return self.t_end / h + pieces

    @property
    def rule(self) -> GroundingRule:
        """The grounding rule of the case: its gait's criterion at k."""
        return grounding_rule(self.gait, self.k)

    def mask(self, t: float) -> np.ndarray:
        """Grounding mask at time t."""
        return self.rule.mask(self.omega * t, self.alpha, self.T, self.links, self.end_links)

    def breakpoints(self) -> np.ndarray:
        """0, every mask switch time and every equilibrium jump time (a property of the
        shape, `grounding.equilibrium_jump_phases`), t_end."""
        hi = self.omega * self.t_end
        psi = np.sort(np.concatenate((
            self.rule.switch_phases(self.T, self.links, self.end_links, 0.0, hi),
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


@dataclass(frozen=True)
class PatternCase(Case):
    """A simulation case whose grounding follows a member of the family.

    ``gait`` (sidewinding: direction test on, sinus_lifting: off) and ``k_phi`` are the
    parent's fields; ``phase`` and ``windows`` complete the pattern. The engine reads the rule
    through `Case.rule`, which this class overrides.
    """

    phase: float = 0.0
    windows: int = 1

    def __post_init__(self) -> None:
        super().__post_init__()
        if not GAIT_TABLE[self.gait].lifts:
            lifting = " or ".join(g for g, info in GAIT_TABLE.items() if info.lifts)
            raise ValueError(f"gait must be {lifting} for a lifting pattern; "
                             f"got {self.gait!r}")
        self.pattern  # noqa: B018 - checks phase and windows

    @property
    def pattern(self) -> LiftingPattern:
        return LiftingPattern(self.k, GAIT_TABLE[self.gait].direction, self.phase, self.windows)

    @property
    def rule(self) -> GroundingRule:
        return self.pattern

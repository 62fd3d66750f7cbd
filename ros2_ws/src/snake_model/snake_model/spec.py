"""The study's definitions in one place: gaits, end-link conventions, environments, the link
range, the alpha bound, the step budget and the paper's critical speeds; the input ranges are
the table of run and case fields (snake_model.fields).

Case, the CLIs, the nodes and the launch file read these; nothing else types them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from snake_model.physics.environments import ENVIRONMENTS
from snake_model.physics.robot import N_LINKS_RANGE


@dataclass(frozen=True)
class Gait:
    """Every per-gait fact in one record: the name, the short label of the figures and
    tables, the readable title, the colour of the paper's figures (Fig. 12: blue LU, green SL,
    red SW), the grounding threshold factor k_phi of sec V.C, whether links lift, and the
    direction test of the criterion (sec V.A: on for sidewinding). The grounding rule of a gait
    is built from these by `snake_model.gait.rules.grounding_rule`."""

    name: str
    short: str
    title: str
    colour: str
    k_phi: float
    lifts: bool
    direction: bool = False


GAIT_TABLE: dict[str, Gait] = {g.name: g for g in (
    Gait("lateral_undulation", "LU", "lateral undulation", "tab:blue", 1.0, lifts=False),
    Gait("sidewinding", "SW", "sidewinding", "tab:red", 1.0, lifts=True, direction=True),
    Gait("sinus_lifting", "SL", "sinus-lifting", "tab:green", 0.92, lifts=True),
)}
GAITS: tuple[str, ...] = tuple(GAIT_TABLE)
K_PHI: dict[str, float] = {g.name: g.k_phi for g in GAIT_TABLE.values()}
SHORT: dict[str, str] = {g.name: g.short for g in GAIT_TABLE.values()}  # "sidewinding" -> "SW"
LIFTING: tuple[str, ...] = tuple(g.name for g in GAIT_TABLE.values() if g.lifts)
END_LINKS: tuple[str, ...] = ("serpenoid", "zero", "single")  # docs/model.md, conventions
ENV_NAMES: tuple[str, ...] = tuple(ENVIRONMENTS)
LINKS_RANGE: tuple[int, int] = N_LINKS_RANGE

# The input ranges (RANGES, OPEN_LOW, check_range, check_input) live in the table of run and
# case fields, snake_model.fields; the names below stay importable from here (__getattr__: the
# table imports this module's gaits and end links).
_FROM_FIELDS = ("RANGES", "OPEN_LOW", "check_range", "check_input")


def __getattr__(name: str):
    if name in _FROM_FIELDS:
        from snake_model import fields
        return getattr(fields, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# Most RK4 steps one simulation may take: 1 to 3 ms each with today's engine on this 2-core
# machine, so at most 10 to 25 minutes. The slowest case of the paper's study (omega = 0.01
# rad/s in environment (h)) is bounded by 1.04e5 (snake_model.engine.case.Case.max_steps).
MAX_STEPS = 500_000
# The same under regularised Coulomb friction, whose step is bound by the slip speed (the
# stiffness mu p / epsilon, friction.friction_rate): the compiled engine takes about 50 us a
# step of a 16-link robot, so at most about 5 minutes; the bound takes every link's normal
# force as the whole weight, 16 times the all-grounded one.
MAX_STEPS_COULOMB = 5_000_000
# The same for the implicit Coulomb step (physics.implicit), which is not friction-bound: three
# backward-Euler solves of at most implicit.NEWTON_MAX Newton iterations each (the set-valued
# step: implicit.ACTIVE_MAX active-set iterations a pass), typically 2 to 10 ms a step of a
# 16-link robot on this machine, so about 10 minutes at most in practice; the caps bound a step
# a priori at a few times that.
MAX_STEPS_IMPLICIT = 100_000
# A bound on the mask pieces per gait period: each link's criteria are at most three
# comparisons of sinusoids of the phase, each with at most two roots per period.
PIECES_PER_PERIOD_PER_LINK = 6

# Sec V.D.1: speeds [m/s] where lateral undulation and sidewinding swap places, in (a), (c),
# (e), (g).
PAPER_LU_SW_CRITICAL: dict[str, float] = {"a": 6.5e-3, "c": 1.1e-2, "e": 1.5e-2, "g": 5.0e-2}


def paper_rule(lift_phase: float, lift_windows: int) -> bool:
    """Whether a lifting pattern's (delta, m) is that of the paper's criteria (delta 0, m 1):
    then the family's rule is sec V.A-B's at its k_phi (lifting_patterns, docs/model.md)."""
    return lift_phase == 0.0 and lift_windows == 1


def gait_period(omega: float) -> float:
    """One gait period [s]: the bending phase psi = omega t (eq 54) advances by 2 pi."""
    return 2.0 * math.pi / omega


def run_time(periods: float, omega: float) -> float:
    """Sim time [s] of a run of ``periods`` gait periods, periods 2 pi / omega: the one
    definition of a run's end (offline case, graph parameters, energy monitor)."""
    return periods * 2.0 * math.pi / omega


def alpha_max(links: int, T: float) -> float:
    """Upper bound of the winding angle: n / (4 T), so that every |phi| < pi/2 (eq 54)."""
    return links / (4.0 * T)


def check_alpha(alpha: float, links: int, T: float) -> float:
    """``alpha`` if it is in (0, alpha_max(links, T)), else ValueError with the bound."""
    hi = alpha_max(links, T)
    if not (isinstance(alpha, int | float) and math.isfinite(alpha) and 0.0 < alpha < hi):
        raise ValueError(f"alpha must be in (0, {hi:.6g}) rad (n/(4T), so that |phi| < pi/2); "
                         f"got {alpha!r}")
    return alpha


def check_choice(name: str, value: str, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(allowed)}; got {value!r}")
    return value

"""A parameterised family of grounding rules that holds the paper's two criteria (sec V.A-B)
as exact special cases (the case that runs one of them is `snake_model.engine.case.PatternCase`).

The rule reads a *lifting wave* instead of the curvature wave phi_i = A sin(psi - beta i):

    w_i(psi) = A sin(m (psi - beta i) + delta),   A = phi_max = beta alpha,

and grounds link i when |w_{i-1}|, |w_i| < k_phi A, and, with the direction test on,
w_{i-1} < w_i. The parameters are the threshold ``k_phi``, the direction test (on: the
sidewinding criterion, off: the sinus-lifting one), the phase offset ``phase`` = delta between
the lifting wave and the curvature wave, and ``windows`` = m, the number of lifting windows per
curvature wave. With m = 1 and delta = 0, w is the serpenoid itself and the rule is the
paper's: sidewinding (direction on, k_phi = 1) and sinus-lifting (off, k_phi = 0.92). The test
itself is `grounding.grounded_links`, applied to w: one implementation of the criteria.

A descending direction test is not a separate parameter: it is the ascending test at
delta + pi. Every comparison is between sinusoids of u = m psi, so the switches are roots of
a sin(u) + b cos(u) + c, found in closed form.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from snake_model.fields import MAX_WINDOWS as FIELD_MAX_WINDOWS
from snake_model.gait.grounding import (
    GAIT_TABLE,
    K_PHI,
    MERGE,
    _sinusoid_roots,
    end_angles,
    end_joint_coefficients,
    grounded_links,
)
from snake_model.gait.serpenoid import joint_phase_lag, phi_max, serpenoid
from snake_model.physics.statics import EquilibriumSolver
from snake_model.spec import paper_rule

TWO_PI = 2.0 * math.pi
MAX_WINDOWS = FIELD_MAX_WINDOWS  # the lift_windows field's upper end (snake_model.fields)
FEASIBILITY_SAMPLES = 256  # equilibrium checks per period, at least, for the pre-screen


@dataclass(frozen=True)
class LiftingPattern:
    """One grounding rule of the family (see the module docstring)."""

    k_phi: float
    direction: bool
    phase: float = 0.0  # delta [rad], in [0, 2 pi)
    windows: int = 1  # m, lifting windows per curvature wave

    def __post_init__(self) -> None:
        if not (math.isfinite(self.k_phi) and 0.0 < self.k_phi <= 1.0):
            raise ValueError(f"k_phi must be in (0, 1]; got {self.k_phi!r}")
        if not (math.isfinite(self.phase) and 0.0 <= self.phase < TWO_PI):
            raise ValueError(f"phase must be in [0, 2 pi) rad; got {self.phase!r}")
        if isinstance(self.windows, bool) or not (
                isinstance(self.windows, (int, np.integer)) and 1 <= self.windows <= MAX_WINDOWS):
            raise ValueError(f"windows must be an integer in [1, {MAX_WINDOWS}]; "
                             f"got {self.windows!r}")

    @property
    def gait(self) -> str:
        """The paper's gait whose criterion this rule generalises."""
        return "sidewinding" if self.direction else "sinus_lifting"

    @property
    def is_paper(self) -> bool:
        """True for the paper's own criterion of its gait (k_phi of sec V.C, delta 0, m 1)."""
        return self.follows_curvature and self.k_phi == K_PHI[self.gait]

    @property
    def follows_curvature(self) -> bool:
        """True when the lifting wave is the curvature wave itself (delta 0, m 1)."""
        return paper_rule(self.phase, self.windows)

    @property
    def label(self) -> str:
        test = "direction on" if self.direction else "direction off"
        return (f"k_phi {self.k_phi:g}, {test}, delta {self.phase:.3g} rad, "
                f"{self.windows} window{'s' if self.windows > 1 else ''}")

    def lifting_wave(self, psi: float, alpha: float, T: float, n: int,
                     joints: np.ndarray | None = None) -> np.ndarray:
        """w_i at bending phase psi for joints i (default 1..n-1); eq 54 when m = 1, delta = 0."""
        i = np.arange(1, n) if joints is None else np.asarray(joints)
        beta = joint_phase_lag(T, n)
        return beta * alpha * np.sin(self.windows * (psi - beta * i) + self.phase)

    def mask(self, psi: float, alpha: float, T: float, n: int, end_links: str) -> np.ndarray:
        """Grounding mask (n,) at bending phase psi."""
        w = self.lifting_wave(psi, alpha, T, n)
        ends = end_angles(self.lifting_wave(psi, alpha, T, n, [0, n]), end_links)
        return grounded_links(w, self.direction, self.k_phi * phi_max(alpha, T, n), ends)

    def mask_of_wave(self, wave: np.ndarray, threshold: float, end_links: str) -> np.ndarray:
        """Mask (n,) for the lifting wave (n+1,) of joints 0..n against ``threshold`` [rad]."""
        return grounded_links(wave[1:-1], self.direction, threshold, end_angles(wave, end_links))

    def switch_phases(self, T: float, n: int, end_links: str, lo: float,
                      hi: float) -> np.ndarray:
        """Bending phases psi in (lo, hi) where the mask can change, in closed form."""
        m = self.windows
        beta = joint_phase_lag(T, n)
        j = np.arange(n + 1)
        amp = end_joint_coefficients(n, end_links)
        arg = self.phase - m * beta * j  # w_j / A = a_j sin(u) + b_j cos(u), u = m psi
        a, b = amp * np.cos(arg), amp * np.sin(arg)
        ulo, uhi = m * lo, m * hi
        roots: list[float] = []
        if self.k_phi < 1.0:
            for aj, bj in zip(a, b, strict=True):
                roots += _sinusoid_roots(aj, bj, -self.k_phi, ulo, uhi)
                roots += _sinusoid_roots(aj, bj, self.k_phi, ulo, uhi)
        if self.direction:
            for jj in range(1, n + 1):
                roots += _sinusoid_roots(a[jj - 1] - a[jj], b[jj - 1] - b[jj], 0.0, ulo, uhi)
        r = np.sort(np.array(roots)) / m
        r = r[(r > lo + MERGE) & (r < hi - MERGE)]
        return r[np.concatenate(([True], np.diff(r) > MERGE))] if r.size else r

    def lifts_any(self, T: float, n: int, end_links: str) -> bool:
        """False when every link is grounded at every phase (then the gait is lateral
        undulation). The mask does not depend on alpha: w and the threshold both scale with A."""
        cuts = np.concatenate(([0.0], self.switch_phases(T, n, end_links, 0.0, TWO_PI),
                               [TWO_PI]))
        mids = cuts[:-1] + (math.sqrt(2.0) - 1.0) * np.diff(cuts)
        return any(not self.mask(float(p), 1.0, T, n, end_links).all() for p in mids)


def paper_pattern(gait: str) -> LiftingPattern:
    """The paper's criterion of sidewinding or sinus-lifting as a member of the family."""
    lifting = tuple(g for g, info in GAIT_TABLE.items() if info.lifts)
    if gait not in lifting:
        raise ValueError(f"gait must be {' or '.join(lifting)}; got {gait!r}")
    return LiftingPattern(k_phi=K_PHI[gait], direction=GAIT_TABLE[gait].direction)


@dataclass(frozen=True)
class Feasibility:
    """Whether every posture of a period can stand (at least 3 grounded links, CM inside the
    support polygon); if not, the first phase found where it cannot, and why."""

    feasible: bool
    psi: float = math.nan
    reason: str = ""


def feasibility(pattern: LiftingPattern, alpha: float, T: float = 2.0, n: int = 16,
                end_links: str = "serpenoid", solver: EquilibriumSolver | None = None,
                samples: int = FEASIBILITY_SAMPLES) -> Feasibility:
    """Check the equilibrium over one period, psi in [0, 2 pi): shape and mask repeat with it
    and do not depend on omega or friction.

    The mask is constant between closed-form switches, so n_g >= 3 is checked exactly, once
    per piece. The support-polygon condition is checked by the equilibrium solver at both ends
    of every piece (a phase 1e-9 inside) and at interior points no farther apart than
    2 pi / ``samples``.
    """
    from snake_model.physics.robot import Robot
    robot = Robot(n=n)
    solver = solver or EquilibriumSolver(robot.n, robot.m, robot.l, robot.g)
    cuts = np.concatenate(([0.0], pattern.switch_phases(T, n, end_links, 0.0, TWO_PI),
                           [TWO_PI]))
    h = TWO_PI / samples
    for p0, p1 in zip(cuts[:-1], cuts[1:], strict=True):
        mid = p0 + (math.sqrt(2.0) - 1.0) * (p1 - p0)  # off the symmetric touch points
        mask = pattern.mask(mid, alpha, T, n, end_links)
        if mask.sum() < 3:
            return Feasibility(False, float(mid), f"fewer than 3 grounded links "
                                                  f"(n_g={int(mask.sum())})")
        k = max(1, math.ceil((p1 - p0) / h))
        eps = min(1e-9, 0.25 * (p1 - p0))
        for psi in np.concatenate(([p0 + eps], np.linspace(p0, p1, k + 1)[1:-1], [p1 - eps])):
            phi, phi_dot, _ = serpenoid(float(psi), 1.0, alpha, T, n)
            eq = solver.solve(phi, mask, phi_dot)
            if not eq.solved:
                return Feasibility(False, float(psi), eq.reason or "no equilibrium")
    return Feasibility(True)

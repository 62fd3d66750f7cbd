"""Grounding rules as objects: one protocol, the all-grounded rule of lateral undulation and
the lifting-pattern family (the paper's two criteria are members of it), and the rule of a gait.

Everything that needs a mask or its switch phases asks a rule; no module branches on the gait's
name (the per-gait facts are `snake_model.spec.GAIT_TABLE`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from snake_model.gait.lifting_patterns import LiftingPattern
from snake_model.spec import GAIT_TABLE, check_choice

__all__ = ["ALL_GROUNDED", "AllGrounded", "GroundingRule", "grounding_rule", "serpenoid_mask",
           "switch_phases"]


@runtime_checkable
class GroundingRule(Protocol):
    """Which links touch the ground at each bending phase psi of a serpenoid."""

    @property
    def is_paper(self) -> bool:
        """True for a criterion of the paper (sec V.A-B) at its own k_phi, or all grounded."""

    @property
    def label(self) -> str:
        """A short readable name of the rule."""

    @property
    def follows_curvature(self) -> bool:
        """True when the rule reads the curvature wave itself (no phase offset, one window)."""

    def mask(self, psi: float, alpha: float, T: float, n: int, end_links: str) -> np.ndarray:
        """Grounding mask (n,) at bending phase psi."""

    def mask_of_wave(self, wave: np.ndarray, threshold: float, end_links: str) -> np.ndarray:
        """Mask (n,) for a wave (n+1,) of joints 0..n against an absolute threshold [rad]."""

    def switch_phases(self, T: float, n: int, end_links: str, lo: float,
                      hi: float) -> np.ndarray:
        """Bending phases in (lo, hi) where the mask can change, in closed form."""

    def lifts_any(self, T: float, n: int, end_links: str) -> bool:
        """Whether any link is ever lifted."""


@dataclass(frozen=True)
class AllGrounded:
    """Lateral undulation's rule: every link on the ground at every phase."""

    is_paper: bool = True
    label: str = "all grounded"
    follows_curvature: bool = True

    def mask(self, psi: float, alpha: float, T: float, n: int, end_links: str) -> np.ndarray:
        return np.ones(n, dtype=bool)

    def mask_of_wave(self, wave: np.ndarray, threshold: float, end_links: str) -> np.ndarray:
        return np.ones(wave.size - 1, dtype=bool)

    def switch_phases(self, T: float, n: int, end_links: str, lo: float,
                      hi: float) -> np.ndarray:
        return np.empty(0)

    def lifts_any(self, T: float, n: int, end_links: str) -> bool:
        return False


ALL_GROUNDED = AllGrounded()


def grounding_rule(gait: str, k_phi: float | None = None, phase: float = 0.0,
                   windows: int = 1) -> GroundingRule:
    """The rule of ``gait`` (its criterion at ``k_phi``, default sec V.C's), or a lifting
    pattern of the family around it when ``phase`` or ``windows`` differ from the paper's."""
    g = GAIT_TABLE[check_choice("gait", gait, tuple(GAIT_TABLE))]
    if not g.lifts:
        return ALL_GROUNDED
    k = g.k_phi if k_phi is None else k_phi
    return LiftingPattern(k, g.direction, float(phase) % (2.0 * math.pi), int(windows))


def serpenoid_mask(
    psi: float, alpha: float, T: float, n: int, gait: str, k_phi: float, end_links: str
) -> np.ndarray:
    """Grounding mask of the serpenoid (eq 54) at bending phase psi under a gait's criterion."""
    return grounding_rule(gait, k_phi).mask(psi, alpha, T, n, end_links)


def switch_phases(
    gait: str, k_phi: float, T: float, n: int, end_links: str, lo: float, hi: float
) -> np.ndarray:
    """Bending phases psi in (lo, hi) where the grounding mask of a gait's serpenoid can
    change: every switch is a root of a sin + b cos + c, found in closed form."""
    return grounding_rule(gait, k_phi).switch_phases(T, n, end_links, lo, hi)

"""Friction environments of paper sec V.D and the per-link viscous coefficients of sec V."""

import numpy as np

# (c_xo, c_yo) in s/m for the eight environments of sec V.D. The paper's list is garbled;
# the ratios it states (1/3, 1/4, 1/5, 1/10 for (i)-(ii), ..., (vii)-(viii)) and Fig. 17 fix it.
ENVIRONMENTS: dict[str, tuple[float, float]] = {
    "a": (0.01, 0.03),
    "b": (0.1, 0.3),
    "c": (0.01, 0.04),
    "d": (0.1, 0.4),
    "e": (0.01, 0.05),
    "f": (0.1, 0.5),
    "g": (0.01, 0.1),
    "h": (0.1, 1.0),
}


def environment(name: str) -> tuple[float, float]:
    """(c_xo, c_yo) of a named preset, 'a' to 'h'."""
    try:
        return ENVIRONMENTS[name]
    except KeyError:
        raise ValueError(f"env must be one of {', '.join(ENVIRONMENTS)}; got {name!r}") from None


def viscous_coefficients(
    p: np.ndarray, c_xo: float, c_yo: float, l: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-link c_x, c_y, c_theta proportional to the normal force p (sec V)."""
    c_theta_o = l**2 * c_xo / 3.0  # c_theta_o = l^2 c_xo / 3, sec V
    return p * c_xo, p * c_yo, p * c_theta_o

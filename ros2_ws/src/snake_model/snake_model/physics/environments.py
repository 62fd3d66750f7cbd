"""Friction environments of paper sec V.D: (c_xo, c_yo) along and across the link.

Under the viscous law (the paper's) they are in s/m; their Coulomb counterparts (friction
coulomb) read the same numbers as friction coefficients mu_x, mu_y: the same along/across
ratios, and magnitudes that lie in the measured range of dry friction (docs/model.md). The laws
themselves are in snake_model.physics.friction."""

from snake_model.physics.friction import viscous_coefficients

__all__ = ["ENVIRONMENTS", "environment", "viscous_coefficients"]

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

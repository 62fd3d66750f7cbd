"""Robot parameters of paper Table I, all overridable, checked on construction."""

from dataclasses import dataclass

N_LINKS_RANGE = (4, 64)


@dataclass(frozen=True)
class Robot:
    """A planar snake of ``n`` equal links joined by n-1 yaw/pitch joints (Table I defaults)."""

    n: int = 16  # number of links
    m: float = 5.0 / 16.0  # link mass [kg]
    l: float = 1.0 / 32.0  # half link length [m]
    g: float = 9.81  # gravitational acceleration [m/s^2]

    def __post_init__(self) -> None:
        lo, hi = N_LINKS_RANGE
        if not isinstance(self.n, int) or not lo <= self.n <= hi:
            raise ValueError(f"links must be an integer in [{lo}, {hi}]; got {self.n!r}")
        for name in ("m", "l", "g"):
            value = getattr(self, name)
            if not value > 0.0:
                raise ValueError(f"{name} must be > 0; got {value!r}")

    @property
    def J(self) -> float:
        """Moment of inertia of a link about its centre: a uniform rod of length 2 l."""
        return self.m * (2.0 * self.l) ** 2 / 12.0

    @property
    def total_mass(self) -> float:
        return self.n * self.m

    @property
    def weight(self) -> float:
        """Total weight n m g [N]; the normal forces of any equilibrium sum to it."""
        return self.n * self.m * self.g

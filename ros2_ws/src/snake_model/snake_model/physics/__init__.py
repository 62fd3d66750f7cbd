"""The planar physics of the paper: Table I (robot), friction (environments), kinematics,
dynamics, the vertical statics, joint tracking, the RK4 integrator and the reference."""

__all__ = [
    "robot",
    "environments",
    "kinematics",
    "dynamics",
    "statics",
    "statics_chain",
    "statics_kkt",
    "statics_osqp",
    "tracking",
    "integrator",
    "reference",
]

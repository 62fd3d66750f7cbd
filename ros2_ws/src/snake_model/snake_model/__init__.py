"""The snake robot"s model, without ROS: the planar physics (physics), the gait and its
grounding rules (gait), the energy ledger (energy), the study"s definitions (spec) and the
offline engine (engine)."""

__all__ = ["physics", "gait", "engine", "energy", "spec"]
